// The quick redraw of a chart while a live slider is dragged. Plotly's full redraw of one chart
// (`Plotly.react` with new data: defaults, autorange, axes, legend, SVG paths) costs 40–90 ms
// per chart on a 2-core machine; three are in view. While the slider is held, the new run's
// traces and its lock/unlock marks are painted instead on a canvas laid over the plot area that
// Plotly drew last, on the axes Plotly drew (their ranges and pixel boxes): a few ms for all
// charts. Plotly's own trace, mark and hover layers are hidden meanwhile; its axes, titles and
// legend stay (the series are the same). A chart is redrawn by Plotly instead when the new data
// leaves an autoranged axis, or the traces or the layout differ from what Plotly drew; and every
// run that is not a preview while dragging (the one on release too) is drawn by Plotly.
import type { Annotation, Shape } from "./data";

/** One axis as Plotly drew it: its pixel box (from the chart's left or top edge) and range. */
export interface AxisBox { offset: number; length: number; range: [number, number]; auto: boolean }

/** The axes of a chart as Plotly drew them last; the y axes by trace axis name ("y", "y2"). */
export interface Frame {
  width: number; height: number;
  /** the plot area (all subplots), from the chart's top left corner */
  plot: { l: number; t: number; w: number; h: number };
  x: AxisBox;
  y: Record<string, AxisBox>;
}

type Drawn = Record<string, unknown>;
interface LineStyle { color?: string; width?: number; dash?: string; shape?: string }

interface PlotlyAxis { _offset?: unknown; _length?: unknown; range?: unknown; autorange?: unknown; type?: unknown }

function axisBox(ax: PlotlyAxis | undefined): AxisBox | null {
  if (!ax || (ax.type !== undefined && ax.type !== "linear")) return null;
  const r = ax.range;
  if (typeof ax._offset !== "number" || typeof ax._length !== "number" || !Array.isArray(r) || r.length !== 2) return null;
  const r0 = Number(r[0]), r1 = Number(r[1]);
  if (!Number.isFinite(r0) || !Number.isFinite(r1) || !(r1 > r0) || !(ax._length > 0)) return null;
  return { offset: ax._offset, length: ax._length, range: [r0, r1], auto: ax.autorange === true };
}

/** The frame of a chart that Plotly has drawn (its `_fullLayout`, a private but stable part of
 * plotly.js 2–4), or null when it cannot be read (not drawn, a non-linear axis). */
export function frameOf(gd: unknown, axes: readonly string[]): Frame | null {
  const fl = (gd as { _fullLayout?: Record<string, unknown> } | null)?._fullLayout;
  if (!fl) return null;
  const size = fl._size as { l?: number; t?: number; w?: number; h?: number } | undefined;
  const x = axisBox(fl.xaxis as PlotlyAxis | undefined);
  if (!size || !x || typeof fl.width !== "number" || typeof fl.height !== "number") return null;
  const y: Record<string, AxisBox> = {};
  for (const name of axes) {
    const b = axisBox(fl[name === "y" ? "yaxis" : `yaxis${name.slice(1)}`] as PlotlyAxis | undefined);
    if (!b) return null;
    y[name] = b;
  }
  return { width: fl.width, height: fl.height, plot: { l: size.l ?? 0, t: size.t ?? 0, w: size.w ?? 0, h: size.h ?? 0 }, x, y };
}

/** The y axes the drawn traces use. */
export function axesUsed(traces: readonly Drawn[]): string[] {
  return [...new Set(traces.map((t) => (t.yaxis as string | undefined) ?? "y"))];
}

const shown = (t: Drawn) => t.visible !== "legendonly" && t.visible !== false;

/** Whether every value of the visible traces lies inside its y axis' range, for the axes Plotly
 * autoranged (a fixed range, like the λ lanes', clips by design). */
export function fits(traces: readonly Drawn[], frame: Frame): boolean {
  for (const t of traces) {
    if (!shown(t)) continue;
    const ax = frame.y[(t.yaxis as string | undefined) ?? "y"];
    if (!ax) return false;
    if (!ax.auto) continue;
    const [r0, r1] = ax.range;
    for (const v of t.y as (number | null)[]) {
      if (v === null || v === undefined || Number.isNaN(v)) continue;
      if (v < r0 || v > r1) return false;
    }
  }
  return true;
}

/** What must be the same as in Plotly's last drawing for a quick redraw: per trace its name,
 * axis, visibility and style (not its data). */
