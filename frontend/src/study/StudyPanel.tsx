// The Study tab: the parameters picked on the canvas ("Add to study" in the Properties panel) with
// their values, the design and the figures; Run sends the study to POST /api/studies and watches
// its progress (Cancel stops it); the chart shows a figure against one parameter, a heat map for
// two, parallel coordinates for more; a click on a point opens that run's charts.
import { useCallback, useEffect, useMemo, useRef, useState, type ReactElement } from "react";
import { api, ApiError } from "../api/client";
import type { Scheme, StudyResults, StudyRun } from "../api/types";
import { loadPlotly, PLOT_CONFIG } from "../charts/Charts";
import type { PlotlyHTMLElement } from "plotly.js-cartesian-dist-min";
import { paramOf, setRef } from "../scheme/refs";
import { pickedRun, studyPlot } from "./plots";
import { buildStudy, FIGURE_KINDS, figureName, figureTargets, newFigure, type Figure, type FigureKind, type ParamDraft, type StudyDraft } from "./study";

/** Rows of the runs' table (the CSV has every run). */
const TABLE_ROWS = 500;

/** How often a running study is asked for its progress and results, ms. */
export const POLL_MS = 300;

/** What the panel shows of the last study it ran; kept by the App, so that it outlives the tab. */
export interface StudySession { study: Running | null; res: StudyResults | null; figure: string; error: string | null }
export const emptySession: StudySession = { study: null, res: null, figure: "", error: null };

interface Props {
  scheme: Scheme;
  draft: StudyDraft;
  onDraft: (d: StudyDraft) => void;
  session: StudySession;
  onSession: (f: (s: StudySession) => StudySession) => void;
  /** open the result of one run in the Results tab */
  onOpenRun: (run: StudyRun, scheme: Scheme, label: string) => void;
}

export interface Running { id: number; scheme: Scheme; refs: string[] }

