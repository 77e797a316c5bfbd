// The application: toolbar, palette, canvas, properties, and the tabs below (results, SRM, gears).
import { ReactFlowProvider } from "@xyflow/react";
import { memo, startTransition, useCallback, useEffect, useMemo, useReducer, useRef, useState, type ReactElement } from "react";
import { api, ApiError, prepareStream, simulateStream, type SimMessage } from "../api/client";
import type { Diagnostic, ExampleInfo, RunInfo, Scheme, SchemeInfo } from "../api/types";
import { chartColumns, Charts, loadPlotly } from "../charts/Charts";
import { buildPanels, previewScheme, RunAccumulator, toCSV, type RunData } from "../charts/data";
import { addItem, Canvas } from "../editor/Canvas";
import { duplicate, extract, fixPositions, itemOfPath } from "../editor/graph";
import { Palette, type PaletteItem } from "../editor/Palette";
import { Properties } from "../editor/Properties";
import { emptyScheme } from "../scheme/catalog";
import { friendlyMessage, parseSchemeFile } from "./util";
import { hasContent, historyReducer, initHistory, loadAutosave, PREVIOUS_KEY, writeAutosave, type Saved } from "./history";
import { DraftsContext, draftDiagnostics, pruneDrafts, type Draft, type DraftRegistry } from "../editor/drafts";
import { runFailureDiagnostics } from "./runFailure";
import { GearView, SrmView } from "./SrmView";
import { Dialog } from "./Dialog";
import { readFragment, shareUrl } from "./share";
import { EquationsView } from "./EquationsView";
import { currentLambda } from "./equations";
import { Sliders, type LiveStats } from "../editor/Sliders";
import { pruneSliders, removeSlider, setRef, sliderNumber } from "../scheme/refs";
import { emptySession, StudyPanel, type StudySession } from "../study/StudyPanel";
import { addParam, emptyStudy, keepStudy, loadStudy, type StudyDraft } from "../study/study";
import type { StudyRun } from "../api/types";

type Tab = "results" | "study" | "srm" | "equations" | "gears" | "problems";
type RunStatus = "idle" | "running" | "finished" | "stopped" | "error";
interface RunView { status: RunStatus; message: string; fraction: number; t: number; revision: number; runId: number | null; seq: number }
interface PastRun { label: string; data: RunData }

// the editor's big parts re-render only when their props change: not on every message of a run
// (a live slider's runs change the toolbar's status and the charts, many times a second)
const PaletteView = memo(Palette);
const CanvasView = memo(Canvas);
const PropertiesView = memo(Properties);

const saved = loadAutosave();
const keptStudy = loadStudy();

function download(name: string, text: string, type: string): void {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = document.createElement("a");
  a.href = url; a.download = name; a.click();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}
/** How long a moving slider's edit of the scheme may wait (App's slide), ms. */
const EDIT_WAIT_MS = 250;
const NOTICE_MS = 8000; // how long a notice of what just happened stays
const sameJson = (a: unknown, b: unknown) => a === b || JSON.stringify(a) === JSON.stringify(b);
const fileName = (s: Scheme) => (s.name || "scheme").replace(/[^\w.-]+/g, "_");

