// Chart data assembly: accumulate a streamed run, group series into panels, build Plotly traces.
import type { ResultEvent, Scheme } from "../api/types";
import { DEVICE_KINDS } from "../scheme/catalog";

export interface RunData {
  time: number[];
  series: Record<string, (number | null)[]>;
  events: ResultEvent[];
}

/** Collects the WebSocket messages of one run into columns. */
export class RunAccumulator {
  names: string[] = [];
  tEnd = 0;
  t = 0;
  time: number[] = [];
  columns: (number | null)[][] = [];
  events: ResultEvent[] = [];
  /** increases on every change, so that views can tell when to redraw */
  revision = 0;

  header(series: string[], tEnd: number): void {
    this.names = [...series];
    this.tEnd = tEnd;
    this.time = [];
    this.columns = series.map(() => []);
    this.events = [];
    this.t = 0;
    this.revision++;
  }

  rows(time: number[], rows: (number | null)[][]): void {
    if (time.length !== rows.length) throw new Error(`rows: ${time.length} times but ${rows.length} rows`);
    for (let i = 0; i < time.length; i++) {
      const row = rows[i]!;
      if (row.length !== this.columns.length) throw new Error(`rows: row of ${row.length} values, header has ${this.columns.length}`);
      this.time.push(time[i]!);
      for (let k = 0; k < row.length; k++) this.columns[k]!.push(row[k] ?? null);
    }
    if (time.length) this.t = Math.max(this.t, time[time.length - 1]!);
    this.revision++;
  }

  event(e: ResultEvent): void {
    this.events.push(e);
    this.revision++;
  }

  progress(t: number, tEnd: number): void {
    this.t = Math.max(this.t, t);
    this.tEnd = tEnd;
    this.revision++;
  }

  get fraction(): number {
    return this.tEnd > 0 ? Math.min(1, this.t / this.tEnd) : 0;
  }

  data(): RunData {
    const series: Record<string, (number | null)[]> = {};
    this.names.forEach((n, k) => (series[n] = this.columns[k]!));
    return { time: this.time, series, events: this.events };
  }
}

/** The item a series belongs to: `torque.TC.turbine` -> `TC` (ids never contain a dot). */
export const seriesOwner = (name: string): string => name.split(".")[1] ?? "";
export const seriesQuantity = (name: string): string => name.slice(0, name.indexOf("."));

export type PanelId = "speeds" | "moments" | "clutches" | "friction";

export interface Trace {
  name: string;
  x: number[];
  y: (number | null)[];
  type: "scatter";
  mode: "lines";
  yaxis?: "y" | "y2";
  line?: { shape?: "hv" | "linear"; dash?: "solid" | "dash" | "dot"; width?: number; color?: string };
  opacity?: number;
  visible?: boolean | "legendonly";
  legendgroup?: string;
  meta?: string;
  customdata?: (number | null)[];
  hovertemplate?: string;
}

export interface Panel {
  id: PanelId;
  title: string;
  yTitle: string;
  y2Title?: string;
  /** λ traces sit in lanes of the right axis, one per friction element: ticks name them */
  y2Ticks?: { vals: number[]; text: string[]; range: [number, number] };
  traces: Trace[];
}

const PANEL_META: Record<PanelId, { title: string; yTitle: string; y2Title?: string }> = {
  speeds: { title: "Speeds of the masses", yTitle: "ω, rad/s" },
  moments: { title: "Elastic and internal moments", yTitle: "M, N·m" },
  clutches: { title: "Friction elements: moment and state λ", yTitle: "M, N·m", y2Title: "λ: low locked, high slipping" },
  friction: { title: "Friction power and work", yTitle: "power", y2Title: "work" },
};

function panelOf(name: string, frictionIds: Set<string>): { panel: PanelId; y2: boolean } | null {
  const q = seriesQuantity(name), owner = seriesOwner(name);
  switch (q) {
    case "omega": return { panel: "speeds", y2: false };
    case "torque": return frictionIds.has(owner) ? { panel: "clutches", y2: false } : { panel: "moments", y2: false };
    case "lambda": return { panel: "clutches", y2: true };
    case "power": return { panel: "friction", y2: false };
    case "work": return { panel: "friction", y2: true };
    default: return null;
  }
}

/** Vertical distance between the λ lanes of two friction elements on the right axis. */
export const LAMBDA_LANE = 1.5;

export interface PanelOptions {
  /** ids whose series to show; empty, or owning no series, shows every series */
  focus?: ReadonlySet<string>;
  /** a previous run drawn dashed under the current one */
  overlay?: RunData | null;
  overlayLabel?: string;
}

