// Inputs that keep what the user types, commit only valid values and say inline what is wrong.
import { useEffect, useRef, useState, type ReactElement } from "react";
import type { Trigger } from "../api/types";
import { checkNumber, type FieldSpec } from "../scheme/catalog";
import { describeBounds } from "../scheme/schemaFields";
import { formatTable, parseNumber, parseNumbers, parseTable } from "../signals/signal";
import { useDraft } from "./drafts";

interface NumberFieldProps {
  spec: FieldSpec;
  value: number | null | undefined;
  onChange: (v: number | undefined) => void;
  serverError?: string | undefined;
  testId?: string;
}

export function NumberField({ spec, value, onChange, serverError, testId }: NumberFieldProps): ReactElement {
  const shown = value === undefined || value === null ? "" : String(value);
  const { key: draftKey, item, registry } = useDraft(testId ?? spec.key);
  // an unapplied value typed earlier (this item was selected before) is shown again, with its error
  const draft = registry.get(draftKey);
  const [text, setText] = useState(draft?.text ?? shown);
  const [localError, setLocalError] = useState<string | null>(draft?.error ?? null);
  const first = useRef(true);
  useEffect(() => {
    if (first.current) { first.current = false; return; }
    // the value changed from outside (undo, another editor): it replaces what was typed
    setText((t) => { const p = parseNumber(t); return p.ok && p.value === value ? t : shown; });
    setLocalError(null);
    registry.set(draftKey, null);
  }, [shown, value]); // eslint-disable-line react-hooks/exhaustive-deps
  const report = (t: string, err: string | null) => registry.set(draftKey, err ? { item, label: spec.label, field: testId ?? spec.key, text: t, error: err } : null);
  const commit = (t: string) => {
    setText(t);
    if (t.trim() === "") {
      const err = spec.required ? "required" : null;
      setLocalError(err);
      report(t, err);
      if (!err) onChange(undefined);
      return;
    }
    const p = parseNumber(t);
    if (!p.ok) { setLocalError(p.error); report(t, p.error); return; }
    const err = checkNumber(spec, p.value);
    setLocalError(err);
    report(t, err);
    if (!err) onChange(p.value);
  };
  const error = localError ?? serverError ?? null;
  const id = `f-${testId ?? spec.key}`;
  const bounds = describeBounds(spec);
  return (
    <label className={`field${error ? " invalid" : ""}`} title={[spec.help, bounds && `allowed: ${bounds}`].filter(Boolean).join(" — ")} htmlFor={id}>
      <span className="field-label">{spec.label}{spec.required ? " *" : ""}</span>
      <span className="field-input">
        <input id={id} data-testid={id} inputMode="decimal" value={text} placeholder={spec.default !== undefined ? String(spec.default) : ""} onChange={(e) => commit(e.target.value)} aria-invalid={!!error} />
        {spec.unit && <span className="unit">{spec.unit}</span>}
      </span>
      {error && <span className="field-error" role="alert">{error}</span>}
    </label>
  );
}

interface NumbersFieldProps { spec: FieldSpec; value: number[] | undefined; onChange: (v: number[]) => void; serverError?: string | undefined }

export function NumbersField({ spec, value, onChange, serverError }: NumbersFieldProps): ReactElement {
  const shown = (value ?? []).join(" ");
  const { key: draftKey, item, registry } = useDraft(spec.key);
  const draft = registry.get(draftKey);
  const [text, setText] = useState(draft?.text ?? shown);
  const [err, setErr] = useState<string | null>(draft?.error ?? null);
  const first = useRef(true);
  useEffect(() => {
    if (first.current) { first.current = false; return; }
    setText((t) => (parseNumbers(t).ok && (parseNumbers(t) as { value: number[] }).value.join(" ") === shown ? t : shown));
  }, [shown]);
  const error = err ?? serverError ?? null;
  return (
    <label className={`field${error ? " invalid" : ""}`} title={spec.help}>
      <span className="field-label">{spec.label}{spec.required ? " *" : ""}</span>
      <span className="field-input">
        <input data-testid={`f-${spec.key}`} value={text} aria-invalid={!!error} onChange={(e) => {
          setText(e.target.value);
          const p = parseNumbers(e.target.value);
          if (p.ok) { setErr(null); registry.set(draftKey, null); onChange(p.value); }
          else { setErr(p.error); registry.set(draftKey, { item, label: spec.label, field: spec.key, text: e.target.value, error: p.error }); }
        }} />
        {spec.unit && <span className="unit">{spec.unit}</span>}
      </span>
      {error && <span className="field-error" role="alert">{error}</span>}
    </label>
  );
}

interface TableFieldProps { spec: FieldSpec; value: number[][] | undefined; onChange: (v: number[][] | undefined) => void; serverError?: string | undefined }

