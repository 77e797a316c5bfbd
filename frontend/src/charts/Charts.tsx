// Result charts (Plotly, loaded on demand): one per panel, x-axis zoom linked across panels.
import { useEffect, useRef, useState, type ReactElement } from "react";
import type PlotlyT from "plotly.js-basic-dist-min";
import type { PlotlyHTMLElement } from "plotly.js-basic-dist-min";
import type { ResultEvent } from "../api/types";
import { eventMarks, type Panel } from "./data";

type PlotlyLib = typeof PlotlyT;
let plotlyPromise: Promise<PlotlyLib> | null = null;
export function loadPlotly(): Promise<PlotlyLib> {
  plotlyPromise ??= import("plotly.js-basic-dist-min").then((m) => m.default);
  return plotlyPromise;
}

interface Props { panels: Panel[]; events: ResultEvent[]; tEnd: number; revision: number; onPick?: (id: string) => void }

export function Charts({ panels, events, tEnd, revision, onPick }: Props): ReactElement {
  const [plotly, setPlotly] = useState<PlotlyLib | null>(null);
  const [failed, setFailed] = useState<string | null>(null);
  const xRange = useRef<[number, number] | null>(null);
  const divs = useRef(new Map<string, HTMLDivElement>());
  const syncing = useRef(false);

  useEffect(() => { loadPlotly().then(setPlotly, (e: unknown) => setFailed(String(e))); }, []);

  useEffect(() => {
    if (!plotly) return;
    const marks = eventMarks(events);
    for (const p of panels) {
      const el = divs.current.get(p.id);
      if (!el) continue;
      const layout: Record<string, unknown> = {
        title: { text: p.title, font: { size: 13 }, x: 0.01, xanchor: "left" },
        margin: { l: 56, r: p.y2Title && !p.y2Ticks ? 56 : 16, t: 30, b: 30 },
        height: 290,
        hovermode: "x unified",
        showlegend: true,
        legend: { orientation: "v", x: p.y2Title && !p.y2Ticks ? 1.1 : 1.01, y: 1, font: { size: 10 } },
        xaxis: { ticksuffix: " s", range: xRange.current ?? [0, tEnd], autorange: false },
        yaxis: { title: { text: p.yTitle }, zeroline: true },
        shapes: marks.shapes,
        annotations: marks.annotations,
        uirevision: p.id,
        datarevision: revision,
        font: { family: "system-ui, sans-serif", size: 11 },
      };
      if (p.y2Ticks) {
        // moments above, one λ lane per friction element below (a step trace: low = locked)
        const lanes = p.y2Ticks.text.length;
        const split = Math.min(0.55, 0.12 + 0.06 * lanes);
        layout.height = 290 + Math.max(0, lanes - 3) * 14;
        layout.yaxis = { ...(layout.yaxis as object), domain: [split + 0.06, 1] };
        layout.yaxis2 = { domain: [0, split], range: p.y2Ticks.range, tickvals: p.y2Ticks.vals, ticktext: p.y2Ticks.text, autorange: false, zeroline: false, title: { text: "λ", font: { size: 10 } } };
      } else if (p.y2Title) layout.yaxis2 = { title: { text: p.y2Title }, overlaying: "y", side: "right", showgrid: false };
      void plotly.react(el, p.traces, layout, { displaylogo: false, responsive: true }).then((gd) => {
        if ((gd as unknown as { _vsdynBound?: boolean })._vsdynBound) return;
        (gd as unknown as { _vsdynBound?: boolean })._vsdynBound = true;
        bind(gd, p.id);
      });
    }
    function bind(gd: PlotlyHTMLElement, id: string) {
      gd.on("plotly_relayout", (e) => {
        if (syncing.current) return;
        let update: Record<string, unknown> | null = null;
        const r0 = e["xaxis.range[0]"], r1 = e["xaxis.range[1]"], r = e["xaxis.range"];
        if (typeof r0 === "number" && typeof r1 === "number") { xRange.current = [r0, r1]; update = { "xaxis.range": [r0, r1], "xaxis.autorange": false }; }
        else if (Array.isArray(r)) { xRange.current = [Number(r[0]), Number(r[1])]; update = { "xaxis.range": xRange.current, "xaxis.autorange": false }; }
        else if (e["xaxis.autorange"]) { xRange.current = null; update = { "xaxis.range": [0, tEnd], "xaxis.autorange": false }; }
        if (!update || !plotly) return;
        syncing.current = true;
        const others = [...divs.current.entries()].filter(([k]) => k !== id).map(([, el]) => plotly.relayout(el, update!));
        void Promise.allSettled(others).finally(() => { syncing.current = false; });
      });
      gd.on("plotly_click", (e) => { const m = e.points[0]?.data.meta; if (m && onPick) onPick(m); });
    }
  }, [plotly, panels, events, tEnd, revision, onPick]);

  useEffect(() => () => { if (plotly) for (const el of divs.current.values()) plotly.purge(el); }, [plotly]);

  if (failed) return <p className="error">Could not load the charts: {failed}</p>;
  return (
    <div className="charts" data-testid="charts">
      {!plotly && <p className="muted">Loading charts…</p>}
      {panels.map((p) => (
        <div key={p.id} className="chart" data-testid={`chart-${p.id}`} data-traces={p.traces.length} data-points={p.traces[0]?.x.length ?? 0}
          ref={(el) => { if (el) divs.current.set(p.id, el); else divs.current.delete(p.id); }} />
      ))}
    </div>
  );
}