export function StudyPanel({ scheme, draft, onDraft, session, onSession, onOpenRun }: Props): ReactElement {
  const built = useMemo(() => buildStudy(draft, scheme), [draft, scheme]);
  const { study, res, error, figure } = session;
  const setRes = useCallback((r: StudyResults) => onSession((s) => ({ ...s, res: r })), [onSession]);
  const setError = useCallback((e: string | null) => onSession((s) => ({ ...s, error: e })), [onSession]);
  const setFigure = (f: string) => onSession((s) => ({ ...s, figure: f }));
  const random = draft.design === "random";
  const set = (patch: Partial<StudyDraft>) => onDraft({ ...draft, ...patch });
  const setParam = (i: number, patch: Partial<ParamDraft>) => set({ parameters: draft.parameters.map((p, k) => (k === i ? { ...p, ...patch } : p)) });
  const setFig = (i: number, f: Figure) => set({ figures: draft.figures.map((x, k) => (k === i ? f : x)) });
  const active = res?.status === "queued" || res?.status === "running";

  const run = async () => {
    if (!built.ok) return;
    setError(null);
    try {
      const c = await api.createStudy(built.doc);
      const names = built.doc.figures.map(figureName);
      onSession((s) => ({
        study: { id: c.id, scheme, refs: built.doc.parameters.map((p) => p.ref) },
        res: { columns: [], rows: [], failed: [], status: c.status, done: c.done, total: c.total },
        figure: names.includes(s.figure) ? s.figure : names[0]!,
        error: null,
      }));
    } catch (e) {
      setError(e instanceof ApiError ? `${e.message}${e.diagnostics.length ? ` — ${e.diagnostics.map((d) => `${d.path}: ${d.message}`).join("; ")}` : ""}` : String(e));
    }
  };

  // progress: the results (with status, done and total) until the study has ended
  useEffect(() => {
    if (!study) return;
    let live = true;
    let timer: number | null = null;
    const poll = async () => {
      try {
        const r = await api.studyResults(study.id);
        if (!live) return;
        setRes(r);
        if (r.status === "failed") { const info = await api.getStudy(study.id); if (live) setError(`The study failed: ${info.error ?? "no reason given"}`); }
        if (r.status === "queued" || r.status === "running") timer = window.setTimeout(() => void poll(), POLL_MS);
      } catch (e) { if (live) setError(String(e)); }
    };
    void poll();
    return () => { live = false; if (timer !== null) clearTimeout(timer); };
  }, [study, setRes, setError]);

  const cancel = async () => {
    if (!study) return;
    try { await api.cancelStudy(study.id); } catch (e) { setError(String(e)); }
  };

  const open = useCallback(async (index: number) => {
    if (!study || !res) return;
    try {
      const r = await api.studyRun(study.id, index);
      const values = res.rows[index]!.slice(0, study.refs.length);
      let s = study.scheme;
      study.refs.forEach((ref, k) => { const v = values[k]; if (typeof v === "number") s = setRef(s, ref, v); });
      onOpenRun(r, s, `study #${study.id}, run ${index}: ${study.refs.map((ref, k) => `${ref} = ${values[k]}`).join(", ")}`);
    } catch (e) { setError(`Cannot open run ${index}: ${e instanceof Error ? e.message : String(e)}`); }
  }, [study, res, onOpenRun, setError]);

  const nParams = study?.refs.length ?? 0;
  const figureCols = res ? res.columns.slice(nParams) : [];
  const shown = figureCols.includes(figure) ? figure : figureCols[0] ?? "";
  const plot = useMemo(() => (res && res.columns.length && shown ? studyPlot(res, nParams, shown) : null), [res, nParams, shown]);

  return (
    <div className="study" data-testid="study">
      <section className="study-setup" aria-label="Study set-up">
        <label className="field"><span className="field-label">Name</span><input value={draft.name} onChange={(e) => set({ name: e.target.value })} data-testid="study-name" /></label>
        <h4>Parameters</h4>
        {draft.parameters.length === 0 && <p className="muted small" data-testid="study-hint">Select an item on the canvas, pick a parameter in the Properties panel and press <b>Add to study</b>.</p>}
        {draft.parameters.map((p, i) => {
          const info = paramOf(scheme, p.ref);
          const name = info?.label ?? p.ref;
          const tid = `study-param-${p.ref.replace(/\./g, "-")}`;
          return (
            <fieldset key={p.ref} className="study-param" data-testid={tid}>
              <legend>{name}{info?.unit ? ` (${info.unit})` : ""} <button type="button" className="close" aria-label={`Remove ${name} from the study`} onClick={() => set({ parameters: draft.parameters.filter((_, k) => k !== i) })}>×</button></legend>
              {random ? (
                <span className="row">
                  <label>low <input size={8} value={p.low} onChange={(e) => setParam(i, { low: e.target.value })} aria-label={`${name}: low`} data-testid={`${tid}-low`} /></label>
                  <label>high <input size={8} value={p.high} onChange={(e) => setParam(i, { high: e.target.value })} aria-label={`${name}: high`} data-testid={`${tid}-high`} /></label>
                </span>
              ) : (
                <span className="row">
                  <select value={p.mode} onChange={(e) => setParam(i, { mode: e.target.value as ParamDraft["mode"] })} aria-label={`${name}: values or range`} data-testid={`${tid}-mode`}>
                    <option value="range">range</option><option value="values">values</option>
                  </select>
                  {p.mode === "values"
                    ? <input value={p.values} onChange={(e) => setParam(i, { values: e.target.value })} aria-label={`${name}: values`} data-testid={`${tid}-values`} placeholder="2000 3000 4000" />
                    : <>
                        <label>from <input size={7} value={p.start} onChange={(e) => setParam(i, { start: e.target.value })} aria-label={`${name}: from`} data-testid={`${tid}-start`} /></label>
                        <label>to <input size={7} value={p.stop} onChange={(e) => setParam(i, { stop: e.target.value })} aria-label={`${name}: to`} data-testid={`${tid}-stop`} /></label>
                        <label>points <input size={3} value={p.num} onChange={(e) => setParam(i, { num: e.target.value })} aria-label={`${name}: points`} data-testid={`${tid}-num`} /></label>
                      </>}
                </span>
              )}
            </fieldset>
          );
        })}
        <h4>Design</h4>
        <div className="row" role="radiogroup" aria-label="Design">
          {([["grid", "grid: every combination"], ["zip", "zip: the i-th values together"], ["random", "random samples in the box"]] as const).map(([k, l]) => (
            <label key={k}><input type="radio" name="study-design" checked={draft.design === k} onChange={() => set({ design: k })} data-testid={`study-design-${k}`} /> {l}</label>
          ))}
          {random && <>
            <label>samples <input size={4} value={draft.samples} onChange={(e) => set({ samples: e.target.value })} data-testid="study-samples" /></label>
            <label>seed <input size={4} value={draft.seed} onChange={(e) => set({ seed: e.target.value })} data-testid="study-seed" /></label>
          </>}
        </div>
        <h4>Figures <span className="muted small">(one number per run)</span></h4>
        {draft.figures.map((f, i) => <FigureRow key={i} scheme={scheme} figure={f} index={i} onChange={(g) => setFig(i, g)} onRemove={() => set({ figures: draft.figures.filter((_, k) => k !== i) })} />)}
        <button type="button" onClick={() => set({ figures: [...draft.figures, newFigure(scheme, draft.figures.length ? "peak_torque" : "shift_duration")] })} data-testid="study-add-figure">Add figure</button>
        {!built.ok && draft.parameters.length > 0 && <ul className="study-errors" data-testid="study-errors">{built.errors.map((e, i) => <li key={i}>{e}</li>)}</ul>}
        <div className="row study-run">
          <button type="button" className="run" disabled={!built.ok || active} onClick={() => void run()} data-testid="study-run" title={built.ok ? "" : built.errors[0]}>▶ Run study{built.ok ? ` (${built.total} runs)` : ""}</button>
          {active && <button type="button" className="stop" onClick={() => void cancel()} data-testid="study-cancel">■ Cancel</button>}
          {res && <div className="progress" role="progressbar" aria-label="Study progress" aria-valuemin={0} aria-valuemax={res.total} aria-valuenow={res.done}><div style={{ width: `${res.total ? (100 * res.done) / res.total : 0}%` }} /></div>}
          {res && <span data-testid="study-status" data-status={res.status} aria-live="polite">{res.status}: {res.done} of {res.total}{res.failed.length ? `, ${res.failed.length} failed` : ""}</span>}
        </div>
        {error && <p className="error" role="alert" data-testid="study-error">{error}</p>}
      </section>
      <section className="study-results" aria-label="Study results">
        {res && res.columns.length > 0 ? (
          <>
            <div className="row">
              <label>Figure <select value={shown} onChange={(e) => setFigure(e.target.value)} data-testid="study-figure">{figureCols.map((c) => <option key={c} value={c}>{c}</option>)}</select></label>
              {study && <a href={api.studyCsvUrl(study.id)} download data-testid="study-csv">Download CSV</a>}
              <span className="muted small">Click a point to open that run's charts (or use the table below).</span>
            </div>
            {plot && <StudyChart plot={plot} onPick={(i) => void open(i)} />}
            <details className="study-table" data-testid="study-table">
              <summary>Table of the runs</summary>
              <table className="matrix">
                <thead><tr><th>run</th>{res.columns.map((c) => <th key={c}>{c}</th>)}<th>charts</th></tr></thead>
                <tbody>
                  {res.rows.slice(0, TABLE_ROWS).map((r, i) => (
                    <tr key={i}><td>{i}</td>{r.map((v, k) => <td key={k}>{v === null ? "—" : +v.toPrecision(6)}</td>)}
                      <td><button type="button" onClick={() => void open(i)} disabled={r.slice(nParams).every((v) => v === null)} data-testid={`study-open-${i}`}>Open run {i}</button></td></tr>
                  ))}
                </tbody>
              </table>
              {res.rows.length > TABLE_ROWS && <p className="muted small">The first {TABLE_ROWS} of {res.rows.length} runs; the CSV has them all.</p>}
            </details>
            {res.failed.length > 0 && <details><summary>{res.failed.length} failed runs</summary><ul className="small">{res.failed.map((f) => <li key={f.index}>run {f.index}: {f.error}</li>)}</ul></details>}
          </>
        ) : <p className="muted">Run a study: its chart appears here as the runs finish.</p>}
      </section>
    </div>
  );
}