/** Split a run into the chart panels; panels without series are left out. */
export function buildPanels(run: RunData, scheme: Scheme, opts: PanelOptions = {}): Panel[] {
  const friction = new Set((scheme.devices ?? []).filter((d) => DEVICE_KINDS[d.kind].group === "friction").map((d) => d.id));
  // a selection that owns no series (e.g. a load) hides nothing, so the charts never look empty
  const owners = new Set(Object.keys(run.series).map(seriesOwner));
  const focus = opts.focus && [...opts.focus].some((id) => owners.has(id)) ? opts.focus : null;
  const panels = new Map<PanelId, Panel>();
  const add = (source: RunData, name: string, overlay: boolean) => {
    const where = panelOf(name, friction);
    if (!where) return;
    let p = panels.get(where.panel);
    if (!p) { p = { id: where.panel, ...PANEL_META[where.panel], traces: [] }; panels.set(where.panel, p); }
    const owner = seriesOwner(name);
    const isLambda = seriesQuantity(name) === "lambda";
    const t: Trace = {
      name: overlay ? `${name} (${opts.overlayLabel ?? "previous"})` : name,
      x: source.time,
      y: source.series[name]!,
      type: "scatter",
      mode: "lines",
      meta: owner,
      legendgroup: owner,
    };
    if (where.y2) t.yaxis = "y2";
    if (isLambda) {
      // λ as a step trace in its own lane: lane k spans [LANE·k, LANE·k + 1]; hover shows λ itself
      const lanes = (p.y2Ticks ??= { vals: [], text: [], range: [-0.2, 1.2] });
      let k = lanes.text.indexOf(owner);
      if (k < 0) { k = lanes.text.length; lanes.text.push(owner); lanes.vals.push(LAMBDA_LANE * k + 0.5); lanes.range = [-0.2, LAMBDA_LANE * k + 1.2]; }
      t.customdata = t.y;
      t.y = t.y.map((v) => (v === null ? null : v + LAMBDA_LANE * k));
      t.hovertemplate = `λ ${owner} = %{customdata}<extra></extra>`;
      t.line = { shape: "hv", width: 1.5 };
    }
    if (overlay) { t.line = { ...(t.line ?? {}), dash: "dash", width: 1 }; t.opacity = 0.6; }
    if (focus && !focus.has(owner)) t.visible = "legendonly";
    p.traces.push(t);
  };
  for (const name of Object.keys(run.series)) add(run, name, false);
  if (opts.overlay) for (const name of Object.keys(opts.overlay.series)) add(opts.overlay, name, true);
  const order: PanelId[] = ["speeds", "moments", "clutches", "friction"];
  return order.map((id) => panels.get(id)).filter((p): p is Panel => !!p && p.traces.length > 0);
}

export interface Shape { type: "line"; xref: "x"; yref: "paper"; x0: number; x1: number; y0: number; y1: number; line: { color: string; width: number; dash: "dot" } }
export interface Annotation { x: number; y: number; xref: "x"; yref: "paper"; text: string; showarrow: false; textangle: "-90"; xanchor: "right"; yanchor: "top"; font: { size: number; color: string } }

/** Lock/unlock events as vertical lines with a label, for every panel. */
export function eventMarks(events: ResultEvent[]): { shapes: Shape[]; annotations: Annotation[] } {
  const shapes: Shape[] = [], annotations: Annotation[] = [];
  for (const e of events) {
    const color = e.event === "lock" ? "#1a7f37" : "#c2410c";
    shapes.push({ type: "line", xref: "x", yref: "paper", x0: e.time, x1: e.time, y0: 0, y1: 1, line: { color, width: 1, dash: "dot" } });
    annotations.push({ x: e.time, y: 1, xref: "x", yref: "paper", text: `${e.device} ${e.event}`, showarrow: false, textangle: "-90", xanchor: "right", yanchor: "top", font: { size: 10, color } });
  }
  return { shapes, annotations };
}

/** CSV of a run (header `time,<series…>`), as the server writes it. */
export function toCSV(run: RunData): string {
  const names = Object.keys(run.series);
  const lines = [["time", ...names].join(",")];
  for (let i = 0; i < run.time.length; i++) {
    const row = [String(run.time[i])];
    for (const n of names) { const v = run.series[n]![i]; row.push(v === null || v === undefined ? "" : String(v)); }
    lines.push(row.join(","));
  }
  return lines.join("\n") + "\n";
}

/** Series names that belong to one item (to toggle by clicking it on the canvas). */
export function seriesOf(run: RunData, id: string): string[] {
  return Object.keys(run.series).filter((n) => seriesOwner(n) === id);
}