export function App(): ReactElement {
  const [hist, dispatch] = useReducer(historyReducer, saved?.scheme ?? emptyScheme(), (s) => initHistory(s));
  const scheme = hist.scheme;
  const [serverId, setServerId] = useState<number | null>(saved?.serverId ?? null);
  const [serverVersion, setServerVersion] = useState<number | null>(saved?.serverVersion ?? null);
  const [selected, setSelected] = useState<Set<string>>(new Set());
  const [diagnostics, setDiagnostics] = useState<Diagnostic[]>([]);
  const [valid, setValid] = useState<boolean | null>(null);
  const [tab, setTab] = useState<Tab>("results");
  const [dialog, setDialog] = useState<"examples" | "open" | "share" | null>(saved || location.hash.includes("s=") ? null : "examples");
  const [present, setPresent] = useState(false);
  // a notice tells what just happened and goes by itself after NOTICE_MS, not to cover the
  // canvas's top row; one that reports a failure (sticky) stays until it is clicked
  const [notice, setNoticeState] = useState<{ text: string; sticky: boolean } | null>(null);
  const setNotice = useCallback((text: string | null, sticky = false) => setNoticeState(text === null ? null : { text, sticky }), []);
  useEffect(() => {
    if (!notice || notice.sticky) return;
    const timer = setTimeout(() => setNoticeState((n) => (n === notice ? null : n)), NOTICE_MS);
    return () => clearTimeout(timer);
  }, [notice]);
  const [run, setRun] = useState<RunView>({ status: "idle", message: "", fraction: 0, t: 0, revision: 0, runId: null, seq: 0 });
  const [pastRuns, setPastRuns] = useState<PastRun[]>([]);
  const [overlayKey, setOverlayKey] = useState("");
  const [overlay, setOverlay] = useState<PastRun | null>(null);
  // the previous run of a live slider, drawn faint; the key of the live run the charts show
  const [ghost, setGhost] = useState<RunData | null>(null);
  const [liveKey, setLiveKey] = useState("");
  // the charts show a preview run of a slider being dragged (drawn quickly, on the axes drawn last)
  const [liveQuick, setLiveQuick] = useState(false);
  // the study being set up (Study tab)
  // the study's set-up and the stored study last shown come back after a reload
  const [study, setStudy] = useState<StudyDraft>(() => keptStudy?.draft ?? emptyStudy());
  const [studySession, setStudySession] = useState<StudySession>(() => (keptStudy?.last ? { ...emptySession, study: { ...keptStudy.last, scheme: saved?.scheme ?? emptyScheme() } } : emptySession));
  useEffect(() => {
    const t = setTimeout(() => keepStudy({ draft: study, last: studySession.study ? { id: studySession.study.id, refs: studySession.study.refs } : null }), 250);
    return () => clearTimeout(t);
  }, [study, studySession.study]);
  const [serverRuns, setServerRuns] = useState<RunInfo[]>([]);
  // off by default: clicking a mass must not empty the friction charts
  const [onlySelected, setOnlySelected] = useState(false);
  const [speedUnit, setSpeedUnit] = useState<"rad/s" | "rpm">("rad/s");
  const [chartHeight, setChartHeight] = useState(290);
  const [hidden, setHidden] = useState<ReadonlySet<string>>(new Set());
  const acc = useRef<RunAccumulator | null>(null);
  const runScheme = useRef<Scheme>(scheme);
  const cancel = useRef<(() => void) | null>(null);
  const clip = useRef<Scheme | null>(null);
  const redraw = useRef<number | null>(null);
  // unapplied invalid field values: problems until fixed (issue 11, item 1)
  const [drafts, setDrafts] = useState<ReadonlyMap<string, Draft>>(new Map());
  const draftsRef = useRef(drafts);
  draftsRef.current = drafts;
  const registry = useMemo<DraftRegistry>(() => ({
    get: (k) => draftsRef.current.get(k),
    set: (k, d) => setDrafts((old) => {
      const cur = old.get(k);
      if (!d && !cur) return old;
      if (d && cur && cur.text === d.text && cur.error === d.error) return old;
      const next = new Map(old);
      if (d) next.set(k, d); else next.delete(k);
      return next;
    }),
  }), []);
  // a run that failed: when, and the devices it names (item 3)
  const [failure, setFailure] = useState<{ message: string; t: number } | null>(null);
  // server ids of schemes that replaced one another, so that undoing a replacement restores them
  const origins = useRef(new WeakMap<Scheme, { id: number | null; version: number | null }>());
  const [opened, setOpened] = useState(0);

  // sliders of numbers that an edit removed (a deleted item, a table turned into a number) go too
  const edit = useCallback((s: Scheme, coalesce?: string) => { const p = pruneSliders(s); dispatch(coalesce ? { type: "edit", scheme: p, coalesce } : { type: "edit", scheme: p }); }, []);
  const seal = useCallback(() => dispatch({ type: "seal" }), []);
  const select = useCallback((ids: string[]) => setSelected((old) => (old.size === ids.length && ids.every((i) => old.has(i)) ? old : new Set(ids))), []);
  // New, Examples, Open, Import and shared links replace the scheme: undoable (Ctrl+Z), and the
  // replaced scheme is also kept aside in the browser (PREVIOUS_KEY), so a reload does not lose it
  const current = useRef({ scheme, serverId, serverVersion });
  current.current = { scheme, serverId, serverVersion };
  const openScheme = useCallback((s: Scheme, id: number | null, version: number | null, what = "the scheme") => {
    const old = current.current;
    const next = fixPositions(s);
    origins.current.set(old.scheme, { id: old.serverId, version: old.serverVersion });
    origins.current.set(next, { id, version });
    if (hasContent(old.scheme)) {
      writeAutosave({ scheme: old.scheme, serverId: old.serverId, serverVersion: old.serverVersion }, localStorage, PREVIOUS_KEY);
      setNotice(`Opened ${what}. Undo (Ctrl+Z) brings back "${old.scheme.name || "Untitled"}".`);
    }
    dispatch({ type: "replace", scheme: next });
    setServerId(id); setServerVersion(version); setSelected(new Set()); setPastRuns([]); setOverlay(null); setOverlayKey("");
    setGhost(null); setLiveKey(""); setLiveQuick(false);
    setDrafts(new Map()); setFailure(null); setOpened((n) => n + 1);
    acc.current = null;
    setRun((r) => ({ status: "idle", message: "", fraction: 0, t: 0, revision: 0, runId: null, seq: r.seq + 1 }));
  }, []);

  // a shared link (#s=...) opens its scheme, as an undoable replacement; the fragment is then
  // cleared, so that a reload shows the autosave (with the user's edits), not the link again
  useEffect(() => {
    const onHash = () => {
      const shared = readFragment(location.hash);
      if (!shared) return;
      history.replaceState(null, "", location.pathname + location.search);
      if ("error" in shared) { setNotice(`Cannot open the link: ${shared.error}`, true); return; }
      openScheme(shared.scheme, null, null, `the shared scheme "${shared.scheme.name || "Untitled"}"`);
      setDialog(null);
      if (shared.present) setPresent(true);
    };
    onHash();
    window.addEventListener("hashchange", onHash);
    return () => window.removeEventListener("hashchange", onHash);
  }, [openScheme]);

  // undo/redo across a replacement brings back the server id the scheme had
  useEffect(() => {
    const o = origins.current.get(scheme);
    if (o) { setServerId(o.id); setServerVersion(o.version); }
  }, [scheme]);
  // drafts of deleted items are dropped
  useEffect(() => setDrafts((d) => pruneDrafts(d, scheme)), [scheme]);

  // Plotly's basic bundle (~1.2 MB) is fetched in parallel with the editor's start-up, so that it
  // is there when the first run's data arrives
  useEffect(() => { void loadPlotly().catch(() => undefined); }, []);

  // autosave: a reload loses nothing
  useEffect(() => {
    const t = setTimeout(() => writeAutosave({ scheme, serverId, serverVersion }), 250);
    return () => clearTimeout(t);
  }, [scheme, serverId, serverVersion]);

  // diagnostics from the server as the user edits
  useEffect(() => {
    let live = true;
    const t = setTimeout(() => {
      api.validate(scheme).then(
        (r) => { if (live) { setDiagnostics((old) => (sameJson(old, r.diagnostics) ? old : r.diagnostics)); setValid(r.valid); } },
        (e: unknown) => {
          if (!live) return;
          if (e instanceof ApiError && e.status === 422) {
            const ds = e.diagnostics.length ? e.diagnostics : [{ path: "(scheme)", device: null, message: e.message, severity: "error" as const }];
            setDiagnostics(ds); setValid(false);
          } else { setDiagnostics([]); setValid(null); }
        });
    }, 200);
    return () => { live = false; clearTimeout(t); };
  }, [scheme]);

  const draftDiags = useMemo(() => draftDiagnostics(drafts, scheme), [drafts, scheme]);
  const failureDiags = useMemo(() => (failure ? runFailureDiagnostics(failure.message, failure.t, scheme) : []), [failure, scheme]);
  // every problem: the server's, the unapplied fields', the last run's failure
  const problems = useMemo(() => [...draftDiags, ...failureDiags, ...diagnostics], [draftDiags, failureDiags, diagnostics]);
  const errorsByItem = useMemo(() => {
    const m = new Map<string, string[]>();
    for (const d of problems) {
      const id = d.device ?? itemOfPath(scheme, d.path);
      const text = friendlyMessage(scheme, d);
      if (id && !m.get(id)?.includes(text)) m.set(id, [...(m.get(id) ?? []), text]);
    }
    return m;
  }, [problems, scheme]);
  // the last run's failure is shown, but does not stop the next run
  const blocking = useMemo(() => [...draftDiags, ...diagnostics.filter((d) => d.severity === "error" && valid === false)], [draftDiags, diagnostics, valid]);
  const errorCount = blocking.filter((d) => d.severity === "error").length;
  const firstError = blocking.find((d) => d.severity === "error");
  const invalid = valid === false || draftDiags.length > 0;
  const canRun = !invalid && run.status !== "running" && (scheme.masses?.length ?? 0) > 0;
  const whyNot = invalid ? `Cannot run: ${errorCount} error${errorCount === 1 ? "" : "s"}${firstError ? ` — ${firstError.device ? `${firstError.device}: ` : ""}${firstError.message}` : ""}` : (scheme.masses?.length ?? 0) === 0 ? "Cannot run: the scheme has no masses" : "";

  // --- running -----------------------------------------------------------------------------
  const scheduleRedraw = useCallback(() => {
    if (redraw.current !== null) return;
    redraw.current = window.setTimeout(() => {
      redraw.current = null;
      const a = acc.current;
      if (a) setRun((r) => ({ ...r, fraction: r.status === "finished" ? 1 : a.fraction, t: a.t, revision: Math.max(r.revision, a.revision) }));
    }, 120);
  }, []);

  // every run has a token; messages of a run that a newer one replaced are not shown
  const runToken = useRef(0);
  // live-slider runs: counts for the page (and the tests), and the previous run drawn faint
  const [liveStats, setLiveStats] = useState<LiveStats>({ started: 0, accepted: 0, superseded: 0, cancelled: 0, finished: 0 });
  const count = useCallback((k: keyof LiveStats) => setLiveStats((s) => ({ ...s, [k]: s[k] + 1 })), []);

  /** Stream a run of `s`. A live run (a slider moved) supersedes the run in flight: that one is
   * cancelled, not queued, and the charts keep the last finished run until the new one is done.
   * `keepGhost`: the run where a slider was let go (the faint previous run stays the one from
   * before); the other live runs are previews while dragging, drawn quickly (Charts `quick`). */
  const launch = useCallback((s: Scheme, live: boolean, keepGhost = false) => {
    const token = ++runToken.current;
    if (cancel.current) {
      if (live) count("superseded");
      cancel.current();
      cancel.current = null;
    }
    const a = new RunAccumulator();
    setFailure(null);
    if (live) {
      count("started");
      // the progress bar stays as it is: its width transition would repaint the header for
      // 100 ms, twice per preview run, on the CPU that draws the charts
      setRun((r) => ({ ...r, status: "running", message: "Live run", t: 0 }));
    } else {
      const previous = acc.current;
      if (previous && previous.time.length) setPastRuns((p) => [...p, { label: `run ${p.length + 1}`, data: previous.data() }]);
      acc.current = a;
      runScheme.current = s;
      setGhost(null);
      setLiveQuick(false);
      setTab("results");
      setRun((r) => ({ status: "running", message: "Starting…", fraction: 0, t: 0, revision: 0, runId: null, seq: r.seq + 1 }));
    }
    const stream = simulateStream(s, live ? null : serverId, {
      onMessage: (m: SimMessage) => {
        if (token !== runToken.current) {
          // a superseded run: the server confirms that it stopped
          if (m.type === "summary" && m.status === "stopped") count("cancelled");
          return;
        }
        // a run that has answered needs no cancel: a newer run supersedes nothing
        if (m.type === "summary" || m.type === "error") cancel.current = null;
        switch (m.type) {
          case "header": a.header(m.series, m.t_end); if (!live) setRun((r) => ({ ...r, message: "Running" })); else count("accepted"); break;
          case "rows": a.rows(m.time, m.rows); break;
          case "frame": a.frame(m.values); break;
          case "event": a.event({ time: m.time, device: m.device, event: m.event }); break;
          case "progress": a.progress(m.t, m.t_end); break;
          case "summary":
            if (live && m.status === "finished") {
              // the finished run replaces the charts at once; the one it replaces stays faint
              const previous = acc.current;
              if (!keepGhost) setGhost(previous && previous.time.length ? previous.data() : null);
              acc.current = a;
              runScheme.current = s;
              count("finished");
              setLiveKey(`live-${token}`);
              setLiveQuick(!keepGhost);
              setRun((r) => ({ status: "finished", message: "finished", runId: null, fraction: r.fraction, t: a.t, revision: a.revision + 1, seq: r.seq + 1 }));
              return;
            }
            setRun((r) => ({ ...r, status: m.status === "finished" ? "finished" : "stopped", message: m.message || m.status, runId: m.run_id ?? null, fraction: m.status === "finished" ? 1 : a.fraction, t: a.t, revision: live ? r.revision : a.revision + 1 }));
            break;
          case "error":
            setRun((r) => ({ ...r, status: "error", message: `at t = ${a.t.toPrecision(4)} s: ${m.message}`, t: a.t }));
            if (m.diagnostics?.length) { setDiagnostics(m.diagnostics); setValid(false); }
            else setFailure({ message: m.message, t: a.t });
            break;
        }
        if (!live) scheduleRedraw();
      },
      onClose: (clean, reason) => {
        if (token !== runToken.current) return;
        cancel.current = null;
        if (!clean) setRun((r) => (r.status === "running" ? { ...r, status: "error", message: `The connection closed: ${reason}` } : r));
      },
    // rows as binary floats: float32 for a preview while dragging (its pixel grid needs no more),
    // float64 otherwise (the same numbers as JSON, without encoding and parsing the text)
    }, live && !keepGhost ? "f32" : "f64");
    cancel.current = stream;
    // the next live run's socket is opened now (one spare; the server drops it after 10 s unused)
    if (live) prepareStream();
  }, [serverId, scheduleRedraw, count]);

  const start = useCallback(() => { if (canRun) launch(scheme, false); }, [canRun, scheme, launch]);

  // a slider moved: the number changes in the scheme (one undo step per drag) and a live run starts
  const canLive = !invalid && (scheme.masses?.length ?? 0) > 0;
  // While it moves, the run's output grid is no finer than the charts' pixel columns (what the
  // charts draw is decimated to them anyway); where it is let go, a run on the scheme's own grid
  // replaces that one (the faint previous run stays).
  // The edit of the scheme while it moves (which re-renders the canvas and the properties) is
  // applied at most every EDIT_WAIT_MS, and at once where it is let go: the browser's CPU goes
  // to the run and its charts first (the slider shows its value at once).
  const pendingEdit = useRef<{ scheme: Scheme; key: string } | null>(null);
  const pendingTimer = useRef<number | null>(null);
  const flushEdit = useCallback(() => {
    if (pendingTimer.current !== null) { clearTimeout(pendingTimer.current); pendingTimer.current = null; }
    const p = pendingEdit.current;
    pendingEdit.current = null;
    if (p) startTransition(() => edit(p.scheme, p.key));
  }, [edit]);
  const slide = useCallback((ref: string, v: number) => {
    const base = pendingEdit.current?.scheme ?? scheme;
    const next = setRef(base, ref, sliderNumber(base, ref, v));
    if (next === base) return;
    if (canLive) launch(previewScheme(next, chartColumns()), true);
    pendingEdit.current = { scheme: next, key: `slider:${ref}` };
    pendingTimer.current ??= window.setTimeout(flushEdit, EDIT_WAIT_MS);
  }, [scheme, canLive, launch, flushEdit]);
  const slideEnd = useCallback((ref: string, v: number) => {
    const base = pendingEdit.current?.scheme ?? scheme;
    pendingEdit.current = null;
    flushEdit();
    const next = setRef(base, ref, sliderNumber(base, ref, v));
    if (next !== scheme) edit(next, `slider:${ref}`);
    seal(); // one undo step per drag
    if (canLive) launch(next, true, true);
  }, [scheme, edit, seal, canLive, launch, flushEdit]);

  // "Add to study" in the Properties panel
  const addToStudy = useCallback((ref: string) => {
    setStudy((d) => addParam(d, scheme, ref));
    setTab("study");
  }, [scheme]);
  // a point of the study's chart: that run's charts in the Results tab
  const openStudyRun = useCallback((r: StudyRun, s: Scheme, label: string) => {
    runToken.current++;
    cancel.current?.();
    cancel.current = null;
    const a = new RunAccumulator();
    a.load({ time: r.time, series: r.series, events: r.events }, s.simulation.t_end);
    acc.current = a;
    runScheme.current = s;
    setGhost(null); setLiveKey(""); setLiveQuick(false); setFailure(null);
    setRun((x) => ({ status: r.status === "finished" ? "finished" : "stopped", message: label, fraction: 1, t: a.t, revision: a.revision + 1, runId: null, seq: x.seq + 1 }));
    setTab("results");
  }, []);

  const stop = useCallback(() => { cancel.current?.(); setRun((r) => ({ ...r, message: "Stopping…" })); }, []);

  useEffect(() => {
    if (serverId === null) { setServerRuns([]); return; }
    api.runs(serverId).then(setServerRuns, () => setServerRuns([]));
  }, [serverId, run.runId]);

  const chooseOverlay = useCallback((key: string) => {
    setOverlayKey(key);
    if (!key) { setOverlay(null); return; }
    if (key.startsWith("s:")) { const p = pastRuns[Number(key.slice(2))]; setOverlay(p ?? null); return; }
    const id = Number(key.slice(2));
    api.run(id).then((r) => setOverlay({ label: `saved run ${id}`, data: { time: r.time, series: r.series, events: r.events } }), (e: unknown) => setNotice(String(e), true));
  }, [pastRuns]);

  // acc.current changes with run.seq and grows with run.revision
  const runData = useMemo(() => acc.current?.data() ?? null, [run.seq, run.revision]);
  // λ of the friction devices at the last streamed row (the equations tab highlights it)
  const lambdaNow = useMemo(() => (runData ? currentLambda(runData.series) : null), [runData]);
  const focus = useMemo(() => (onlySelected ? selected : new Set<string>()), [onlySelected, selected]);
  const panels = useMemo(() => (runData ? buildPanels(runData, runScheme.current, { focus, overlay: overlay?.data ?? null, overlayLabel: overlay?.label ?? "", ghost, speedUnit, hidden }) : []), [runData, focus, overlay, ghost, speedUnit, hidden]);

  // --- saving, files -----------------------------------------------------------------------
  const save = useCallback(async () => {
    try {
      const name = scheme.name || "Untitled";
      const rec = serverId !== null && serverVersion !== null ? await api.updateScheme(serverId, name, scheme, serverVersion) : await api.createScheme(name, scheme);
      setServerId(rec.id); setServerVersion(rec.version);
      setNotice(`Saved on the server as #${rec.id} "${rec.name}", version ${rec.version}`);
    } catch (e) {
      if (e instanceof ApiError && e.status === 409) setNotice("Not saved: the scheme was changed on the server since you opened it. Open it again, or use Save as new.", true);
      else if (e instanceof ApiError && e.status === 404) { setServerId(null); setServerVersion(null); setNotice("Not saved: the scheme is gone from the server; Save again to store it as new.", true); }
      else setNotice(`Not saved: ${e instanceof Error ? e.message : String(e)}`, true);
    }
  }, [scheme, serverId, serverVersion]);
  const saveAsNew = useCallback(() => { setServerId(null); setServerVersion(null); void api.createScheme(scheme.name || "Untitled", scheme).then((r) => { setServerId(r.id); setServerVersion(r.version); setNotice(`Saved as #${r.id}`); }, (e: unknown) => setNotice(String(e), true)); }, [scheme, setNotice]);

  const fileInput = useRef<HTMLInputElement>(null);
  const importFile = useCallback(async (f: File) => {
    try { openScheme(parseSchemeFile(await f.text()), null, null, f.name); }
    catch (e) { setNotice(`Cannot import ${f.name}: ${(e as Error).message}`, true); }
  }, [openScheme]);

  // --- keyboard ----------------------------------------------------------------------------
  useEffect(() => {
    const onKey = (e: KeyboardEvent) => {
      const t = e.target as HTMLElement | null;
      if (t && (t.tagName === "INPUT" || t.tagName === "TEXTAREA" || t.tagName === "SELECT" || t.isContentEditable)) return;
      if (e.key === "Escape" && present && !dialog) { setPresent(false); return; }
      const mod = e.ctrlKey || e.metaKey;
      if (!mod) return;
      const k = e.key.toLowerCase();
      if (k === "z" && !e.shiftKey) { dispatch({ type: "undo" }); e.preventDefault(); }
      else if ((k === "z" && e.shiftKey) || k === "y") { dispatch({ type: "redo" }); e.preventDefault(); }
      else if (k === "c" && selected.size) { clip.current = extract(fixPositions(scheme), selected); e.preventDefault(); }
      else if (k === "v" && clip.current) { const r = duplicate(scheme, clip.current); edit(r.scheme); setSelected(new Set(r.ids)); e.preventDefault(); }
      else if (k === "a") { setSelected(new Set([...(scheme.masses ?? []), ...(scheme.devices ?? []), ...(scheme.loads ?? [])].map((x) => x.id))); e.preventDefault(); }
    };
    window.addEventListener("keydown", onKey);
    return () => window.removeEventListener("keydown", onKey);
  }, [scheme, selected, edit, present, dialog]);

  const addFromPalette = useCallback((p: PaletteItem) => {
    const n = (scheme.masses?.length ?? 0) + (scheme.devices?.length ?? 0) + (scheme.loads?.length ?? 0);
    const r = addItem(scheme, p, 40 + (n % 6) * 60, 40 + Math.floor(n / 6) * 60);
    edit(r.scheme); setSelected(new Set([r.id]));
  }, [scheme, edit]);

  const general = problems.filter((d) => !(d.device ?? itemOfPath(scheme, d.path)));
  const selectedItems = useMemo(() => [...selected].filter((id) => !id.includes(":")), [selected]);
  const selectOne = useCallback((id: string) => setSelected(new Set([id])), []);

  return (
    <div className={`app${present ? " present" : ""}`} data-testid="app">
      <header className="toolbar">
        <h1 className="brand">VSDyn</h1>
        <input className="scheme-name" aria-label="Scheme name" value={scheme.name ?? ""} onChange={(e) => edit({ ...scheme, name: e.target.value }, "scheme.name")} />
        <button onClick={() => openScheme(emptyScheme(), null, null, "a new scheme")} title="A new, empty scheme (Ctrl+Z brings the current one back)">New</button>
        <button onClick={() => setDialog("examples")} data-testid="btn-examples">Examples</button>
        <button onClick={() => setDialog("open")} data-testid="btn-open">Open…</button>
        <button onClick={() => void save()} data-testid="btn-save" title={serverId !== null ? `Save #${serverId} (version ${serverVersion})` : "Save on the server"}>Save</button>
        {serverId !== null && <button onClick={saveAsNew}>Save as new</button>}
        <button onClick={() => fileInput.current?.click()}>Import</button>
        <input ref={fileInput} type="file" accept=".json,application/json" hidden data-testid="file-import" onChange={(e) => { const f = e.target.files?.[0]; if (f) void importFile(f); e.target.value = ""; }} />
        <button onClick={() => download(`${fileName(scheme)}.vsdyn.json`, JSON.stringify(scheme, null, 2) + "\n", "application/json")}>Export</button>
        <button onClick={() => setDialog("share")} data-testid="btn-share" title="A link that opens this scheme (nothing is stored on the server)">Share link</button>
        <button onClick={() => setPresent((p) => !p)} aria-pressed={present} data-testid="btn-present" title="Presentation view: large fonts and charts (Escape leaves it)">{present ? "Leave presentation" : "Present"}</button>
        <span className="sep" />
        <button onClick={() => dispatch({ type: "undo" })} disabled={!hist.past.length} title="Undo (Ctrl+Z)" aria-label="Undo" aria-keyshortcuts="Control+Z">↶</button>
        <button onClick={() => dispatch({ type: "redo" })} disabled={!hist.future.length} title="Redo (Ctrl+Shift+Z)" aria-label="Redo" aria-keyshortcuts="Control+Shift+Z">↷</button>
        <span className="sep" />
        {run.status === "running"
          ? <button className="stop" onClick={stop} data-testid="btn-stop">■ Stop</button>
          : <button className="run" onClick={start} disabled={!canRun} title={whyNot || "Run the simulation"} data-testid="btn-run">▶ Run</button>}
        <div className="progress" data-testid="progress" title={`t = ${run.t.toPrecision(4)} s`}><div style={{ width: `${(run.fraction * 100).toFixed(1)}%` }} /></div>
        <span className={`run-status st-${run.status}`} data-testid="run-status" data-status={run.status} data-seq={run.seq} aria-live="polite">{run.status === "idle" ? "" : run.status === "running" ? `${run.message} t = ${run.t.toFixed(3)} s` : `${run.status}${run.message && run.message !== run.status ? `: ${run.message}` : ""}`}</span>
        {whyNot && <span className="why-not" data-testid="why-not">{whyNot}</span>}
      </header>
      {notice && <div className="notice" role="status" data-sticky={notice.sticky} onClick={() => setNotice(null)}>{notice.text} <span className="muted">(click to close)</span></div>}
      <main className="main">
        <PaletteView onAdd={addFromPalette} />
        <ReactFlowProvider>
          <CanvasView scheme={scheme} selected={selected} errors={errorsByItem} onEdit={edit} onSeal={seal} onSelect={select} fitKey={opened * 2 + (present ? 1 : 0)} />
        </ReactFlowProvider>
        <aside className="properties">
          <DraftsContext.Provider value={registry}><PropertiesView scheme={scheme} selected={selectedItems} diagnostics={diagnostics} onChange={edit} onSelect={selectOne} onStudy={addToStudy} /></DraftsContext.Provider>
        </aside>
      </main>
      <section className="bottom" aria-label="Results and analysis">
        <nav className="tabs" role="tablist">
          {([["results", "Results"], ["study", `Study${study.parameters.length ? ` (${study.parameters.length})` : ""}`], ["srm", "SRM"], ["equations", "Equations"], ["gears", "Gear table"], ["problems", `Problems (${problems.length})`]] as [Tab, string][]).map(([k, l]) => (
            <button key={k} role="tab" aria-selected={tab === k} className={tab === k ? "on" : ""} onClick={() => setTab(k)} data-testid={`tab-${k}`}>{l}</button>
          ))}
        </nav>
        <div className="tab-body">
          {tab === "results" && (
            <Sliders scheme={scheme} onValue={slide} onCommit={slideEnd} stats={liveStats} liveKey={liveKey} blocked={canLive ? "" : whyNot}
              onRange={(ref, patch) => edit({ ...scheme, sliders: (scheme.sliders ?? []).map((x) => (x.ref === ref ? { ...x, ...patch } : x)) }, `slider.range.${ref}`)}
              onRemove={(ref) => edit(removeSlider(scheme, ref))} />
          )}
          {tab === "results" && (
            runData ? (
              <div className="results">
                <div className="row">
                  <button onClick={() => download(`${fileName(runScheme.current)}.csv`, toCSV(runData), "text/csv")} data-testid="dl-csv">Download CSV</button>
                  <button onClick={() => download(`${fileName(runScheme.current)}.result.json`, JSON.stringify({ ...runData, status: run.status }) + "\n", "application/json")} data-testid="dl-json">Download JSON</button>
                  {run.runId !== null && <a href={api.runCsvUrl(run.runId)} download>CSV of stored run #{run.runId}</a>}
                  <label>Compare with <select value={overlayKey} onChange={(e) => chooseOverlay(e.target.value)} data-testid="overlay">
                    <option value="">—</option>
                    {pastRuns.map((p, i) => <option key={`s${i}`} value={`s:${i}`}>{p.label} (this session)</option>)}
                    {serverRuns.filter((r) => r.id !== run.runId).map((r) => <option key={`r${r.id}`} value={`r:${r.id}`}>saved run #{r.id} ({new Date(r.created).toLocaleString()})</option>)}
                  </select></label>
                  <label title="Click masses or devices on the canvas to show their series"><input type="checkbox" checked={onlySelected} onChange={(e) => setOnlySelected(e.target.checked)} /> only the selected items' series</label>
                  <label>Speeds in <select value={speedUnit} onChange={(e) => setSpeedUnit(e.target.value as "rad/s" | "rpm")} data-testid="speed-unit"><option value="rad/s">rad/s</option><option value="rpm">rpm</option></select></label>
                  <label>Chart height <select value={chartHeight} onChange={(e) => setChartHeight(Number(e.target.value))} data-testid="chart-height"><option value={290}>small</option><option value={420}>medium</option><option value={600}>large</option></select></label>
                </div>
                <details className="series-list" data-testid="series-list">
                  <summary>Series</summary>
                  {panels.map((p) => (
                    <fieldset key={p.id}><legend>{p.title}</legend>
                      {p.traces.filter((t, i, a) => a.findIndex((u) => u.series === t.series) === i).map((t) => (
                        <label key={t.series} className="small"><input type="checkbox" checked={!hidden.has(t.series)} data-testid={`series-${t.series}`}
                          onChange={(e) => setHidden((h) => { const n = new Set(h); if (e.target.checked) n.delete(t.series); else n.add(t.series); return n; })} /> {t.name}</label>
                      ))}
                    </fieldset>
                  ))}
                </details>
                <div className="events" data-testid="events">
                  {runData.events.map((e, i) => <span key={i} className={`event ev-${e.event}`} data-testid="event-item">{e.device} {e.event} @ {e.time.toFixed(4)} s</span>)}
                  {runData.events.length === 0 && <span className="muted">no lock/unlock events</span>}
                </div>
                <Charts panels={panels} events={runData.events} tEnd={runScheme.current.simulation.t_end} revision={run.revision} onPick={(id) => setSelected(new Set([id]))} large={present} height={chartHeight} immediate={!!liveKey && run.status !== "running"} quick={liveQuick && run.status !== "running"} drawKey={liveKey} />
              </div>
            ) : <p className="muted">Press ▶ Run: the charts grow while the solver runs.</p>
          )}
          {tab === "study" && <StudyPanel scheme={scheme} draft={study} onDraft={setStudy} session={studySession} onSession={setStudySession} onOpenRun={openStudyRun} />}
          {tab === "srm" && <SrmView scheme={scheme} valid={valid !== false} />}
          {tab === "equations" && <EquationsView scheme={scheme} valid={valid !== false} lambda={lambdaNow} lambdaTime={runData?.time.length ? runData.time[runData.time.length - 1]! : null} onNotice={setNotice} />}
          {tab === "gears" && <GearView key={opened} scheme={scheme} valid={valid !== false} />}
          {tab === "problems" && (
            <ul className="problems" data-testid="problems">
              {problems.map((d, i) => (
                <li key={i} className={`sev-${d.severity}`} onClick={() => { const id = d.device ?? itemOfPath(scheme, d.path); if (id) setSelected(new Set([id])); }}>
                  <b>{d.severity}</b> <code>{d.path}</code> {d.device && <span>[{d.device}]</span>} {d.message}
                </li>
              ))}
              {problems.length === 0 && <li className="muted">No problems.</li>}
            </ul>
          )}
        </div>
        {general.length > 0 && tab !== "problems" && <div className="general-diag" role="alert">{general.map((d) => `${d.path}: ${d.message}`).join(" · ")}</div>}
      </section>
      {dialog === "examples" && <ExamplesDialog onClose={() => setDialog(null)} onOpen={(s, what) => { openScheme(s, null, null, what); setDialog(null); }} onRestore={(p) => { openScheme(p.scheme, p.serverId, p.serverVersion, `"${p.scheme.name || "Untitled"}" again`); setDialog(null); }} />}
      {dialog === "share" && <ShareDialog scheme={scheme} onClose={() => setDialog(null)} onNotice={setNotice} />}
      {dialog === "open" && <OpenDialog onClose={() => setDialog(null)} onOpen={(s, id, v) => { openScheme(s, id, v, `saved scheme #${id}`); setDialog(null); }} />}
    </div>
  );
}

function ExamplesDialog({ onClose, onOpen, onRestore }: { onClose: () => void; onOpen: (s: Scheme, what: string) => void; onRestore: (p: Saved) => void }): ReactElement {
  const [list, setList] = useState<ExampleInfo[] | null>(null);
  const previous = useMemo(() => loadAutosave(localStorage, PREVIOUS_KEY), []);
  const [err, setErr] = useState<string | null>(null);
  // the example being fetched: the gallery waits for it; closed before it arrives, the dialog
  // drops it (it would replace what the user went back to edit)
  const [opening, setOpening] = useState<string | null>(null);
  const open = useRef(true);
  useEffect(() => { open.current = true; return () => { open.current = false; }; }, []);
  useEffect(() => { api.examples().then(setList, (e: unknown) => setErr(String(e))); }, []);
  const pick = (x: ExampleInfo) => {
    if (opening !== null) return; // one at a time
    setOpening(x.name);
    api.example(x.name).then(
      (s) => { if (open.current) onOpen(s, `the example "${x.title}"`); },
      (e: unknown) => { if (open.current) { setOpening(null); setErr(String(e)); } },
    );
  };
  return (
    <Dialog label="Examples" onClose={onClose} testId="examples-dialog">
        <h3>Examples <button className="close" onClick={onClose} aria-label="Close">×</button></h3>
        {err && <p className="error">{err}</p>}
        {!list && !err && <p className="muted">Loading…</p>}
        {opening && <p className="muted" data-testid="example-opening">Opening {opening}…</p>}
        <div className="gallery">
          {list?.map((x) => (
            <button key={x.name} className="example" data-testid={`example-${x.name}`} aria-disabled={opening !== null} onClick={() => pick(x)}>
              <b>{x.title}</b><span className="muted small">{x.name}</span><span className="small">{x.description}</span>
            </button>
          ))}
        </div>
        {previous && <p className="small"><button onClick={() => onRestore(previous)} data-testid="restore-previous">Restore "{previous.scheme.name || "Untitled"}"</button> <span className="muted">the scheme that the last New, example or import replaced</span></p>}
        <p className="muted small">Or close this and build a scheme from the palette on the left.</p>
    </Dialog>
  );
}

function OpenDialog({ onClose, onOpen }: { onClose: () => void; onOpen: (s: Scheme, id: number, version: number) => void }): ReactElement {
  const [list, setList] = useState<SchemeInfo[] | null>(null);
  const [err, setErr] = useState<string | null>(null);
  const refresh = useCallback(() => api.listSchemes().then(setList, (e: unknown) => setErr(String(e))), []);
  useEffect(() => { void refresh(); }, [refresh]);
  return (
    <Dialog label="Open a saved scheme" onClose={onClose} testId="open-dialog">
        <h3>Saved schemes <button className="close" onClick={onClose} aria-label="Close">×</button></h3>
        {err && <p className="error">{err}</p>}
        {list?.length === 0 && <p className="muted">Nothing saved yet.</p>}
        <ul className="saved">
          {list?.map((s) => (
            <li key={s.id}>
              <button onClick={() => api.getScheme(s.id).then((r) => onOpen(r.scheme as unknown as Scheme, r.id, r.version), (e: unknown) => setErr(String(e)))}>#{s.id} {s.name}</button>
              <span className="muted small">v{s.version} · {new Date(s.updated).toLocaleString()}</span>
              <button className="danger" onClick={() => { if (confirm(`Delete "${s.name}" from the server?`)) void api.deleteScheme(s.id).then(refresh); }}>Delete</button>
            </li>
          ))}
        </ul>
    </Dialog>
  );
}

function ShareDialog({ scheme, onClose, onNotice }: { scheme: Scheme; onClose: () => void; onNotice: (s: string) => void }): ReactElement {
  const [withSim, setWithSim] = useState(true);
  const [presentView, setPresentView] = useState(false);
  const url = shareUrl(location, scheme, { withSimulation: withSim, present: presentView });
  const copy = () => {
    const input = document.querySelector<HTMLInputElement>("[data-testid='share-url']");
    const fallback = () => { input?.focus(); input?.select(); onNotice("The link is selected: press Ctrl+C."); };
    if (navigator.clipboard?.writeText) navigator.clipboard.writeText(url).then(() => onNotice("The link is copied."), fallback);
    else fallback();
  };
  return (
    <Dialog label="Share by link" onClose={onClose} testId="share-dialog">
      <h3>Share by link <button className="close" onClick={onClose} aria-label="Close">×</button></h3>
      <p className="small">Whoever opens this link gets this scheme in their editor. The scheme travels inside the link (after the #): nothing is stored on the server.</p>
      <label className="small"><input type="checkbox" checked={withSim} onChange={(e) => setWithSim(e.target.checked)} /> with the simulation settings (tolerances, output interval)</label>{" "}
      <label className="small"><input type="checkbox" checked={presentView} onChange={(e) => setPresentView(e.target.checked)} data-testid="share-present" /> open in the presentation view</label>
      <div className="row" style={{ marginTop: 6 }}>
        <input readOnly value={url} data-testid="share-url" aria-label="Link" style={{ flex: 1 }} onFocus={(e) => e.target.select()} />
        <button onClick={copy} data-testid="share-copy">Copy link</button>
      </div>
      <p className="muted small">{url.length.toLocaleString()} characters.</p>
    </Dialog>
  );
}
