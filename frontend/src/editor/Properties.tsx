// Properties of the selected item (or of the scheme when nothing is selected).
import { useState, type ReactElement } from "react";
import type { Device, Diagnostic, Load, Mass, Scheme, Signal, Trigger } from "../api/types";
import { DEVICE_KINDS, ID_RE, LOAD_KINDS, MASS_FIELDS, SIMULATION_FIELDS, allIds, triggerSeries, type FieldSpec } from "../scheme/catalog";
import { NumberField, NumbersField, TableField, TextField, TriggerField } from "./fields";
import { findItem, replaceItem } from "./graph";
import { DraftScope } from "./drafts";
import { SignalEditor } from "./SignalEditor";
import { addSlider, defaultRange, getRef, paramsOf } from "../scheme/refs";

interface Props {
  scheme: Scheme;
  selected: string[];
  diagnostics: Diagnostic[];
  onChange: (s: Scheme, coalesce: string) => void;
  onSelect: (id: string) => void;
  /** add a parameter to the study (the Study tab); absent: no such button */
  onStudy?: (ref: string) => void;
}

type Item = Mass | Device | Load;

/** Diagnostics of one item, keyed by the field they name ('' for the item as a whole). */
function itemDiagnostics(scheme: Scheme, id: string, diagnostics: Diagnostic[]): Map<string, string[]> {
  const out = new Map<string, string[]>();
  const found = findItem(scheme, id);
  if (!found) return out;
  const list = found.kind === "mass" ? scheme.masses : found.kind === "device" ? scheme.devices : scheme.loads;
  const index = (list as { id: string }[] | undefined)?.findIndex((x) => x.id === id) ?? -1;
  const prefix = `${found.kind === "mass" ? "masses" : found.kind === "device" ? "devices" : "loads"}[${index}]`;
  for (const d of diagnostics) {
    let key: string | null = null;
    if (d.path.startsWith(prefix)) key = d.path.slice(prefix.length).replace(/^\./, "").replace(/\[.*$/, "").split(".")[0] ?? "";
    else if (d.device === id) key = "";
    if (key === null) continue;
    if (!out.get(key)?.includes(d.message)) out.set(key, [...(out.get(key) ?? []), d.message]);
  }
  return out;
}

export function Properties({ scheme, selected, diagnostics, onChange, onSelect, onStudy }: Props): ReactElement {
  if (selected.length === 0) return <SchemeProperties scheme={scheme} diagnostics={diagnostics} onChange={onChange} />;
  if (selected.length > 1) return <div className="panel-body"><p className="muted">{selected.length} items selected. Ctrl+C copies them, Delete removes them.</p></div>;
  const found = findItem(scheme, selected[0]!);
  if (!found) return <div className="panel-body" />;
  return <DraftScope item={found.item.id}><ItemProperties key={found.item.id} scheme={scheme} item={found.item} kind={found.kind} diagnostics={diagnostics} onChange={onChange} onSelect={onSelect} />
    <ParamTools scheme={scheme} id={found.item.id} onChange={onChange} {...(onStudy ? { onStudy } : {})} /></DraftScope>;
}

function ItemProperties({ scheme, item, kind, diagnostics, onChange, onSelect }: { scheme: Scheme; item: Item; kind: "mass" | "device" | "load"; diagnostics: Diagnostic[]; onChange: Props["onChange"]; onSelect: Props["onSelect"] }): ReactElement {
  const diag = itemDiagnostics(scheme, item.id, diagnostics);
  const [idText, setIdText] = useState(item.id);
  const [idError, setIdError] = useState<string | null>(null);
  const put = (next: Item, key: string) => onChange(replaceItem(scheme, item.id, next), `${item.id}.${key}`);
  const set = (key: string, v: unknown) => {
    const next = { ...item } as Record<string, unknown>;
    if (v === undefined) delete next[key]; else next[key] = v;
    put(next as unknown as Item, key);
  };
  const rename = (text: string) => {
    setIdText(text);
    if (!ID_RE.test(text)) { setIdError("letters, digits and _; not starting with a digit"); return; }
    if (text !== item.id && allIds(scheme).has(text)) { setIdError("this id is taken"); return; }
    setIdError(null);
    if (text !== item.id) { onChange(replaceItem(scheme, item.id, { ...item, id: text } as Item), `${item.id}.id`); onSelect(text); }
  };
  const spec = kind === "mass" ? { title: "Mass", fields: MASS_FIELDS, links: [] as string[], help: "Flywheel mass" }
    : kind === "device" ? DEVICE_KINDS[(item as Device).kind] : LOAD_KINDS[(item as Load).kind];
  const masses = (scheme.masses ?? []).map((m) => m.id);
  const tEnd = scheme.simulation.t_end;
  return (
    <div className="panel-body" data-testid="properties">
      <h3>{spec.title} <span className="muted">{item.id}</span></h3>
      <p className="muted small">{spec.help}</p>
      {diag.get("")?.map((m, i) => <div key={i} className="diag-inline" role="alert">{m}</div>)}
      <TextField label="Id" value={idText} onChange={rename} error={idError} testId="f-id" />
      <TextField label="Label" value={item.label ?? ""} onChange={(v) => set("label", v || undefined)} />
      {kind === "device" && (item as Device).links.map((l, i) => (
        <label key={i} className={`field${diag.get("links") ? " invalid" : ""}`}>
          <span className="field-label">Link {spec.links[i]}</span>
          <select data-testid={`f-link-${i}`} value={l} onChange={(e) => { const links = [...(item as Device).links]; links[i] = e.target.value; set("links", links); }}>
            <option value="">— not connected —</option>
            {masses.map((m) => <option key={m} value={m}>{m}</option>)}
          </select>
        </label>
      ))}
      {kind === "device" && diag.get("links")?.map((m, i) => <div key={i} className="field-error">{m}</div>)}
      {kind === "load" && (
        <label className="field"><span className="field-label">Mass</span>
          <select data-testid="f-mass" value={(item as Load).mass} onChange={(e) => set("mass", e.target.value)}>
            <option value="">— not connected —</option>
            {masses.map((m) => <option key={m} value={m}>{m}</option>)}
          </select>
        </label>
      )}
      {spec.fields.map((f) => f.type === "trigger"
        ? <TriggerField key={f.key} spec={f} value={(item as { trigger?: Trigger | null }).trigger} series={triggerSeries(scheme)} onChange={(v) => set(f.key, v)} serverError={diag.get(f.key)?.join("; ")} />
        : <Field key={f.key} f={f} item={item} set={set} tEnd={tEnd} error={diag.get(f.key)?.join("; ")} />)}
    </div>
  );
}

/** Pick a number of the item and give it a live slider, or add it to the study. */
function ParamTools({ scheme, id, onChange, onStudy }: { scheme: Scheme; id: string; onChange: Props["onChange"]; onStudy?: (ref: string) => void }): ReactElement | null {
  const params = paramsOf(scheme, id);
  const [ref, setRef] = useState(params[0]?.ref ?? "");
  if (!params.length) return null;
  const chosen = params.find((p) => p.ref === ref) ?? params[0]!;
  const has = (scheme.sliders ?? []).some((s) => s.ref === chosen.ref);
  const add = () => {
    const v = getRef(scheme, chosen.ref);
    if (v === undefined) return;
    onChange(addSlider(scheme, { ref: chosen.ref, ...defaultRange(chosen.spec, v) }), `slider.add.${chosen.ref}`);
  };
  return (
    <div className="panel-body param-tools" data-testid="param-tools">
      <h4>Vary a parameter</h4>
      <label className="field"><span className="field-label">Parameter</span>
        <select value={chosen.ref} onChange={(e) => setRef(e.target.value)} data-testid="param-pick">
          {params.map((p) => <option key={p.ref} value={p.ref}>{p.label}{p.unit ? ` (${p.unit})` : ""}</option>)}
        </select>
      </label>
      <div className="row">
        <button type="button" onClick={add} disabled={has} data-testid="add-slider" title="A slider under Results: dragging it re-runs the simulation">{has ? "Has a slider" : "Add slider"}</button>
        {onStudy && <button type="button" onClick={() => onStudy(chosen.ref)} data-testid="add-to-study" title="Add this parameter to the study (Study tab)">Add to study</button>}
      </div>
    </div>
  );
}

function Field({ f, item, set, tEnd, error }: { f: FieldSpec; item: Item; set: (k: string, v: unknown) => void; tEnd: number; error: string | undefined }): ReactElement {
  const value = (item as unknown as Record<string, unknown>)[f.key];
  if (f.type === "signal") return <SignalEditor spec={f} value={value as Signal | undefined} tEnd={tEnd} onChange={(s) => set(f.key, s)} serverError={error} />;
  if (f.type === "table") return <TableField spec={f} value={value as number[][] | undefined} onChange={(v) => set(f.key, v)} serverError={error} />;
  if (f.type === "numbers") return <NumbersField spec={f} value={value as number[] | undefined} onChange={(v) => set(f.key, v)} serverError={error} />;
  return <NumberField spec={f} value={value as number | undefined} onChange={(v) => set(f.key, v)} serverError={error} />;
}

function SchemeProperties({ scheme, diagnostics, onChange }: { scheme: Scheme; diagnostics: Diagnostic[]; onChange: Props["onChange"] }): ReactElement {
  const sim = scheme.simulation;
  const general = diagnostics.filter((d) => !/^(masses|devices|loads)\[/.test(d.path) && !d.device);
  return (
    <div className="panel-body" data-testid="properties">
      <h3>Scheme</h3>
      <TextField label="Name" value={scheme.name ?? ""} onChange={(v) => onChange({ ...scheme, name: v }, "scheme.name")} testId="f-scheme-name" />
      <label className="field"><span className="field-label">Description</span>
        <textarea rows={3} value={scheme.description ?? ""} onChange={(e) => onChange({ ...scheme, description: e.target.value || null }, "scheme.description")} />
      </label>
      <h4>Simulation</h4>
      {SIMULATION_FIELDS.map((f) => (
        <NumberField key={f.key} spec={f} value={(sim as Record<string, number | null | undefined>)[f.key]}
          serverError={general.filter((d) => d.path === `simulation.${f.key}`).map((d) => d.message).join("; ") || undefined}
          onChange={(v) => { const next = { ...sim } as Record<string, unknown>; if (v === undefined) delete next[f.key]; else next[f.key] = v; onChange({ ...scheme, simulation: next as Scheme["simulation"] }, `sim.${f.key}`); }} />
      ))}
      <p className="muted small">Select an item on the canvas to edit it. Drag items from the palette; connect a device's link to a mass by dragging from its handle.</p>
    </div>
  );
}
