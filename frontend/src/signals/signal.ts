// Signals of `vsdyn.scheme/1`: a number, {table}, {step} or {sine}. Parse, evaluate, sample.
import type { Signal } from "../api/types";

export type SignalKind = "number" | "table" | "step" | "sine";

export function signalKind(s: Signal | undefined): SignalKind {
  if (s === undefined || typeof s === "number") return "number";
  if ("table" in s) return "table";
  if ("step" in s) return "step";
  return "sine";
}

/** Value of a signal at time t (as the solver computes it: tables are linear, held outside). */
export function evaluate(s: Signal | undefined, t: number, fallback = 0): number {
  if (s === undefined) return fallback;
  if (typeof s === "number") return s;
  if ("table" in s) return interpolate(s.table, t);
  if ("step" in s) {
    const st = s.step;
    return t < st.time ? (st.before ?? 0) : (st.after ?? 1);
  }
  const sn = s.sine;
  const a = sn.amplitude ?? 1, f = sn.frequency ?? 1, ph = sn.phase ?? 0, c = sn.offset ?? 0;
  const start = sn.start ?? 0, stop = sn.stop ?? Infinity;
  if (t < start || t >= stop) return c;
  return c + a * Math.sin(2 * Math.PI * f * (t - start) + ph);
}

export function interpolate(table: ReadonlyArray<readonly [number, number] | number[]>, t: number): number {
  const n = table.length;
  if (n === 0) return 0;
  const first = table[0]!, last = table[n - 1]!;
  if (t <= first[0]!) return first[1]!;
  if (t >= last[0]!) return last[1]!;
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (table[mid]![0]! <= t) lo = mid; else hi = mid;
  }
  const [t0, v0] = table[lo] as [number, number];
  const [t1, v1] = table[hi] as [number, number];
  return t1 === t0 ? v1 : v0 + ((v1 - v0) * (t - t0)) / (t1 - t0);
}

/** Points for a preview plot over [0, tEnd]; step and table corners are kept sharp. */
export function sample(s: Signal | undefined, tEnd: number, n = 200): { t: number[]; v: number[] } {
  const ts = new Set<number>();
  for (let i = 0; i <= n; i++) ts.add((tEnd * i) / n);
  if (s && typeof s === "object" && "table" in s) for (const [t] of s.table) if (t >= 0 && t <= tEnd) ts.add(t);
  // a sine's start and stop are corners too: the value just before each, then at it
  const left = new Map<number, number>();
  if (s && typeof s === "object" && "sine" in s) {
    const sn = s.sine, start = sn.start ?? 0, stop = sn.stop ?? Infinity, c = sn.offset ?? 0;
    if (start > 0 && start <= tEnd) left.set(start, c);
    if (stop > start && stop <= tEnd) left.set(stop, c + (sn.amplitude ?? 1) * Math.sin(2 * Math.PI * (sn.frequency ?? 1) * (stop - start) + (sn.phase ?? 0)));
    for (const x of left.keys()) ts.add(x);
  }
  const sorted = [...ts].sort((a, b) => a - b);
  const t: number[] = [], v: number[] = [];
  for (const x of sorted) {
    if (s && typeof s === "object" && "step" in s && x === s.step.time) {
      t.push(x); v.push(s.step.before ?? 0);
    }
    const l = left.get(x);
    if (l !== undefined) { t.push(x); v.push(l); }
    t.push(x); v.push(evaluate(s, x));
  }
  return { t, v };
}

/** Convert a signal to another kind, keeping what can be kept (its value at t = 0 as a level). */
export function convertSignal(s: Signal | undefined, kind: SignalKind, tEnd = 1): Signal {
  const v0 = evaluate(s, 0, 0);
  switch (kind) {
    case "number": return v0;
    case "table": return s && typeof s === "object" && "table" in s ? s : { table: [[0, v0], [tEnd, v0]] };
    case "step": return s && typeof s === "object" && "step" in s ? s : { step: { time: tEnd / 2, before: v0, after: v0 === 0 ? 1 : 0 } };
    case "sine": return s && typeof s === "object" && "sine" in s ? s : { sine: { amplitude: 1, frequency: 1, phase: 0, offset: v0 } };
  }
}

