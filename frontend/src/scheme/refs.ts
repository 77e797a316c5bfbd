// Parameter references "<id>.<field>[.<key|index>...]": a number inside a mass, device or load
// (docs/scheme-format.md). The sliders of the scheme and the parameters of a study name numbers so.
// Read, write (immutably) and list the numbers of an item, with a label, a unit and the bounds a
// value must keep.
import type { Scheme } from "../api/types";
import { DEVICE_KINDS, LOAD_KINDS, MASS_FIELDS, checkNumber, type FieldSpec } from "./catalog";

export type Slider = NonNullable<Scheme["sliders"]>[number];

type Found = { kind: "mass" | "device" | "load"; item: { id: string; kind?: string } };
function findItem(scheme: Scheme, id: string): Found | null {
  const m = scheme.masses?.find((x) => x.id === id);
  if (m) return { kind: "mass", item: m };
  const d = scheme.devices?.find((x) => x.id === id);
  if (d) return { kind: "device", item: d };
  const l = scheme.loads?.find((x) => x.id === id);
  return l ? { kind: "load", item: l } : null;
}

export const REF_RE = /^[A-Za-z_][A-Za-z0-9_]*(\.([A-Za-z_][A-Za-z0-9_]*|[0-9]+))+$/;
const LAYOUT = new Set(["x", "y"]);

/** `F2.engagement.table.2.0` -> { id: "F2", path: ["engagement", "table", 2, 0] } */
export function parseRef(ref: string): { id: string; path: (string | number)[] } | null {
  if (!REF_RE.test(ref)) return null;
  const [id, ...rest] = ref.split(".");
  return { id: id!, path: rest.map((p) => (/^\d+$/.test(p) ? Number(p) : p)) };
}

/** The number at `ref`, or undefined when there is none. */
export function getRef(scheme: Scheme, ref: string): number | undefined {
  const r = parseRef(ref);
  if (!r || LAYOUT.has(String(r.path[0]))) return undefined;
  const found = findItem(scheme, r.id);
  let node: unknown = found?.item;
  for (const p of r.path) {
    if (node === null || typeof node !== "object") return undefined;
    node = (node as Record<string | number, unknown>)[p];
  }
  return typeof node === "number" && Number.isFinite(node) ? node : undefined;
}

function setIn(node: unknown, path: (string | number)[], value: number): unknown {
  if (path.length === 0) return value;
  const [head, ...rest] = path;
  if (Array.isArray(node)) {
    const copy = [...node];
    copy[head as number] = setIn(copy[head as number], rest, value);
    return copy;
  }
  const obj = node as Record<string, unknown>;
  return { ...obj, [head!]: setIn(obj[head as string], rest, value) };
}

/** The scheme with the number at `ref` replaced; the same scheme if `ref` names no number. */
export function setRef(scheme: Scheme, ref: string, value: number): Scheme {
  if (getRef(scheme, ref) === undefined) return scheme;
  const r = parseRef(ref)!;
  const put = <T extends { id: string }>(list: T[] | undefined): T[] | undefined =>
    list?.map((x) => (x.id === r.id ? (setIn(x, r.path, value) as T) : x));
  return { ...scheme, masses: put(scheme.masses) ?? [], devices: put(scheme.devices) ?? [], loads: put(scheme.loads) ?? [] };
}

/** A number of an item that a slider or a study can vary. */
export interface Param {
  ref: string;
  /** "F2 capacity", "F2 engagement: row 3, t" */
  label: string;
  unit?: string;
  /** the bounds a value must keep (the field's, or the neighbours of a table's time) */
  spec: FieldSpec;
}

const SIGNAL_PARTS: Record<string, { label: string; unit?: "s" | "Hz" | "rad" | "value"; gt?: number; min?: number }> = {
  "step.time": { label: "step time", unit: "s" },
  "step.before": { label: "value before the step", unit: "value" },
  "step.after": { label: "value after the step", unit: "value" },
  "sine.amplitude": { label: "sine amplitude", unit: "value" },
  "sine.frequency": { label: "sine frequency", unit: "Hz", min: 0 },
  "sine.phase": { label: "sine phase", unit: "rad" },
  "sine.offset": { label: "sine offset", unit: "value" },
  "sine.start": { label: "sine start", unit: "s" },
  "sine.stop": { label: "sine stop", unit: "s" },
};

function fieldsOf(scheme: Scheme, id: string): FieldSpec[] {
  const found = findItem(scheme, id);
  if (!found) return [];
  if (found.kind === "mass") return MASS_FIELDS;
  if (found.kind === "device") return DEVICE_KINDS[found.item.kind as keyof typeof DEVICE_KINDS].fields;
  return LOAD_KINDS[found.item.kind as keyof typeof LOAD_KINDS].fields;
}

