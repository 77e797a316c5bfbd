// A design study as the Study panel edits it, and the `vsdyn.study/1` document it sends to
// POST /api/studies (docs/study-api.md): parameters (a list of values, an even range, or a box side for
// random samples), the design and the figures. What a user types is kept as text; the document
// is built only when every field reads, with a message naming the field otherwise.
import type { components } from "../api/schema";
import type { Scheme } from "../api/types";
import { DEVICE_KINDS } from "../scheme/catalog";
import { defaultRange, getRef, nice, paramOf } from "../scheme/refs";
import { parseNumber, parseNumbers } from "../signals/signal";

export type StudyDoc = components["schemas"]["Study"];
export type Figure = StudyDoc["figures"][number];
export type FigureKind = Figure["kind"];
export type Design = "grid" | "zip" | "random";

export interface ParamDraft {
  ref: string;
  mode: "values" | "range" | "box";
  /** "2000 3000 4000" */
  values: string;
  start: string; stop: string; num: string;
  low: string; high: string;
}

export interface StudyDraft {
  name: string;
  parameters: ParamDraft[];
  design: Design;
  samples: string;
  seed: string;
  figures: Figure[];
}

export const emptyStudy = (): StudyDraft => ({ name: "Study", parameters: [], design: "grid", samples: "20", seed: "0", figures: [] });

/** A new parameter for `ref`: five points over half to one and a half times its value. */
export function newParam(scheme: Scheme, ref: string): ParamDraft {
  const v = getRef(scheme, ref) ?? 0;
  const p = paramOf(scheme, ref);
  const r = p ? defaultRange(p.spec, v) : { min: v - 1, max: v + 1 };
  return { ref, mode: "range", values: [r.min, nice(v), r.max].filter((x, i, a) => a.indexOf(x) === i).join(" "), start: String(r.min), stop: String(r.max), num: "5", low: String(r.min), high: String(r.max) };
}

/** The draft with `ref` added (or left as it is when it is there already). */
export function addParam(d: StudyDraft, scheme: Scheme, ref: string): StudyDraft {
  if (d.parameters.some((p) => p.ref === ref)) return d;
  return { ...d, parameters: [...d.parameters, newParam(scheme, ref)] };
}

export const FIGURE_KINDS: { kind: FigureKind; label: string; needs: "shift" | "device" | "friction" | "area" | "mass" | "none" }[] = [
  { kind: "shift_duration", label: "shift duration", needs: "shift" },
  { kind: "peak_torque", label: "peak moment", needs: "device" },
  { kind: "rms_torque", label: "RMS moment", needs: "device" },
  { kind: "peak_jerk", label: "peak jerk", needs: "mass" },
  { kind: "friction_work", label: "friction work", needs: "friction" },
  { kind: "peak_specific_power", label: "peak specific friction power", needs: "area" },
  { kind: "peak_temperature", label: "peak temperature", needs: "device" },
  { kind: "final_speed", label: "final speed", needs: "mass" },
  { kind: "energy_residual", label: "energy residual", needs: "none" },
];

/** The ids a figure kind may name: devices, friction devices (those with a friction area), masses. */
export function figureTargets(scheme: Scheme, kind: FigureKind): string[] {
  const needs = FIGURE_KINDS.find((k) => k.kind === kind)?.needs ?? "none";
  const devices = scheme.devices ?? [];
  const friction = devices.filter((d) => DEVICE_KINDS[d.kind].group === "friction");
  switch (needs) {
    case "device": return devices.map((d) => d.id);
    case "shift": return friction.map((d) => d.id);
    case "friction": return friction.filter((d) => d.kind === "clutch" || d.kind === "brake").map((d) => d.id);
    case "area": return friction.filter((d) => (d.kind === "clutch" || d.kind === "brake") && d.friction_area != null).map((d) => d.id);
    case "mass": return (scheme.masses ?? []).map((m) => m.id);
    case "none": return [];
  }
}

/** A figure of a kind with its first targets filled in (a shift: the first two friction devices). */
export function newFigure(scheme: Scheme, kind: FigureKind): Figure {
  const ids = figureTargets(scheme, kind);
  switch (kind) {
    case "shift_duration": return { kind, release: ids[0] ?? "", apply: ids[1] ?? ids[0] ?? "" };
    case "peak_jerk": case "final_speed": return { kind, mass: ids[ids.length - 1] ?? "" };
    case "energy_residual": return { kind };
    default: return { kind, device: ids[0] ?? "" };
  }
}

