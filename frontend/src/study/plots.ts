// The Study panel's chart of one figure over the parameters (Plotly's cartesian bundle): a line
// against one parameter, a heat map over a grid of two (points coloured by the figure when the two
// do not form a grid), parallel coordinates for more (one polyline per run across the parameter
// axes and the figure's, each axis scaled to its own range; drawn as SVG lines, no WebGL).
// Every point carries its run's index in `customdata`: a click opens that run's charts.

export interface StudyResultsData {
  columns: string[];
  rows: (number | null)[][];
}

export interface StudyPlot {
  kind: "line" | "heatmap" | "scatter" | "parallel" | "empty";
  data: Record<string, unknown>[];
  layout: Record<string, unknown>;
}

const finite = (v: number | null | undefined): v is number => typeof v === "number" && Number.isFinite(v);
const uniq = (xs: number[]) => [...new Set(xs)].sort((a, b) => a - b);
const fmt = (v: number) => String(+v.toPrecision(4));
export const COLORSCALE = "Viridis";

/** The chart of column `figure` of the results, the first `nParams` columns being parameters. */
export function studyPlot(res: StudyResultsData, nParams: number, figure: string): StudyPlot {
  const fi = res.columns.indexOf(figure);
  const params = res.columns.slice(0, nParams);
  const base = { margin: { l: 70, r: 20, t: 30, b: 50 }, height: 360, font: { family: "system-ui, sans-serif", size: 11 }, hovermode: "closest" };
  if (fi < nParams || nParams < 1) return { kind: "empty", data: [], layout: base };
  const runs = res.rows.map((r, index) => ({ index, p: r.slice(0, nParams), y: r[fi] ?? null }));
  const done = runs.filter((r) => finite(r.y) && r.p.every(finite));

  if (nParams === 1) {
    const pts = [...done].sort((a, b) => (a.p[0] as number) - (b.p[0] as number));
    return {
      kind: "line",
      data: [{ type: "scatter", mode: "lines+markers", name: figure, x: pts.map((r) => r.p[0]), y: pts.map((r) => r.y), customdata: pts.map((r) => r.index), hovertemplate: `${params[0]} = %{x}<br>${figure} = %{y:.5g}<br>run %{customdata}<extra></extra>`, marker: { size: 8 } }],
      layout: { ...base, xaxis: { title: { text: params[0] } }, yaxis: { title: { text: figure } } },
    };
  }

  if (nParams === 2) {
    const xs = uniq(runs.map((r) => r.p[0]).filter(finite)), ys = uniq(runs.map((r) => r.p[1]).filter(finite));
    const cell = new Map<string, { index: number; y: number | null }>();
    for (const r of runs) if (finite(r.p[0]) && finite(r.p[1])) cell.set(`${r.p[0]}|${r.p[1]}`, { index: r.index, y: r.y });
    const grid = xs.length * ys.length === runs.length && cell.size === runs.length && xs.length > 1 && ys.length > 1;
    const axes = { xaxis: { title: { text: params[0] } }, yaxis: { title: { text: params[1] } } };
    if (grid) {
      const z = ys.map((b) => xs.map((a) => cell.get(`${a}|${b}`)?.y ?? null));
      const idx = ys.map((b) => xs.map((a) => cell.get(`${a}|${b}`)?.index ?? null));
      return {
        kind: "heatmap",
        data: [{ type: "heatmap", x: xs, y: ys, z, customdata: idx, colorscale: COLORSCALE, colorbar: { title: { text: figure } }, hovertemplate: `${params[0]} = %{x}<br>${params[1]} = %{y}<br>${figure} = %{z:.5g}<br>run %{customdata}<extra></extra>`, hoverongaps: false }],
        layout: { ...base, ...axes },
      };
    }
    return {
      kind: "scatter",
      data: [{ type: "scatter", mode: "markers", x: done.map((r) => r.p[0]), y: done.map((r) => r.p[1]), customdata: done.map((r) => r.index), marker: { size: 11, color: done.map((r) => r.y), colorscale: COLORSCALE, showscale: true, colorbar: { title: { text: figure } } }, hovertemplate: `${params[0]} = %{x}<br>${params[1]} = %{y}<br>run %{customdata}<extra></extra>` }],
      layout: { ...base, ...axes },
    };
  }

  // parallel coordinates: axis k at x = k, each value scaled to [0, 1] over its axis's range
  const cols = [...params, figure];
  const value = (r: (typeof runs)[number], k: number) => (k < nParams ? r.p[k]! : r.y!);
  const ranges = cols.map((_, k) => {
    const v = done.map((r) => value(r, k));
    const lo = Math.min(...v), hi = Math.max(...v);
    return { lo, hi: hi > lo ? hi : lo + 1 };
  });
  const scaled = (v: number, k: number) => (v - ranges[k]!.lo) / (ranges[k]!.hi - ranges[k]!.lo);
  const yr = ranges[cols.length - 1]!;
  const BANDS = 6;
  const bandOf = (y: number) => Math.min(BANDS - 1, Math.floor(((y - yr.lo) / (yr.hi - yr.lo)) * BANDS));
  const data: Record<string, unknown>[] = [];
  for (let b = 0; b < BANDS; b++) {
    const x: (number | null)[] = [], y: (number | null)[] = [], cd: (number | null)[] = [], text: string[] = [];
    for (const r of done.filter((r) => bandOf(r.y as number) === b)) {
      cols.forEach((c, k) => { x.push(k); y.push(scaled(value(r, k), k)); cd.push(r.index); text.push(`${c} = ${fmt(value(r, k))}`); });
      x.push(null); y.push(null); cd.push(null); text.push("");
    }
    if (!cd.length) continue;
    data.push({ type: "scatter", mode: "lines+markers", x, y, customdata: cd, text, name: `${figure} ${fmt(yr.lo + ((yr.hi - yr.lo) * b) / BANDS)}…${fmt(yr.lo + ((yr.hi - yr.lo) * (b + 1)) / BANDS)}`, line: { width: 1.5, color: bandColor(b / (BANDS - 1)) }, marker: { size: 5, color: bandColor(b / (BANDS - 1)) }, opacity: 0.8, hovertemplate: "%{text}<br>run %{customdata}<extra></extra>", connectgaps: false });
  }
  const shapes = cols.map((_, k) => ({ type: "line", xref: "x", yref: "y", x0: k, x1: k, y0: 0, y1: 1, line: { color: "#445", width: 1 } }));
  const annotations = cols.flatMap((c, k) => [
    { x: k, y: 1.06, xref: "x", yref: "y", text: `<b>${c}</b>`, showarrow: false, font: { size: 11 } },
    { x: k, y: 1, xref: "x", yref: "y", text: fmt(ranges[k]!.hi), showarrow: false, xanchor: "left", xshift: 3, font: { size: 10, color: "#556" } },
    { x: k, y: 0, xref: "x", yref: "y", text: fmt(ranges[k]!.lo), showarrow: false, xanchor: "left", xshift: 3, font: { size: 10, color: "#556" } },
  ]);
  return {
    kind: "parallel",
    data,
    layout: { ...base, height: 400, showlegend: true, legend: { title: { text: figure } }, xaxis: { visible: false, range: [-0.3, cols.length - 0.5] }, yaxis: { visible: false, range: [-0.08, 1.12] }, shapes, annotations },
  };
}

/** Viridis-like colour at u in [0, 1] (the bands of the parallel coordinates). */
export function bandColor(u: number): string {
  const stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const x = Math.min(1, Math.max(0, u)) * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(x)), f = x - i;
  const c = stops[i]!.map((v, k) => Math.round(v + (stops[i + 1]![k]! - v) * f));
  return `rgb(${c[0]}, ${c[1]}, ${c[2]})`;
}

/** The run index of a clicked point (customdata; a heat map's cell by its position). */
export function pickedRun(point: { customdata?: unknown; pointNumber?: number | number[] }, plot: StudyPlot): number | null {
  if (typeof point.customdata === "number") return point.customdata;
  if (plot.kind === "heatmap" && Array.isArray(point.pointNumber)) {
    const [i, j] = point.pointNumber;
    const idx = (plot.data[0]!.customdata as (number | null)[][])[i!]?.[j!];
    return typeof idx === "number" ? idx : null;
  }
  return null;
}