/** Every number of an item that can be varied, in the order of its fields. */
export function paramsOf(scheme: Scheme, id: string): Param[] {
  const found = findItem(scheme, id);
  if (!found) return [];
  const item = found.item as unknown as Record<string, unknown>;
  const out: Param[] = [];
  const add = (ref: string, label: string, spec: FieldSpec) => {
    const p: Param = { ref, label, spec };
    if (spec.unit) p.unit = spec.unit;
    out.push(p);
  };
  for (const f of fieldsOf(scheme, id)) {
    const v = item[f.key];
    const base = `${id}.${f.key}`;
    const name = `${id} ${f.label}`;
    if (f.type === "number") {
      if (typeof v === "number") add(base, name, f);
    } else if (f.type === "numbers" && Array.isArray(v)) {
      v.forEach((x, i) => { if (typeof x === "number") add(`${base}.${i}`, `${name} [${i + 1}]`, { ...f, type: "number", required: true }); });
    } else if (f.type === "signal") {
      if (typeof v === "number") add(base, name, { ...f, type: "number", required: true });
      else if (v && typeof v === "object" && "table" in v) {
        const table = (v as { table: number[][] }).table;
        table.forEach((_row, i) => {
          const prev = table[i - 1]?.[0], next = table[i + 1]?.[0];
          const t: FieldSpec = { key: "t", label: "t", type: "number", unit: "s", required: true, help: "time of a table row: between its neighbours' times" };
          if (prev !== undefined) t.min = prev;
          if (next !== undefined) t.max = next;
          add(`${base}.table.${i}.0`, `${name}: row ${i + 1}, t`, t);
          add(`${base}.table.${i}.1`, `${name}: row ${i + 1}, value`, { ...f, type: "number", required: true });
        });
      } else if (v && typeof v === "object") {
        const kind = "step" in v ? "step" : "sine";
        for (const [k, part] of Object.entries(SIGNAL_PARTS)) {
          if (!k.startsWith(`${kind}.`)) continue;
          const spec: FieldSpec = { key: k, label: part.label, type: "number", required: true, help: part.label };
          const unit = part.unit === "value" ? f.unit : part.unit;
          if (unit) spec.unit = unit;
          if (part.min !== undefined) spec.min = part.min;
          // only the numbers written in the scheme (a default left out has no place to move)
          if (getRef(scheme, `${base}.${k}`) !== undefined) add(`${base}.${k}`, `${name}: ${part.label}`, spec);
        }
      }
    }
  }
  return out;
}

/** The parameter `ref` names, or null. */
export function paramOf(scheme: Scheme, ref: string): Param | null {
  const r = parseRef(ref);
  return r ? paramsOf(scheme, r.id).find((p) => p.ref === ref) ?? null : null;
}

/** Clamp a value into a parameter's bounds (exclusive bounds stay just inside). */
export function clampTo(spec: FieldSpec, v: number): number {
  let x = v;
  if (spec.min !== undefined) x = Math.max(x, spec.min);
  if (spec.max !== undefined) x = Math.min(x, spec.max);
  const tiny = (b: number) => Math.max(Math.abs(b), 1) * 1e-9;
  if (spec.gt !== undefined && !(x > spec.gt)) x = spec.gt + tiny(spec.gt);
  if (spec.lt !== undefined && !(x < spec.lt)) x = spec.lt - tiny(spec.lt);
  return x;
}

/** A first range for a slider over a value: half to one and a half times it, within bounds. */
export function defaultRange(spec: FieldSpec, value: number): { min: number; max: number } {
  let lo = value === 0 ? -1 : Math.min(value * 0.5, value * 1.5);
  let hi = value === 0 ? 1 : Math.max(value * 0.5, value * 1.5);
  lo = clampTo(spec, lo); hi = clampTo(spec, hi);
  if (!(lo < hi)) { lo = clampTo(spec, value - 1); hi = clampTo(spec, value + 1); }
  if (!(lo < hi)) { lo = value; hi = value + 1; }
  return { min: nice(lo), max: nice(hi) };
}

/** A round number close to v (4 significant digits). */
export const nice = (v: number): number => (v === 0 ? 0 : Number(v.toPrecision(4)));

export const sliderStep = (s: Slider): number => s.step ?? (s.max - s.min) / 100;

/** The value a slider shows: the scheme's, clamped into the slider's range. */
export function sliderValue(scheme: Scheme, s: Slider): number | undefined {
  const v = getRef(scheme, s.ref);
  return v === undefined ? undefined : Math.min(s.max, Math.max(s.min, v));
}

/** The number a slider puts into the scheme for a position `v`: within the parameter's own bounds
 * (also exclusive ones), without the binary noise of the step (`0.1030000000000001`). */
export function sliderNumber(scheme: Scheme, ref: string, v: number): number {
  const p = paramOf(scheme, ref);
  return Number((p ? clampTo(p.spec, v) : v).toPrecision(12));
}

/** The error of a value for a parameter (its bounds), or null. */
export function checkParam(scheme: Scheme, ref: string, v: number): string | null {
  const p = paramOf(scheme, ref);
  return p ? checkNumber(p.spec, v) : "no such parameter";
}

/** The scheme with one more slider (replacing one of the same ref). */
export function addSlider(scheme: Scheme, s: Slider): Scheme {
  return { ...scheme, sliders: [...(scheme.sliders ?? []).filter((x) => x.ref !== s.ref), s] };
}

export function removeSlider(scheme: Scheme, ref: string): Scheme {
  const rest = (scheme.sliders ?? []).filter((x) => x.ref !== ref);
  const next = { ...scheme };
  if (rest.length) next.sliders = rest; else delete next.sliders;
  return next;
}

/** Sliders whose number is gone (a deleted item, a table turned into a number) are dropped; the
 * same scheme object when nothing changes. */
export function pruneSliders(scheme: Scheme): Scheme {
  const list = scheme.sliders;
  if (!list) return scheme;
  const keep = list.filter((s) => getRef(scheme, s.ref) !== undefined);
  if (keep.length === list.length) return scheme;
  const next = { ...scheme };
  if (keep.length) next.sliders = keep; else delete next.sliders;
  return next;
}

/** Refs of a renamed item follow it. */
export function renameRefs<T extends { ref: string }>(list: T[], oldId: string, newId: string): T[] {
  return list.map((x) => (x.ref.startsWith(`${oldId}.`) ? { ...x, ref: newId + x.ref.slice(oldId.length) } : x));
}