/** The column name the server gives a figure (docs/study-api.md: `peak_torque.E3`, ...). */
export function figureName(f: Figure): string {
  if (f.name) return f.name;
  if (f.kind === "shift_duration") return `shift_duration.${f.release}.${f.apply}`;
  if (f.kind === "energy_residual") return "energy_residual";
  if ("mass" in f) return `${f.kind}.${f.mass}`;
  return `${f.kind}.${(f as { device: string }).device}`;
}

export type Built = { ok: true; doc: StudyDoc; total: number } | { ok: false; errors: string[] };

const int = (text: string, what: string, min: number, errors: string[]): number => {
  const r = parseNumber(text);
  if (!r.ok || !Number.isInteger(r.value) || r.value < min) { errors.push(`${what}: a whole number ≥ ${min}`); return min; }
  return r.value;
};

/** The study document, or the messages of the fields that do not read (each names the field). */
export function buildStudy(d: StudyDraft, scheme: Scheme): Built {
  const errors: string[] = [];
  if (!d.parameters.length) errors.push("parameters: add one from the Properties panel (Add to study)");
  if (!d.figures.length) errors.push("figures: add at least one");
  const random = d.design === "random";
  const parameters: StudyDoc["parameters"] = [];
  const sizes: number[] = [];
  d.parameters.forEach((p, i) => {
    const where = `parameters[${i}] ${p.ref}`;
    if (getRef(scheme, p.ref) === undefined) errors.push(`${where}: the scheme has no such number any more`);
    if (random) {
      const lo = parseNumber(p.low), hi = parseNumber(p.high);
      if (!lo.ok || !hi.ok) errors.push(`${where}: low and high must be numbers`);
      else if (!(lo.value < hi.value)) errors.push(`${where}: low must be below high`);
      else parameters.push({ ref: p.ref, low: lo.value, high: hi.value });
      return;
    }
    if (p.mode === "values") {
      const v = parseNumbers(p.values);
      if (!v.ok) { errors.push(`${where}: values: ${v.error}`); return; }
      parameters.push({ ref: p.ref, values: v.value });
      sizes.push(v.value.length);
    } else {
      const a = parseNumber(p.start), b = parseNumber(p.stop);
      const n = int(p.num, `${where}: points`, 1, errors);
      if (!a.ok || !b.ok) { errors.push(`${where}: start and stop must be numbers`); return; }
      parameters.push({ ref: p.ref, range: { start: a.value, stop: b.value, num: n } });
      sizes.push(n);
    }
  });
  if (d.design === "zip" && new Set(sizes).size > 1) errors.push(`design zip: every parameter needs as many values (${sizes.join(", ")})`);
  const names = d.figures.map(figureName);
  names.forEach((n, i) => { if (names.indexOf(n) !== i) errors.push(`figures[${i}]: ${n} is there twice`); });
  d.figures.forEach((f, i) => {
    const targets = figureTargets(scheme, f.kind);
    for (const k of ["device", "mass", "release", "apply"] as const) {
      const id = (f as Record<string, unknown>)[k];
      if (typeof id === "string" && !targets.includes(id)) errors.push(`figures[${i}] ${f.kind}: choose a ${k}`);
    }
  });
  let design: StudyDoc["design"] = d.design === "random" ? { random: { samples: 1, seed: 0 } } : d.design;
  let total = d.design === "zip" ? (sizes[0] ?? 0) : sizes.reduce((a, b) => a * b, 1);
  if (random) {
    const samples = int(d.samples, "samples", 1, errors), seed = int(d.seed, "seed", 0, errors);
    design = { random: { samples, seed } };
    total = samples;
  }
  if (errors.length) return { ok: false, errors };
  return { ok: true, doc: { format: "vsdyn.study/1", name: d.name || "Study", scheme, parameters, design, figures: d.figures }, total };
}

// --- kept in the browser: the set-up, and which stored study the panel showed ----------------

export const STUDY_KEY = "vsdyn.study.v1";

export interface KeptStudy { draft: StudyDraft; last: { id: number; refs: string[] } | null }

/** What the Study tab had before a reload, if it reads. */
export function loadStudy(storage: Pick<Storage, "getItem"> = localStorage): KeptStudy | null {
  try {
    const v = JSON.parse(storage.getItem(STUDY_KEY) ?? "null") as KeptStudy | null;
    if (!v || !Array.isArray(v.draft?.parameters) || !Array.isArray(v.draft?.figures)) return null;
    const last = v.last && Number.isInteger(v.last.id) && Array.isArray(v.last.refs) ? v.last : null;
    return { draft: { ...emptyStudy(), ...v.draft }, last };
  } catch {
    return null;
  }
}

export function keepStudy(k: KeptStudy, storage: Pick<Storage, "setItem"> = localStorage): void {
  try { storage.setItem(STUDY_KEY, JSON.stringify(k)); } catch { /* full or disabled: nothing kept */ }
}
