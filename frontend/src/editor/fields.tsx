// Inputs that keep what the user types, commit only valid values and say inline what is wrong.
import { useEffect, useRef, useState, type ReactElement } from "react";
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
  const { key: draftKey, item, registry } = useDraft(spec.key);
  const draft = registry.get(draftKey);
  const [text, setText] = useState(draft?.text ?? shown);
  const [err, setErr] = useState<string | null>(draft?.error ?? null);
  const first = useRef(true);
  useEffect(() => {
    if (first.current) { first.current = false; return; }
    setText((t) => { const p = parseTable(t); return p.ok && formatTable(p.value) === shown ? t : shown; });
  }, [shown]);
  const error = err ?? serverError ?? null;
  return (
    <label className={`field${error ? " invalid" : ""}`} title={spec.help}>
      <span className="field-label">{spec.label}{spec.required ? " *" : ""}</span>
      <span className="field-input">
        <textarea data-testid={`f-${spec.key}`} rows={3} value={text} placeholder="x value (one row per line)" aria-invalid={!!error} onChange={(e) => {
          const t = e.target.value;
          setText(t);
          if (t.trim() === "") {
            const req = spec.required ? "required" : null;
            setErr(req);
            registry.set(draftKey, req ? { item, label: spec.label, field: spec.key, text: t, error: req } : null);
            if (!req) onChange(undefined);
            return;
          }
          const p = parseTable(t);
          if (p.ok) { setErr(null); registry.set(draftKey, null); onChange(p.value); }
          else { setErr(p.error); registry.set(draftKey, { item, label: spec.label, field: spec.key, text: t, error: p.error }); }
        }} />
      </span>
      {error && <span className="field-error" role="alert">{error}</span>}
    </label>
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