function FigureRow({ scheme, figure, index, onChange, onRemove }: { scheme: Scheme; figure: Figure; index: number; onChange: (f: Figure) => void; onRemove: () => void }): ReactElement {
  const targets = figureTargets(scheme, figure.kind);
  const pick = (key: "device" | "mass" | "release" | "apply", label: string) => (
    <label>{label} <select value={(figure as Record<string, unknown>)[key] as string} onChange={(e) => onChange({ ...figure, [key]: e.target.value } as Figure)} data-testid={`study-figure-${index}-${key}`}>
      <option value="">—</option>{targets.map((t) => <option key={t} value={t}>{t}</option>)}
    </select></label>
  );
  return (
    <div className="row study-figure" data-testid={`study-figure-${index}`}>
      <select value={figure.kind} onChange={(e) => onChange(newFigure(scheme, e.target.value as FigureKind))} aria-label={`Figure ${index + 1}`} data-testid={`study-figure-${index}-kind`}>
        {FIGURE_KINDS.map((k) => <option key={k.kind} value={k.kind}>{k.label}</option>)}
      </select>
      {figure.kind === "shift_duration" && <>{pick("release", "release")}{pick("apply", "apply")}</>}
      {"device" in figure && pick("device", "device")}
      {"mass" in figure && pick("mass", "mass")}
      <button type="button" className="close" aria-label={`Remove figure ${index + 1}`} onClick={onRemove}>×</button>
    </div>
  );
}

function StudyChart({ plot, onPick }: { plot: ReturnType<typeof studyPlot>; onPick: (index: number) => void }): ReactElement {
  const el = useRef<HTMLDivElement>(null);
  const latest = useRef({ plot, onPick });
  latest.current = { plot, onPick };
  const [failed, setFailed] = useState<string | null>(null);
  useEffect(() => {
    let live = true;
    loadPlotly().then(async (lib) => {
      if (!live || !el.current) return;
      const gd = (await lib.react(el.current, plot.data, plot.layout, PLOT_CONFIG)) as PlotlyHTMLElement & { _vsdynStudy?: boolean };
      if (el.current) el.current.dataset.kind = plot.kind;
      if (!gd._vsdynStudy) {
        gd._vsdynStudy = true;
        gd.on("plotly_click", (e) => { const p = e.points[0]; const i = p ? pickedRun(p, latest.current.plot) : null; if (i !== null) latest.current.onPick(i); });
      }
    }, (e: unknown) => setFailed(String(e)));
    return () => { live = false; };
  }, [plot]);
  useEffect(() => () => { if (el.current) void loadPlotly().then((lib) => el.current && lib.purge(el.current)); }, []);
  if (failed) return <p className="error">Could not load the chart: {failed}</p>;
  return <div ref={el} className="study-chart" data-testid="study-chart" role="figure" aria-label={`Study chart (${plot.kind}); click a point to open its run`} />;
}
