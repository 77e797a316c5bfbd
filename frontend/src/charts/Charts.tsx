// Result charts (Plotly's basic partial bundle, loaded in parallel with the editor): one per panel,
// x-axis zoom linked across panels. What is drawn is decimated to the chart's pixel columns
// (min/max per column, data.ts); the run keeps every point for downloads. Redraws are bounded:
// one at a time, panels drawn one per task, the next no sooner than twice the last one took.
// While a live slider is dragged, its preview runs are painted quickly over the axes Plotly drew
// last (quick.ts); the run on release, and every other run, is drawn by Plotly.
import { useCallback, useEffect, useLayoutEffect, useRef, useState, type ReactElement } from "react";
import type PlotlyT from "plotly.js-cartesian-dist-min";
import type { PlotlyHTMLElement } from "plotly.js-cartesian-dist-min";
import type { ResultEvent } from "../api/types";
import { drawTrace, eventMarks, mergeGhosts, type Panel } from "./data";
import { nextPaint } from "./paint";
import { axesUsed, fits, frameOf, paint, traceSignature } from "./quick";

type PlotlyLib = typeof PlotlyT;
let plotlyPromise: Promise<PlotlyLib> | null = null;
export function loadPlotly(): Promise<PlotlyLib> {
  plotlyPromise ??= import("plotly.js-cartesian-dist-min").then((m) => m.default);
  return plotlyPromise;
}

/** Nothing leaves the machine: no cloud or Chart Studio buttons, no logo. */
export const PLOT_CONFIG = {
  displaylogo: false,
  responsive: true,
  showSendToCloud: false,
  showEditInChartStudio: false,
  showLink: false,
  modeBarButtonsToRemove: ["sendDataToCloud", "editInChartStudio", "lasso2d", "select2d"],
};

/** The width in pixels of the first chart on the page (its pixel columns), or `fallback`. */
export function chartColumns(fallback = 600): number {
  const el = document.querySelector<HTMLElement>("[data-testid=charts] .chart");
  return Math.max(100, Math.round(el?.clientWidth || fallback));
}

/** The least time between two redraws while a run streams, ms. */
export const MIN_REDRAW_MS = 150;

interface Props {
  panels: Panel[]; events: ResultEvent[]; tEnd: number; revision: number; onPick?: (id: string) => void; large?: boolean; height?: number;
  /** draw the next change at once, without the streaming throttle (a finished live-slider run) */
  immediate?: boolean;
  /** the run is a preview while a slider is dragged: paint it quickly over the axes Plotly drew
   * last, where it fits them (see quick.ts) */
  quick?: boolean;
  /** a label of what is drawn: once it is on screen it is written to the container's
   * data-drawn-key, with the time (performance.now()) in data-drawn-at, and the time the charts
   * in view were on screen (they are drawn first) in data-drawn-visible-at */
  drawKey?: string;
}

const nextTask = () => new Promise<void>((r) => setTimeout(r, 0));
/** Whether an element is at least partly inside the window and its scrolling box. */
function inView(el: HTMLElement | undefined): boolean {
  if (!el) return false;
  const r = el.getBoundingClientRect();
  const scroller = el.closest<HTMLElement>(".tab-body")?.getBoundingClientRect();
  const top = Math.max(0, scroller?.top ?? 0), bottom = Math.min(window.innerHeight, scroller?.bottom ?? Infinity);
  return r.bottom > top && r.top < bottom && r.width > 0;
}


/** The canvas of a chart's quick redraws (made on first use, kept over Plotly's drawing). */
function quickLayer(el: HTMLElement): HTMLCanvasElement {
  let c = el.querySelector<HTMLCanvasElement>(":scope > canvas.quick-layer");
  if (!c) {
    c = document.createElement("canvas");
    c.className = "quick-layer";
    c.setAttribute("aria-hidden", "true");
    el.appendChild(c);
  }
  return c;
}

