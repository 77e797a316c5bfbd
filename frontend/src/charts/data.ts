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

  /** A binary rows message: per row the time, then one value per series (NaN: no value). */
  frame(values: ArrayLike<number>): void {
    const width = this.columns.length + 1;
    if (values.length % width !== 0) throw new Error(`frame: ${values.length} values are not rows of ${width}`);
    const n = values.length / width;
    for (let i = 0; i < n; i++) {
      const o = i * width;
      this.time.push(values[o]!);
      for (let k = 1; k < width; k++) { const v = values[o + k]!; this.columns[k - 1]!.push(Number.isNaN(v) ? null : v); }
    }
    if (n) this.t = Math.max(this.t, values[(n - 1) * width]!);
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

  /** Take a whole finished run at once (e.g. one run of a study). */
  load(run: RunData, tEnd: number): void {
    this.names = Object.keys(run.series);
    this.columns = this.names.map((n) => run.series[n]!);
    this.time = run.time;
    this.events = [...run.events];
    this.tEnd = tEnd;
    this.t = run.time.length ? run.time[run.time.length - 1]! : 0;
    this.revision++;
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

export type PanelId = "speeds" | "moments" | "clutches" | "friction" | "specific" | "temperatures";

export interface Trace {
  /** what the legend shows: quantity, id and label ("ω J4 gearbox input") */
  name: string;
  /** the series of the run ("omega.J4") */
  series: string;
  /** unit of the values, for the hover readout */
  unit?: string;
  /** added to y when drawn (λ lanes); customdata keeps the values themselves */
  yShift?: number;
  /** y is multiplied by it when drawn (speeds in rpm) */
  yScale?: number;
  x: number[];
  y: (number | null)[];
  type: "scatter";
  mode: "lines";
  yaxis?: "y" | "y2";
  line?: { shape?: "hv" | "linear"; dash?: "solid" | "dash" | "dot"; width?: number; color?: string };
  opacity?: number;
  showlegend?: boolean;
  hoverinfo?: "skip";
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
  friction: { title: "Friction power and work", yTitle: "power, W", y2Title: "work, J" },
  specific: { title: "Specific friction power and work (per unit area)", yTitle: "power, W/m²", y2Title: "work, J/m²" },
  temperatures: { title: "Temperatures of friction elements and brake discs", yTitle: "T, K" },
};

const SYMBOL: Record<string, string> = { omega: "ω", torque: "M", lambda: "λ", power: "P", work: "W", temperature: "T" };

function panelOf(name: string, frictionIds: Set<string>, perArea: Set<string>): { panel: PanelId; y2: boolean; unit: string } | null {
  const q = seriesQuantity(name), owner = seriesOwner(name);
  const specific = perArea.has(owner);
  switch (q) {
    case "omega": return { panel: "speeds", y2: false, unit: "rad/s" };
    case "torque": return frictionIds.has(owner) ? { panel: "clutches", y2: false, unit: "N·m" } : { panel: "moments", y2: false, unit: "N·m" };
    case "lambda": return { panel: "clutches", y2: true, unit: "" };
    case "power": return { panel: specific ? "specific" : "friction", y2: false, unit: specific ? "W/m²" : "W" };
    case "work": return { panel: specific ? "specific" : "friction", y2: true, unit: specific ? "J/m²" : "J" };
    case "temperature": return { panel: "temperatures", y2: false, unit: "K" };
    default: return null;
  }
}

/** The legend name of a series: its quantity, the item's id and label ("ω J4 gearbox input"). */
export function seriesLabel(name: string, labels: ReadonlyMap<string, string>): string {
  const q = seriesQuantity(name), owner = seriesOwner(name);
  const rest = name.split(".").slice(2).join(".");
  const label = labels.get(owner);
  return `${SYMBOL[q] ?? q} ${owner}${rest ? ` ${rest}` : ""}${label ? ` ${label}` : ""}`;
}

/** Vertical distance between the λ lanes of two friction elements on the right axis. */
export const LAMBDA_LANE = 1.5;

export interface PanelOptions {
  /** ids whose series to show; empty, or owning no series, shows every series */
  focus?: ReadonlySet<string>;
  /** a previous run drawn dashed under the current one */
  overlay?: RunData | null;
  overlayLabel?: string;
  /** the previous run of a live slider, drawn faint under the current one (no legend, no hover) */
  ghost?: RunData | null;
  /** series the user unticked in the series list (shown in the legend only) */
  hidden?: ReadonlySet<string>;
  /** speeds in rad/s (default) or rpm */
  speedUnit?: "rad/s" | "rpm";
}

export const RPM_PER_RAD_S = 60 / (2 * Math.PI);

/** Plotly's default colours: a series keeps its colour in its overlay and its faint ghost. */
export const COLORWAY = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];
export const GHOST_OPACITY = 0.3;
export const GHOST_COLOR = "#5b6b7c";

/** Split a run into the chart panels; panels without series are left out. */
export function buildPanels(run: RunData, scheme: Scheme, opts: PanelOptions = {}): Panel[] {
  const friction = new Set((scheme.devices ?? []).filter((d) => DEVICE_KINDS[d.kind].group === "friction").map((d) => d.id));
  const perArea = new Set((scheme.devices ?? []).filter((d) => (d.kind === "clutch" || d.kind === "brake") && d.friction_area != null).map((d) => d.id));
  const labels = new Map([...(scheme.masses ?? []), ...(scheme.devices ?? []), ...(scheme.loads ?? [])].filter((x) => x.label).map((x) => [x.id, x.label!]));
  // a selection that owns no series (e.g. a load) hides nothing, so the charts never look empty
  const owners = new Set(Object.keys(run.series).map(seriesOwner));
  const focus = opts.focus && [...opts.focus].some((id) => owners.has(id)) ? opts.focus : null;
  const panels = new Map<PanelId, Panel>();
  const colors = new Map<string, string>(), counts = new Map<PanelId, number>();
  const add = (source: RunData, name: string, overlay: boolean, ghost = false) => {
    const where = panelOf(name, friction, perArea);
    if (!where) return;
    let p = panels.get(where.panel);
    if (!p) {
      p = { id: where.panel, ...PANEL_META[where.panel], traces: [] };
      if (where.panel === "speeds" && opts.speedUnit === "rpm") p.yTitle = "n, rpm";
      panels.set(where.panel, p);
    }
    const owner = seriesOwner(name);
    const isLambda = seriesQuantity(name) === "lambda";
    const label = seriesLabel(name, labels);
    const t: Trace = {
      name: ghost ? `${label} (previous)` : overlay ? `${label} (${opts.overlayLabel ?? "previous"})` : label,
      series: name,
      x: source.time,
      y: source.series[name]!,
      type: "scatter",
      mode: "lines",
      meta: owner,
      legendgroup: owner,
    };
    if (where.y2) t.yaxis = "y2";
    if (where.unit) { t.unit = where.unit; t.hovertemplate = `%{y:.5g} ${where.unit}`; }
    if (where.panel === "speeds" && opts.speedUnit === "rpm") { t.yScale = RPM_PER_RAD_S; t.unit = "rpm"; t.hovertemplate = "%{y:.5g} rpm"; }
    if (isLambda) {
      // λ as a step trace in its own lane: lane k spans [LANE·k, LANE·k + 1]; hover shows λ itself
      const lanes = (p.y2Ticks ??= { vals: [], text: [], range: [-0.2, 1.2] });
      let k = lanes.text.indexOf(owner);
      if (k < 0) { k = lanes.text.length; lanes.text.push(owner); lanes.vals.push(LAMBDA_LANE * k + 0.5); lanes.range = [-0.2, LAMBDA_LANE * k + 1.2]; }
      // shifted when drawn (after decimation): no copy of the full series on every redraw
      t.customdata = t.y;
      t.yShift = LAMBDA_LANE * k;
      t.hovertemplate = `λ ${owner} = %{customdata}<extra></extra>`;
      t.line = { shape: "hv", width: 1.5 };
    }
    let color = colors.get(name);
    if (!color) { const k = counts.get(where.panel) ?? 0; counts.set(where.panel, k + 1); color = COLORWAY[k % COLORWAY.length]!; colors.set(name, color); }
    t.line = { ...(t.line ?? {}), color };
    if (overlay) { t.line = { ...t.line, dash: "dash", width: 1 }; t.opacity = 0.6; }
    if (ghost) { t.line = { ...t.line, width: 1 }; t.opacity = GHOST_OPACITY; t.showlegend = false; t.hoverinfo = "skip"; delete t.hovertemplate; }
    if ((focus && !focus.has(owner)) || opts.hidden?.has(name)) t.visible = "legendonly";
    p.traces.push(t);
  };
  for (const name of Object.keys(run.series)) add(run, name, false);
  if (opts.overlay) for (const name of Object.keys(opts.overlay.series)) add(opts.overlay, name, true);
  if (opts.ghost) for (const name of Object.keys(opts.ghost.series)) add(opts.ghost, name, false, true);
  const order: PanelId[] = ["speeds", "moments", "clutches", "friction", "specific", "temperatures"];
  return order.map((id) => panels.get(id)).filter((p): p is Panel => !!p && p.traces.length > 0);
}

export interface Shape { type: "line"; xref: "x"; yref: "paper"; x0: number; x1: number; y0: number; y1: number; line: { color: string; width: number; dash: "dot" } }
export interface Annotation { x: number; y: number; xref: "x"; yref: "paper"; text: string; showarrow: false; textangle: "-90"; xanchor: "right"; yanchor: "top"; font: { size: number; color: string } }

/** Lock/unlock events as vertical lines with a label, for every panel. */
export function eventMarks(events: ResultEvent[], span = 0): { shapes: Shape[]; annotations: Annotation[] } {
  const shapes: Shape[] = [], annotations: Annotation[] = [];
  // labels of events closer than 2 % of the shown span step down, so that they do not overprint
  const near = span > 0 ? span * 0.02 : 0;
  let lastTime = -Infinity, level = 0;
  for (const e of [...events].sort((a, b) => a.time - b.time)) {
    const color = e.event === "lock" ? "#1a7f37" : "#c2410c";
    level = e.time - lastTime < near ? (level + 1) % 4 : 0;
    lastTime = e.time;
    shapes.push({ type: "line", xref: "x", yref: "paper", x0: e.time, x1: e.time, y0: 0, y1: 1, line: { color, width: 1, dash: "dot" } });
    annotations.push({ x: e.time, y: 1 - 0.24 * level, xref: "x", yref: "paper", text: `${e.device} ${e.event}`, showarrow: false, textangle: "-90", xanchor: "right", yanchor: "top", font: { size: 10, color } });
  }
  return { shapes, annotations };
}

/** The faint previous-run traces of a panel, already decimated, as one trace per y-axis: the series
 * one after the other with a gap (null) between them, so that Plotly draws one path instead of one
 * per series. They come first (drawn underneath); the other traces follow as they are. */
export function mergeGhosts(traces: Record<string, unknown>[]): Record<string, unknown>[] {
  const out: Record<string, unknown>[] = [];
  const merged = new Map<string, { x: (number | null)[]; y: (number | null)[] }>();
  for (const t of traces) {
    const ghost = t.hoverinfo === "skip" && t.showlegend === false;
    if (!ghost) { out.push(t); continue; }
    if (t.visible === "legendonly") continue; // a series the user hid: its ghost too
    const axis = (t.yaxis as string | undefined) ?? "y";
    let m = merged.get(axis);
    if (!m) { m = { x: [], y: [] }; merged.set(axis, m); }
    const xs = t.x as number[], ys = t.y as (number | null)[];
    for (let i = 0; i < xs.length; i++) { m.x.push(xs[i]!); m.y.push(ys[i] ?? null); }
    m.x.push(null); m.y.push(null);
  }
  const ghosts: Record<string, unknown>[] = [];
  for (const [axis, m] of merged) {
    ghosts.push({
      type: "scatter", mode: "lines", name: "previous run", x: m.x, y: m.y, yaxis: axis, connectgaps: false,
      line: { color: GHOST_COLOR, width: 1 }, opacity: GHOST_OPACITY, showlegend: false, hoverinfo: "skip", meta: "",
    });
  }
  return [...ghosts, ...out];
}

/** The scheme of a live-slider run while the slider moves: its output grid no finer than
 * `columns` points over the run (one per pixel column of the charts); the same scheme when its
 * own grid is already that coarse. */
export function previewScheme(scheme: Scheme, columns: number): Scheme {
  const sim = scheme.simulation;
  const own = sim.output_interval ?? sim.t_end / 1000;
  const coarse = sim.t_end / Math.max(1, Math.floor(columns));
  return coarse > own ? { ...scheme, simulation: { ...sim, output_interval: coarse } } : scheme;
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

// --- drawing: decimation ---------------------------------------------------------------------

/** Indices of the points to draw so that a line looks the same at `columns` pixel columns over
 * [x0, x1]: per column the first, the lowest, the highest and the last point (min/max
 * decimation keeps every peak), plus one point on each side of the range. All indices when
 * there are few enough points. `x` is increasing. */
export function decimationIndices(x: ArrayLike<number>, y: ArrayLike<number | null>, x0: number, x1: number, columns: number): number[] | null {
  const n = x.length;
  if (n <= 4 * columns || !(x1 > x0)) return null;
  // first index with x >= x0, first index with x > x1 (binary search)
  const lower = (v: number, strict: boolean) => { let lo = 0, hi = n; while (lo < hi) { const m = (lo + hi) >> 1; if (strict ? x[m]! <= v : x[m]! < v) lo = m + 1; else hi = m; } return lo; };
  const i0 = Math.max(0, lower(x0, false) - 1), i1 = Math.min(n, lower(x1, true) + 1);
  if (i1 - i0 <= 4 * columns) { const all: number[] = []; for (let i = i0; i < i1; i++) all.push(i); return all; }
  const out: number[] = [];
  const width = (x1 - x0) / columns;
  let col = -2, first = -1, last = -1, lo = -1, hi = -1;
  const flush = () => {
    if (first < 0) return;
    const pick = [first, lo, hi, last].filter((v, k, a) => v >= 0 && a.indexOf(v) === k).sort((a, b) => a - b);
    for (const p of pick) out.push(p);
  };
  for (let i = i0; i < i1; i++) {
    const c = Math.floor((x[i]! - x0) / width);
    if (c !== col) { flush(); col = c; first = i; lo = -1; hi = -1; }
    last = i;
    const v = y[i];
    if (v === null || v === undefined || Number.isNaN(v)) { lo = lo < 0 ? i : lo; hi = hi < 0 ? i : hi; continue; }
    if (lo < 0 || y[lo] === null || v < (y[lo] as number)) lo = i;
    if (hi < 0 || y[hi] === null || v > (y[hi] as number)) hi = i;
  }
  flush();
  return out;
}

/** The Plotly trace drawn for a trace: decimated to `columns` over the visible range, λ lanes
 * shifted. The run's full data (downloads) is never touched. */
export function drawTrace(t: Trace, x0: number, x1: number, columns: number): Record<string, unknown> {
  const idx = decimationIndices(t.x, t.y, x0, x1, columns);
  const pick = <T>(a: T[]): T[] => (idx ? idx.map((i) => a[i]!) : a);
  const shift = t.yShift ?? 0, scale = t.yScale ?? 1;
  const ys = pick(t.y);
  const { series: _s, yShift: _y, yScale: _k, unit: _u, ...rest } = t;
  void _s; void _y; void _k; void _u;
  const out: Record<string, unknown> = { ...rest, x: pick(t.x), y: shift || scale !== 1 ? ys.map((v) => (v === null ? null : v * scale + shift)) : ys };
  if (t.customdata) out.customdata = pick(t.customdata);
  return out;
}
