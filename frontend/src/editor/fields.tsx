// Inputs that keep what the user types, commit only valid values and say inline what is wrong.
import { useEffect, useState, type ReactElement } from "react";
import { checkNumber, type FieldSpec } from "../scheme/catalog";
import { formatTable, parseNumber, parseNumbers } from "../signals/signal";

interface NumberFieldProps {
  spec: FieldSpec;
  value: number | null | undefined;
  onChange: (v: number | undefined) => void;
  serverError?: string | undefined;
  testId?: string;
}

export function NumberField({ spec, value, onChange, serverError, testId }: NumberFieldProps): ReactElement {
  const shown = value === undefined || value === null ? "" : String(value);
  const [text, setText] = useState(shown);
  const [localError, setLocalError] = useState<string | null>(null);
  useEffect(() => {
    setText((t) => { const p = parseNumber(t); return p.ok && p.value === value ? t : shown; });
    setLocalError(null);
  }, [shown, value]);
  const commit = (t: string) => {
    setText(t);
    if (t.trim() === "") {
      const err = spec.required ? "required" : null;
      setLocalError(err);
      if (!err) onChange(undefined);
      return;
    }
    const p = parseNumber(t);
    if (!p.ok) { setLocalError(p.error); return; }
    const err = checkNumber(spec, p.value);
    setLocalError(err);
    if (!err) onChange(p.value);
  };
  const error = localError ?? serverError ?? null;
  const id = `f-${testId ?? spec.key}`;
  return (
    <label className={`field${error ? " invalid" : ""}`} title={spec.help} htmlFor={id}>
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
  const [text, setText] = useState(shown);
  const [err, setErr] = useState<string | null>(null);
  useEffect(() => setText((t) => (parseNumbers(t).ok && (parseNumbers(t) as { value: number[] }).value.join(" ") === shown ? t : shown)), [shown]);
  const error = err ?? serverError ?? null;
  return (
    <label className={`field${error ? " invalid" : ""}`} title={spec.help}>
      <span className="field-label">{spec.label}{spec.required ? " *" : ""}</span>
      <span className="field-input">
        <input data-testid={`f-${spec.key}`} value={text} onChange={(e) => {
          setText(e.target.value);
          const p = parseNumbers(e.target.value);
          if (p.ok) { setErr(null); onChange(p.value); } else setErr(p.error);
        }} />
        {spec.unit && <span className="unit">{spec.unit}</span>}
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
