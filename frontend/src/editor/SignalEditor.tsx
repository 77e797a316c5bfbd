// Editor of a signal (number, table, step, sine) with a small preview plot over the run.
import { useEffect, useMemo, useRef, useState, type ReactElement } from "react";
import type { Signal } from "../api/types";
import type { FieldSpec } from "../scheme/catalog";
import { convertSignal, formatTable, parseTable, sample, signalKind, type SignalKind } from "../signals/signal";
import { useDraft } from "./drafts";
import { NumberField } from "./fields";

interface Props { spec: FieldSpec; value: Signal | undefined; tEnd: number; onChange: (s: Signal) => void; serverError?: string | undefined }

export function SignalEditor({ spec, value, tEnd, onChange, serverError }: Props): ReactElement {
  const kind = signalKind(value);
  const v = value ?? spec.default ?? 0;
  return (
    <fieldset className="signal" data-testid={`signal-${spec.key}`}>
      <legend title={spec.help}>{spec.label}{spec.unit ? ` (${spec.unit})` : ""}</legend>
      <div className="signal-kinds" role="radiogroup">
        {(["number", "table", "step", "sine"] as SignalKind[]).map((k) => (
          <button key={k} type="button" role="radio" aria-checked={k === kind} className={k === kind ? "on" : ""} onClick={() => onChange(convertSignal(v, k, tEnd))}>{k}</button>
        ))}
      </div>
      {kind === "number" && <NumberField spec={{ ...spec, type: "number", label: `${spec.label}`, required: true }} value={v as number} onChange={(x) => x !== undefined && onChange(x)} serverError={serverError} testId={`${spec.key}-value`} />}
      {kind === "table" && <TableInput table={(v as { table: [number, number][] }).table} onChange={(table) => onChange({ table })} field={spec.key} label={spec.label} />}
      {kind === "step" && (() => {
        const st = (v as { step: { time: number; before?: number; after?: number } }).step;
        const set = (patch: Partial<typeof st>) => onChange({ step: { ...st, ...patch } });
        return (
          <div className="signal-grid">
            <NumberField spec={{ key: "time", label: "Time", unit: "s", type: "number", required: true, help: "Switching time" }} value={st.time} onChange={(x) => x !== undefined && set({ time: x })} testId={`${spec.key}-time`} />
            <NumberField spec={{ key: "before", label: "Before", type: "number", help: "Value before the step", default: 0 }} value={st.before ?? 0} onChange={(x) => set({ before: x ?? 0 })} testId={`${spec.key}-before`} />
            <NumberField spec={{ key: "after", label: "After", type: "number", help: "Value from the step on", default: 1 }} value={st.after ?? 1} onChange={(x) => set({ after: x ?? 1 })} testId={`${spec.key}-after`} />
          </div>
        );
      })()}
      {kind === "sine" && (() => {
        const sn = (v as { sine: { amplitude?: number; frequency?: number; phase?: number; offset?: number; start?: number; stop?: number | null } }).sine;
        const set = (patch: Partial<typeof sn>) => onChange({ sine: { ...sn, ...patch } });
        const f = (key: "amplitude" | "frequency" | "phase" | "offset" | "start", label: string, unit?: string, def = 0, help = label) => (
          <NumberField spec={{ key, label, type: "number", help, default: def, ...(unit ? { unit } : {}) }} value={sn[key] ?? def} onChange={(x) => set({ [key]: x ?? def })} testId={`${spec.key}-${key}`} />
        );
        // no stop (empty): the sine runs to the end of the run
        const stop = (
          <NumberField spec={{ key: "stop", label: "Stop", type: "number", unit: "s", help: "From this time on the offset alone (empty: never)" }} value={sn.stop ?? undefined}
            onChange={(x) => { const { stop: _old, ...rest } = sn; onChange({ sine: x === undefined ? rest : { ...rest, stop: x } }); }} testId={`${spec.key}-stop`} />
        );
        return <div className="signal-grid">{f("amplitude", "Amplitude", undefined, 1)}{f("frequency", "Frequency", "Hz", 1)}{f("phase", "Phase", "rad", 0, "Phase at the start")}{f("offset", "Offset")}{f("start", "Start", "s", 0, "Before this time the offset alone")}{stop}</div>;
      })()}
      <Preview signal={v} tEnd={tEnd} />
    </fieldset>
  );
}

function TableInput({ table, onChange, field, label }: { table: [number, number][]; onChange: (t: [number, number][]) => void; field: string; label: string }): ReactElement {
  const shown = formatTable(table);
  const { key: draftKey, item, registry } = useDraft(`${field}-table`);
  const draft = registry.get(draftKey);
  const [text, setText] = useState(draft?.text ?? shown);
  const [err, setErr] = useState<string | null>(draft?.error ?? null);
  const first = useRef(true);
  useEffect(() => {
    if (first.current) { first.current = false; return; }
    setText((t) => (parseTable(t).ok && formatTable((parseTable(t) as { value: [number, number][] }).value) === shown ? t : shown));
  }, [shown]);
  return (
    <label className={`field${err ? " invalid" : ""}`}>
      <span className="field-label">Rows "t value"</span>
      <textarea rows={4} value={text} data-testid="signal-table" onChange={(e) => {
        setText(e.target.value);
        const p = parseTable(e.target.value);
        if (p.ok) { setErr(null); registry.set(draftKey, null); onChange(p.value); }
        else { setErr(p.error); registry.set(draftKey, { item, label: `${label} table`, field: `${field}-table`, text: e.target.value, error: p.error }); }
      }} aria-invalid={!!err} />
      {err && <span className="field-error" role="alert">{err}</span>}
    </label>
  );
}

export function Preview({ signal, tEnd, width = 220, height = 56 }: { signal: Signal; tEnd: number; width?: number; height?: number }): ReactElement {
  const { path, lo, hi } = useMemo(() => {
    const { t, v } = sample(signal, tEnd > 0 ? tEnd : 1, 120);
    let lo = Math.min(...v), hi = Math.max(...v);
    if (hi - lo < 1e-12) { lo -= 1; hi += 1; }
    const span = tEnd > 0 ? tEnd : 1;
    const px = (x: number) => 4 + ((width - 8) * x) / span;
    const py = (y: number) => height - 4 - ((height - 8) * (y - lo)) / (hi - lo);
    return { path: t.map((x, i) => `${i ? "L" : "M"}${px(x).toFixed(1)} ${py(v[i]!).toFixed(1)}`).join(" "), lo, hi };
  }, [signal, tEnd, width, height]);
  return (
    <svg className="signal-preview" width={width} height={height} data-testid="signal-preview" role="img" aria-label="signal preview">
      <rect x={0.5} y={0.5} width={width - 1} height={height - 1} fill="#fff" stroke="#ccd" />
      <path d={path} fill="none" stroke="#2563eb" strokeWidth={1.5} />
      <text x={4} y={10} fontSize={9} fill="#667">{+hi.toPrecision(3)}</text>
      <text x={4} y={height - 6} fontSize={9} fill="#667">{+lo.toPrecision(3)}</text>
      <text x={width - 4} y={height - 6} fontSize={9} fill="#667" textAnchor="end">{tEnd} s</text>
    </svg>
  );
}
