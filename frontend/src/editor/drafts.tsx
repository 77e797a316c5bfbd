// Unapplied field values ("drafts"): text typed into a field that is not a valid value (`abc`,
// `12x`, `0` for an inertia) is not committed to the scheme, but it must not be forgotten either:
// it counts as a problem (outline on the canvas, Problems entry, Run disabled) until it is fixed
// or the item is gone. The App keeps them; fields report through this context.
import { createContext, useContext, type ReactElement, type ReactNode } from "react";
import type { Diagnostic, Scheme } from "../api/types";
import { allIds } from "../scheme/catalog";

export interface Draft {
  /** the item the field belongs to; null for the scheme's own fields (simulation) */
  item: string | null;
  /** the field's label as shown, e.g. "Inertia J" */
  label: string;
  /** the schema path of the field, e.g. `inertia` or `simulation.t_end` */
  field: string;
  text: string;
  error: string;
}

export interface DraftRegistry {
  get(key: string): Draft | undefined;
  set(key: string, draft: Draft | null): void;
}

const noDrafts: DraftRegistry = { get: () => undefined, set: () => undefined };
export const DraftsContext = createContext<DraftRegistry>(noDrafts);
/** The item whose fields are below (null: the scheme). */
export const DraftScopeContext = createContext<string | null>(null);

export function DraftScope({ item, children }: { item: string | null; children: ReactNode }): ReactElement {
  return <DraftScopeContext.Provider value={item}>{children}</DraftScopeContext.Provider>;
}

/** The draft key of a field and the registry, for a field component. */
export function useDraft(field: string): { key: string; item: string | null; registry: DraftRegistry } {
  const item = useContext(DraftScopeContext);
  const registry = useContext(DraftsContext);
  return { key: `${item ?? "(scheme)"}::${field}`, item, registry };
}

/** Drafts as error diagnostics, for the items that still exist. */
export function draftDiagnostics(drafts: ReadonlyMap<string, Draft>, scheme: Scheme): Diagnostic[] {
  const ids = allIds(scheme);
  const out: Diagnostic[] = [];
  for (const d of drafts.values()) {
    if (d.item !== null && !ids.has(d.item)) continue;
    out.push({
      path: d.item === null ? `simulation.${d.field}` : `${itemPath(scheme, d.item)}.${d.field}`,
      device: d.item,
      message: `${d.label}: ${d.error} ("${d.text}" is not applied)`,
      severity: "error",
    });
  }
  return out;
}

/** `masses[1]`, `devices[0]`, `loads[2]`: the schema path of an item. */
function itemPath(scheme: Scheme, id: string): string {
  for (const [name, list] of [["masses", scheme.masses], ["devices", scheme.devices], ["loads", scheme.loads]] as const) {
    const i = (list as { id: string }[] | undefined)?.findIndex((x) => x.id === id) ?? -1;
    if (i >= 0) return `${name}[${i}]`;
  }
  return id;
}

/** Drop drafts of items that are gone. Returns the same map when nothing changed. */
export function pruneDrafts(drafts: ReadonlyMap<string, Draft>, scheme: Scheme): ReadonlyMap<string, Draft> {
  const ids = allIds(scheme);
  const keep = [...drafts].filter(([, d]) => d.item === null || ids.has(d.item));
  return keep.length === drafts.size ? drafts : new Map(keep);
}
