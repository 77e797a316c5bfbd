// The live sliders of the scheme (its optional `sliders` field): one range input per parameter;
// moving one changes the number in the scheme and re-runs (App.tsx). The range ends are edited
// here; a slider is added from the Properties panel ("Add slider").
import { useEffect, useRef, useState, type ReactElement } from "react";
import type { Scheme } from "../api/types";
import { paramOf, sliderStep, sliderValue, type Slider } from "../scheme/refs";
import { prepareStream } from "../api/client";
import { parseNumber } from "../signals/signal";

export interface LiveStats {
  /** live runs started, accepted by the server (its header arrived: the run is on), superseded by
   * a newer value (cancel sent, or never sent when not connected yet), stopped by the server
   * after that cancel, and finished and drawn */
  started: number; accepted: number; superseded: number; cancelled: number; finished: number;
}

interface Props {
  scheme: Scheme;
  /** the value while the slider moves (`input` events) */
  onValue: (ref: string, value: number) => void;
  /** the value where the slider was released (`change`: mouse up, a key press) */
  onCommit: (ref: string, value: number) => void;
  onRange: (ref: string, patch: Partial<Pick<Slider, "min" | "max" | "step">>) => void;
  onRemove: (ref: string) => void;
  /** why moving a slider does not run now ("" when it does) */
  blocked: string;
  stats: LiveStats;
  /** the key of the last finished live run (the charts write it to data-drawn-key once drawn) */
  liveKey: string;
}

const fmt = (v: number) => (Math.abs(v) >= 1e5 || (v !== 0 && Math.abs(v) < 1e-3) ? v.toExponential(3) : String(+v.toPrecision(5)));

export function Sliders({ scheme, onValue, onCommit, onRange, onRemove, blocked, stats, liveKey }: Props): ReactElement | null {
  const list = scheme.sliders ?? [];
  if (!list.length) return null;
  return (
    <div className="sliders" data-testid="sliders" role="group" aria-label="Live sliders"
      data-live-started={stats.started} data-live-accepted={stats.accepted} data-live-superseded={stats.superseded} data-live-cancelled={stats.cancelled} data-live-finished={stats.finished} data-live-key={liveKey}>
      {list.map((s) => <SliderRow key={s.ref} scheme={scheme} slider={s} onValue={onValue} onCommit={onCommit} onRange={onRange} onRemove={onRemove} />)}
      {blocked && <span className="why-not small" data-testid="sliders-blocked">{blocked}</span>}
      <span className="muted small">Drag to re-run (on the charts' pixel grid while you drag, on the scheme's output grid when you let go); the previous run stays faint; runs of older values are cancelled.</span>
    </div>
  );
}

function SliderRow({ scheme, slider, onValue, onCommit, onRange, onRemove }: { scheme: Scheme; slider: Slider; onValue: Props["onValue"]; onCommit: Props["onCommit"]; onRange: Props["onRange"]; onRemove: Props["onRemove"] }): ReactElement {
  const p = paramOf(scheme, slider.ref);
  // where the thumb is while the scheme's edit is pending (App renders it as a transition)
  const [pos, setPos] = useState<number | null>(null);
  const dragging = useRef(false);
  const inScheme = sliderValue(scheme, slider);
  // a value from elsewhere (undo, the field) moves the thumb, unless the thumb is held
  useEffect(() => { if (!dragging.current) setPos(null); }, [inScheme]);
  // React's onChange of a range input is the `input` event; the release is the native `change`
  const input = useRef<HTMLInputElement>(null);
  const commit = useRef(onCommit);
  commit.current = onCommit;
  useEffect(() => {
    const el = input.current;
    if (!el) return;
    const on = () => { dragging.current = false; setPos(null); commit.current(slider.ref, el.valueAsNumber); };
    el.addEventListener("change", on);
    return () => el.removeEventListener("change", on);
  }, [slider.ref]);
  const value = pos ?? inScheme;
  const id = `slider-${slider.ref.replace(/\./g, "-")}`;
  const label = p?.label ?? slider.ref;
  const unit = p?.unit ?? "";
  return (
    <div className="slider-row" data-testid={id} data-ref={slider.ref}>
      <label htmlFor={id} className="slider-label" title={slider.ref}>{label}</label>
      <RangeEnd label={`Lowest value of ${label}`} value={slider.min} check={(v) => (v < slider.max ? null : `must be below ${slider.max}`)} onCommit={(v) => onRange(slider.ref, { min: v })} testId={`${id}-min`} />
      <input id={id} ref={input} type="range" min={slider.min} max={slider.max} step={sliderStep(slider)} value={value ?? slider.min}
        aria-valuetext={value === undefined ? "not set" : `${fmt(value)} ${unit}`.trim()}
        onChange={(e) => { setPos(Number(e.target.value)); onValue(slider.ref, Number(e.target.value)); }} data-testid={`${id}-input`}
        onPointerDown={() => { dragging.current = true; prepareStream(); }} onFocus={prepareStream}
        onPointerUp={() => { dragging.current = false; }} onPointerCancel={() => { dragging.current = false; }} />
      <RangeEnd label={`Highest value of ${label}`} value={slider.max} check={(v) => (v > slider.min ? null : `must be above ${slider.min}`)} onCommit={(v) => onRange(slider.ref, { max: v })} testId={`${id}-max`} />
      <output htmlFor={id} className="slider-value" data-testid={`${id}-value`}>{value === undefined ? "—" : fmt(value)}</output>
      {unit && <span className="unit">{unit}</span>}
      <button type="button" className="close" aria-label={`Remove the slider of ${label}`} title="Remove this slider" onClick={() => onRemove(slider.ref)}>×</button>
    </div>
  );
}

/** One end of a slider's range: typed text is applied when it is a number that keeps min < max. */
function RangeEnd({ label, value, check, onCommit, testId }: { label: string; value: number; check: (v: number) => string | null; onCommit: (v: number) => void; testId: string }): ReactElement {
  const [text, setText] = useState(String(value));
  const [err, setErr] = useState<string | null>(null);
  useEffect(() => { setText(String(value)); setErr(null); }, [value]);
  return (
    <span className="range-end">
      <input aria-label={label} value={text} inputMode="decimal" size={7} aria-invalid={!!err} data-testid={testId} title={err ?? label}
        onChange={(e) => {
          setText(e.target.value);
          const r = parseNumber(e.target.value);
          const problem = r.ok ? check(r.value) : r.error;
          setErr(problem);
          if (r.ok && !problem) onCommit(r.value);
        }} />
      {err && <span className="field-error" role="alert">{err}</span>}
    </span>
  );
}