export function traceSignature(traces: readonly Drawn[]): string {
  return JSON.stringify(traces.map((t) => [t.name, t.yaxis ?? "y", t.visible ?? true, t.opacity ?? 1, t.line ?? null, t.showlegend ?? true]));
}

/** Plotly's dash patterns (its Drawing.dashStyle), in px for a line of width `w`. */
export function dashPattern(dash: string | undefined, w: number): number[] {
  const d = Math.max(w, 3);
  if (dash === "dot") return [d, d];
  if (dash === "dash") return [3 * d, 3 * d];
  if (dash === "longdash") return [5 * d, 5 * d];
  if (dash === "dashdot") return [3 * d, d, d, d];
  return [];
}

/** Pixel position of a value on an axis box (x grows to the right, y upwards). */
export const px = (ax: AxisBox, v: number) => ax.offset + ((v - ax.range[0]) / (ax.range[1] - ax.range[0])) * ax.length;
export const py = (ax: AxisBox, v: number) => ax.offset + ax.length - ((v - ax.range[0]) / (ax.range[1] - ax.range[0])) * ax.length;

const DEFAULT_COLOR = "#1f77b4";

/** Paint the traces (in order: the first underneath) and the event marks on `canvas`, sized to
 * the chart; `dpr` is the device pixel ratio. */
export function paint(canvas: HTMLCanvasElement, traces: readonly Drawn[], frame: Frame, marks: { shapes: Shape[]; annotations: Annotation[] }, dpr = window.devicePixelRatio || 1): void {
  const wPx = Math.round(frame.width * dpr), hPx = Math.round(frame.height * dpr);
  if (canvas.width !== wPx || canvas.height !== hPx) { canvas.width = wPx; canvas.height = hPx; }
  canvas.style.width = `${frame.width}px`;
  canvas.style.height = `${frame.height}px`;
  const ctx = canvas.getContext("2d");
  if (!ctx) throw new Error("no 2d context");
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, frame.width, frame.height);
  const X = frame.x;
  for (const t of traces) {
    if (!shown(t)) continue;
    const Y = frame.y[(t.yaxis as string | undefined) ?? "y"];
    if (!Y) continue;
    const line = (t.line ?? {}) as LineStyle;
    const w = line.width ?? 2;
    ctx.save();
    ctx.beginPath();
    ctx.rect(X.offset, Y.offset, X.length, Y.length);
    ctx.clip();
    ctx.globalAlpha = typeof t.opacity === "number" ? t.opacity : 1;
    ctx.strokeStyle = line.color ?? DEFAULT_COLOR;
    ctx.lineWidth = w;
    ctx.lineJoin = "round";
    ctx.setLineDash(dashPattern(line.dash, w));
    const xs = t.x as (number | null)[], ys = t.y as (number | null)[];
    const hv = line.shape === "hv";
    ctx.beginPath();
    let open = false, lastY = 0;
    for (let i = 0; i < xs.length; i++) {
      const xv = xs[i], yv = ys[i];
      if (xv === null || xv === undefined || yv === null || yv === undefined || Number.isNaN(yv)) { open = false; continue; }
      const a = px(X, xv), b = py(Y, yv);
      if (!open) { ctx.moveTo(a, b); open = true; }
      else { if (hv) ctx.lineTo(a, lastY); ctx.lineTo(a, b); }
      lastY = b;
    }
    ctx.stroke();
    ctx.restore();
  }
  // lock / unlock marks: a dotted line over the whole plot height, its label to the left, turned
  const top = frame.plot.t, height = frame.plot.h;
  ctx.save();
  ctx.beginPath();
  ctx.rect(X.offset, top, X.length, height);
  ctx.clip();
  for (const s of marks.shapes) {
    const a = px(X, s.x0);
    ctx.beginPath();
    ctx.strokeStyle = s.line.color;
    ctx.lineWidth = s.line.width;
    ctx.setLineDash(dashPattern(s.line.dash, s.line.width));
    ctx.moveTo(a, top + height * (1 - s.y0));
    ctx.lineTo(a, top + height * (1 - s.y1));
    ctx.stroke();
  }
  ctx.restore();
  for (const n of marks.annotations) {
    const a = px(X, n.x);
    if (a < X.offset || a > X.offset + X.length) continue;
    ctx.save();
    ctx.translate(a, top + height * (1 - n.y));
    ctx.rotate(-Math.PI / 2);
    ctx.fillStyle = n.font.color;
    ctx.font = `${n.font.size}px system-ui, sans-serif`;
    ctx.textAlign = "right";
    ctx.textBaseline = "bottom";
    ctx.fillText(n.text, -2, -1);
    ctx.restore();
  }
}