export function Charts({ panels, events, tEnd, revision, onPick, large = false, height = 290, immediate = false, quick = false, drawKey = "" }: Props): ReactElement {
  const [plotly, setPlotly] = useState<PlotlyLib | null>(null);
  const [failed, setFailed] = useState<string | null>(null);
  const [zoom, setZoom] = useState(0);
  const xRange = useRef<[number, number] | null>(null);
  const divs = useRef(new Map<string, HTMLDivElement>());
  const syncing = useRef(false);
  // the latest props to draw, and the redraw loop's state
  const latest = useRef({ panels, events, tEnd, large, onPick, height, immediate, quick, drawKey });
  latest.current = { panels, events, tEnd, large, onPick, height, immediate, quick, drawKey };
  // per chart, what Plotly drew last (its layout and traces without their data): a quick redraw
  // needs the same
  const plotted = useRef(new Map<string, string>());
  const box = useRef<HTMLDivElement>(null);
  const busy = useRef(false);
  const dirty = useRef(false);
  const lastEnd = useRef(0);
  const lastCost = useRef(0);
  const timer = useRef<number | null>(null);
  const alive = useRef(true);
  const revisionCount = useRef(0);
  useEffect(() => () => { alive.current = false; if (timer.current !== null) clearTimeout(timer.current); }, []);

  useEffect(() => { loadPlotly().then(setPlotly, (e: unknown) => setFailed(String(e))); }, []);

  const bind = useCallback((gd: PlotlyHTMLElement, id: string, lib: PlotlyLib) => {
    gd.on("plotly_relayout", (e) => {
      if (syncing.current) return;
      const t = latest.current.tEnd;
      let update: Record<string, unknown> | null = null;
      const r0 = e["xaxis.range[0]"], r1 = e["xaxis.range[1]"], r = e["xaxis.range"];
      if (typeof r0 === "number" && typeof r1 === "number") { xRange.current = [r0, r1]; update = { "xaxis.range": [r0, r1], "xaxis.autorange": false }; }
      else if (Array.isArray(r)) { xRange.current = [Number(r[0]), Number(r[1])]; update = { "xaxis.range": xRange.current, "xaxis.autorange": false }; }
      else if (e["xaxis.autorange"]) { xRange.current = null; update = { "xaxis.range": [0, t], "xaxis.autorange": false }; }
      if (!update) return;
      syncing.current = true;
      const others = [...divs.current.entries()].filter(([k]) => k !== id).map(([, el]) => lib.relayout(el, update!));
      // then redraw at full resolution inside the new range
      void Promise.allSettled(others).finally(() => { syncing.current = false; setZoom((z) => z + 1); });
    });
    gd.on("plotly_click", (e) => { const m = e.points[0]?.data.meta; const pick = latest.current.onPick; if (m && pick) pick(m); });
  }, []);

  const drawAll = useCallback(async (lib: PlotlyLib) => {
    const { panels: ps, events: evs, tEnd: t, large: big, height: h, drawKey: key, immediate: now, quick: fast } = latest.current;
    const [x0, x1] = xRange.current ?? [0, t];
    const marks = eventMarks(evs, x1 - x0);
    const mark = key && box.current && box.current.dataset.drawnKey !== key ? key : "";
    // the charts in view first; then, after they are on screen, the ones scrolled away
    const shown = ps.filter((p) => inView(divs.current.get(p.id)));
    const order = [...shown, ...ps.filter((p) => !shown.includes(p))];
    for (const [i, p] of order.entries()) {
      const el = divs.current.get(p.id);
      if (!el || !alive.current) continue;
      const columns = Math.max(100, Math.round(el.clientWidth || 600));
      const base = big ? Math.max(460, h) : h;
      const layout: Record<string, unknown> = {
        title: { text: p.title, font: { size: big ? 20 : 13 }, x: 0.01, xanchor: "left" },
        margin: { l: big ? 72 : 56, r: p.y2Title && !p.y2Ticks ? 56 : 16, t: big ? 40 : 30, b: 30 },
        height: base,
        hovermode: "x unified",
        showlegend: true,
        legend: { orientation: "v", x: p.y2Title && !p.y2Ticks ? 1.1 : 1.01, y: 1, font: { size: big ? 15 : 10 } },
        xaxis: { ticksuffix: " s", range: xRange.current ?? [0, t], autorange: false },
        yaxis: { title: { text: p.yTitle }, zeroline: true },
        shapes: marks.shapes,
        annotations: marks.annotations,
        uirevision: p.id,
        // the data arrays may be the same objects, grown: tell Plotly.react they changed
        datarevision: ++revisionCount.current,
        font: { family: "system-ui, sans-serif", size: big ? 16 : 11 },
      };
      if (p.y2Ticks) {
        // moments above, one λ lane per friction element below (a step trace: low = locked)
        const lanes = p.y2Ticks.text.length;
        const split = Math.min(0.55, 0.12 + 0.06 * lanes);
        layout.height = base + Math.max(0, lanes - 3) * (big ? 22 : 14);
        layout.yaxis = { ...(layout.yaxis as object), domain: [split + 0.06, 1] };
        layout.yaxis2 = { domain: [0, split], range: p.y2Ticks.range, tickvals: p.y2Ticks.vals, ticktext: p.y2Ticks.text, autorange: false, zeroline: false, title: { text: "λ", font: { size: 10 } } };
      } else if (p.y2Title) layout.yaxis2 = { title: { text: p.y2Title }, overlaying: "y", side: "right", showgrid: false };
      // the faint previous run of a live slider is drawn under the current one, as one path per axis
      const traces = mergeGhosts(p.traces.map((tr) => drawTrace(tr, x0, x1, columns)));
      el.dataset.drawn = String(Math.max(0, ...traces.map((tr) => (tr.x as unknown[]).length)));
      const { datarevision: _r, shapes: _s, annotations: _a, ...fixed } = layout;
      void _r; void _s; void _a;
      const signature = JSON.stringify(fixed) + traceSignature(traces);
      const frame = fast && plotted.current.get(p.id) === signature ? frameOf(el, axesUsed(traces)) : null;
      const q = el as HTMLElement & { quickTraces?: Record<string, unknown>[] };
      if (frame && fits(traces, frame)) {
        // a preview while dragging: painted over the axes Plotly drew (quick.ts)
        paint(quickLayer(el), traces, frame, marks);
        el.classList.add("quick");
        q.quickTraces = traces;
      } else {
        const gd = await lib.react(el, traces, layout, PLOT_CONFIG);
        el.classList.remove("quick");
        delete q.quickTraces;
        plotted.current.set(p.id, signature);
        // the mode bar's buttons stay usable with the mouse but leave the tab order
        for (const b of el.querySelectorAll(".modebar-btn")) b.setAttribute("tabindex", "-1");
        const g = gd as unknown as { _vsdynBound?: boolean };
        if (!g._vsdynBound) { g._vsdynBound = true; bind(gd, p.id, lib); }
      }
      if (mark && i === shown.length - 1) {
        await nextPaint();
        if (box.current) box.current.dataset.drawnVisibleAt = performance.now().toFixed(1);
      } else if (!now) await nextTask(); // one panel per task: the page stays responsive between them
    }
    if (mark) {
      if (!shown.length && box.current) box.current.dataset.drawnVisibleAt = "";
      await nextPaint();
      if (box.current) { box.current.dataset.drawnAt = performance.now().toFixed(1); box.current.dataset.drawnKey = mark; }
    }
  }, [bind]);



  // a redraw loop: never two at once, never sooner than MIN_REDRAW_MS (or twice the last cost)
  const request = useCallback(() => {
    if (!plotly) return;
    dirty.current = true;
    if (busy.current || timer.current !== null) return;
    const wait = latest.current.immediate ? 0 : Math.max(0, lastEnd.current + Math.max(MIN_REDRAW_MS, 2 * lastCost.current) - performance.now());
    const go = () => {
      timer.current = null;
      if (!alive.current || !dirty.current) return;
      dirty.current = false;
      busy.current = true;
      const t0 = performance.now();
      drawAll(plotly).catch((e: unknown) => console.error("chart redraw failed", e)).finally(() => {
        busy.current = false;
        lastEnd.current = performance.now();
        lastCost.current = lastEnd.current - t0;
        if (dirty.current && alive.current) request();
      });
    };
    if (wait <= 0 && (lastEnd.current === 0 || latest.current.immediate)) go();
    else timer.current = window.setTimeout(go, wait);
  }, [plotly, drawAll]);

  // a layout effect: a redraw that goes at once (a finished live run) starts before the browser
  // paints the render that brought it, so that its charts are on that frame, not one later
  useLayoutEffect(() => { request(); }, [request, panels, events, tEnd, revision, large, zoom, height, drawKey]);

  useEffect(() => () => { if (plotly) for (const el of divs.current.values()) plotly.purge(el); }, [plotly]);

  if (failed) return <p className="error">Could not load the charts: {failed}</p>;
  return (
    <div className={`charts${large ? " large" : ""}`} data-testid="charts" ref={box}>
      {!plotly && <p className="muted">Loading charts…</p>}
      {panels.map((p) => (
        <div key={p.id} className="chart" style={{ minHeight: large ? Math.max(460, height) : height }} data-testid={`chart-${p.id}`} data-traces={p.traces.length} data-points={p.traces[0]?.x.length ?? 0}
          ref={(el) => { if (el) divs.current.set(p.id, el); else divs.current.delete(p.id); }} />
      ))}
    </div>
  );
}