export type ParseResult<T> = { ok: true; value: T } | { ok: false; error: string };

/** Parse a number the way a user types it: "1e-3", "0,5" (decimal comma), " 12 ". */
export function parseNumber(text: string): ParseResult<number> {
  const t = text.trim().replace(/^(-?\d+),(\d+)$/, "$1.$2");
  if (t === "") return { ok: false, error: "empty" };
  const v = Number(t);
  return Number.isFinite(v) ? { ok: true, value: v } : { ok: false, error: `"${text.trim()}" is not a number` };
}

/** Parse a table typed as lines "t v" (space, tab, comma or semicolon between); time must not decrease. */
export function parseTable(text: string): ParseResult<[number, number][]>;
export function parseTable(text: string, columns: number): ParseResult<number[][]>;
/** Rows of `columns` numbers (default 2: "t value"), the first column not decreasing. */
export function parseTable(text: string, columns = 2): ParseResult<number[][]> {
  const rows: number[][] = [];
  const lines = text.split(/\r?\n/);
  for (let i = 0; i < lines.length; i++) {
    const line = lines[i]!.trim();
    if (line === "" || line.startsWith("#")) continue;
    const parts = line.split(/[\s;,]+/).filter(Boolean);
    if (parts.length !== columns) {
      const what = columns === 2 ? `two numbers "t value"` : `${columns} numbers`;
      return { ok: false, error: `line ${i + 1}: expected ${what}` };
    }
    const row = parts.map(Number);
    if (!row.every(Number.isFinite)) return { ok: false, error: `line ${i + 1}: not a number` };
    const prev = rows[rows.length - 1];
    if (prev && row[0]! < prev[0]!) return { ok: false, error: `line ${i + 1}: ${columns === 2 ? "time" : "the first column"} goes back (${row[0]} < ${prev[0]})` };
    rows.push(row);
  }
  if (rows.length === 0) return { ok: false, error: "a table needs at least one row" };
  return { ok: true, value: rows };
}

export function formatTable(table: ReadonlyArray<readonly number[]>): string {
  return table.map((r) => r.join(" ")).join("\n");
}

/** Parse a list of numbers separated by spaces, commas or semicolons. */
export function parseNumbers(text: string): ParseResult<number[]> {
  const parts = text.split(/[\s;,]+/).filter(Boolean);
  const out: number[] = [];
  for (const p of parts) {
    const v = Number(p);
    if (!Number.isFinite(v)) return { ok: false, error: `"${p}" is not a number` };
    out.push(v);
  }
  if (out.length === 0) return { ok: false, error: "empty" };
  return { ok: true, value: out };
}

/** Short human text of a signal for the canvas. */
export function describeSignal(s: Signal | undefined): string {
  switch (signalKind(s)) {
    case "number": return String(s ?? "");
    case "table": return `table(${(s as { table: unknown[] }).table.length})`;
    case "step": { const st = (s as { step: { time: number; before?: number; after?: number } }).step; return `step ${st.before ?? 0}→${st.after ?? 1} @${st.time}s`; }
    case "sine": {
      const sn = (s as { sine: { amplitude?: number; frequency?: number; start?: number; stop?: number | null } }).sine;
      const g = (x: number) => String(Number(x.toPrecision(4)));
      const start = sn.start ?? 0, stop = sn.stop ?? null;
      const span = stop !== null ? ` ${g(start)}–${g(stop)}s` : start !== 0 ? ` from ${g(start)}s` : "";
      return `sine ${g(sn.amplitude ?? 1)}·${g(sn.frequency ?? 1)}Hz${span}`;
    }
  }
}