/** Rows [x, value], one per line; empty leaves the field out (its default). */
export function TableField({ spec, value, onChange, serverError }: TableFieldProps): ReactElement {
  const shown = value ? formatTable(value) : "";
  const cols = spec.columns ?? 2;
  const { key: draftKey, item, registry } = useDraft(spec.key);
  const draft = registry.get(draftKey);
  const [text, setText] = useState(draft?.text ?? shown);
  const [err, setErr] = useState<string | null>(draft?.error ?? null);
  const first = useRef(true);
  useEffect(() => {
    if (first.current) { first.current = false; return; }
    setText((t) => { const p = parseTable(t, cols); return p.ok && formatTable(p.value) === shown ? t : shown; });
  }, [shown]);
  const error = err ?? serverError ?? null;
  return (
    <label className={`field${error ? " invalid" : ""}`} title={spec.help}>
      <span className="field-label">{spec.label}{spec.required ? " *" : ""}</span>
      <span className="field-input">
        <textarea data-testid={`f-${spec.key}`} rows={3} value={text} placeholder={cols === 2 ? "x value (one row per line)" : `${cols} numbers per row (one row per line)`} aria-invalid={!!error} onChange={(e) => {
          const t = e.target.value;
          setText(t);
          if (t.trim() === "") {
            const req = spec.required ? "required" : null;
            setErr(req);
            registry.set(draftKey, req ? { item, label: spec.label, field: spec.key, text: t, error: req } : null);
            if (!req) onChange(undefined);
            return;
          }
          const p = parseTable(t, cols);
          if (p.ok) { setErr(null); registry.set(draftKey, null); onChange(p.value); }
          else { setErr(p.error); registry.set(draftKey, { item, label: spec.label, field: spec.key, text: t, error: p.error }); }
        }} />
      </span>
      {error && <span className="field-error" role="alert">{error}</span>}
    </label>
  );
}

interface TriggerFieldProps { spec: FieldSpec; value: Trigger | null | undefined; series: string[]; onChange: (v: Trigger | undefined) => void; serverError?: string | undefined }

/** A shift trigger as structured data: series, above/below, value, optional ratio_to. */
export function TriggerField({ spec, value, series, onChange, serverError }: TriggerFieldProps): ReactElement {
  const sense = value?.below != null ? "below" : "above";
  const num = value ? (value.below ?? value.above ?? 0) : 0;
  const [text, setText] = useState(String(num));
  const [err, setErr] = useState<string | null>(null);
  const emit = (next: { series?: string; sense?: string; value?: number; ratio_to?: string | null }) => {
    const s = next.series ?? value?.series ?? series[0] ?? "";
    const k = next.sense ?? sense;
    const v = next.value ?? num;
    const r = next.ratio_to === undefined ? value?.ratio_to ?? null : next.ratio_to;
    const t: Trigger = k === "below" ? { series: s, below: v } : { series: s, above: v };
    if (r) t.ratio_to = r;
    onChange(t);
  };
  const error = err ?? serverError ?? null;
  return (
    <fieldset className={`field trigger${error ? " invalid" : ""}`} title={spec.help} data-testid="f-trigger">
      <label className="field"><span className="field-label">{spec.label}</span>
        <select data-testid="f-trigger-on" value={value ? "on" : "off"} onChange={(e) => (e.target.value === "on" ? emit({}) : onChange(undefined))}>
          <option value="off">t = 0 (no trigger)</option>
          <option value="on">a condition</option>
        </select>
      </label>
      {value && (
        <>
          <label className="field"><span className="field-label">Series</span>
            <select data-testid="f-trigger-series" value={value.series} onChange={(e) => emit({ series: e.target.value })}>
              {!series.includes(value.series) && <option value={value.series}>{value.series}</option>}
              {series.map((n) => <option key={n} value={n}>{n}</option>)}
            </select>
          </label>
          <label className="field"><span className="field-label">÷ series</span>
            <select data-testid="f-trigger-ratio" value={value.ratio_to ?? ""} onChange={(e) => emit({ ratio_to: e.target.value || null })}>
              <option value="">— (the value itself)</option>
              {series.map((n) => <option key={n} value={n}>{n}</option>)}
            </select>
          </label>
          <label className="field"><span className="field-label">Fires</span>
            <select data-testid="f-trigger-sense" value={sense} onChange={(e) => emit({ sense: e.target.value })}>
              <option value="above">above</option>
              <option value="below">below</option>
            </select>
          </label>
          <label className="field"><span className="field-label">Value</span>
            <span className="field-input">
              <input data-testid="f-trigger-value" inputMode="decimal" value={text} aria-invalid={!!error} onChange={(e) => {
                setText(e.target.value);
                const p = parseNumber(e.target.value);
                if (!p.ok) { setErr(p.error); return; }
                setErr(null);
                emit({ value: p.value });
              }} />
            </span>
          </label>
        </>
      )}
      {error && <span className="field-error" role="alert">{error}</span>}
    </fieldset>
  );
}

export function TextField({ label, value, onChange, error, testId }: { label: string; value: string; onChange: (v: string) => void; error?: string | null; testId?: string }): ReactElement {
  return (
    <label className={`field${error ? " invalid" : ""}`}>
      <span className="field-label">{label}</span>
      <span className="field-input"><input data-testid={testId} value={value} onChange={(e) => onChange(e.target.value)} /></span>
      {error && <span className="field-error" role="alert">{error}</span>}
    </label>
  );
}

export { formatTable };
