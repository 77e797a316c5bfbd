// Undo/redo over whole schemes. Edits with the same `coalesce` key in a row (a drag, typing in
// one field) make one undo step.
import type { Scheme } from "../api/types";

export interface History {
  scheme: Scheme;
  past: Scheme[];
  future: Scheme[];
  lastKey: string | null;
}

export type HistoryAction =
  | { type: "edit"; scheme: Scheme; coalesce?: string }
  | { type: "reset"; scheme: Scheme }
  /** a new scheme replaces the current one (New, Examples, Open, Import, a shared link): undoable */
  | { type: "replace"; scheme: Scheme }
  | { type: "undo" }
  | { type: "redo" }
  | { type: "seal" };

export const HISTORY_LIMIT = 200;

export function initHistory(scheme: Scheme): History {
  return { scheme, past: [], future: [], lastKey: null };
}

export function historyReducer(h: History, a: HistoryAction): History {
  switch (a.type) {
    case "edit": {
      if (a.scheme === h.scheme) return h;
      if (a.coalesce && a.coalesce === h.lastKey) return { ...h, scheme: a.scheme, future: [] };
      const past = [...h.past, h.scheme].slice(-HISTORY_LIMIT);
      return { scheme: a.scheme, past, future: [], lastKey: a.coalesce ?? null };
    }
    case "reset":
      return initHistory(a.scheme);
    case "replace":
      if (a.scheme === h.scheme) return h;
      return { scheme: a.scheme, past: [...h.past, h.scheme].slice(-HISTORY_LIMIT), future: [], lastKey: null };
    case "undo": {
      const prev = h.past[h.past.length - 1];
      if (!prev) return h;
      return { scheme: prev, past: h.past.slice(0, -1), future: [h.scheme, ...h.future], lastKey: null };
    }
    case "redo": {
      const next = h.future[0];
      if (!next) return h;
      return { scheme: next, past: [...h.past, h.scheme], future: h.future.slice(1), lastKey: null };
    }
    case "seal":
      return h.lastKey === null ? h : { ...h, lastKey: null };
  }
}

// --- autosave ----------------------------------------------------------------------------------

export const AUTOSAVE_KEY = "vsdyn.autosave.v1";
/** the scheme that the last replacement (New, an example, Open, Import) put aside */
export const PREVIOUS_KEY = "vsdyn.autosave.previous.v1";

export interface Saved {
  scheme: Scheme;
  serverId: number | null;
  serverVersion: number | null;
}

export function loadAutosave(storage: Pick<Storage, "getItem"> = localStorage, key = AUTOSAVE_KEY): Saved | null {
  try {
    const raw = storage.getItem(key);
    if (!raw) return null;
    const v = JSON.parse(raw) as Partial<Saved>;
    if (!v.scheme || typeof v.scheme !== "object" || !("simulation" in v.scheme)) return null;
    return { scheme: v.scheme, serverId: v.serverId ?? null, serverVersion: v.serverVersion ?? null };
  } catch {
    return null;
  }
}

export function writeAutosave(saved: Saved, storage: Pick<Storage, "setItem"> = localStorage, key = AUTOSAVE_KEY): void {
  try { storage.setItem(key, JSON.stringify(saved)); } catch { /* quota: nothing to do */ }
}

/** Whether a scheme holds anything worth keeping aside before it is replaced. */
export function hasContent(s: Scheme): boolean {
  return (s.masses?.length ?? 0) + (s.devices?.length ?? 0) + (s.loads?.length ?? 0) > 0;
}
