// The SRM as in the paper's table (rows masses, columns devices grouped clutches / rigid / elastic)
// and the matrix a_ik of the internal-moment equations.
import { useEffect, useState, type ReactElement } from "react";
import { api, ApiError } from "../api/client";
import type { Scheme, SRMResponse } from "../api/types";

const GROUP_TITLE: Record<string, string> = { friction: "Clutches and brakes", rigid: "Rigid", elastic: "Elastic" };

export const fmtCell = (v: number): string => (v === 0 ? "" : Math.abs(v - Math.round(v)) < 1e-9 ? String(Math.round(v)) : String(+v.toPrecision(4)));

/** Column order of the table: groups in the paper's order, stable inside a group. */
export function groupColumns(srm: Pick<SRMResponse, "devices" | "groups">): { group: string; cols: number[] }[] {
  const order = ["friction", "rigid", "elastic"];
  const groups = [...new Set(srm.groups)].sort((a, b) => (order.indexOf(a) + 99) % 99 - (order.indexOf(b) + 99) % 99);
  return groups.map((g) => ({ group: g, cols: srm.devices.map((_, i) => i).filter((i) => srm.groups[i] === g) }));
}

export function SrmView({ scheme, valid }: { scheme: Scheme; valid: boolean }): ReactElement {
  const [srm, setSrm] = useState<SRMResponse | null>(null);
  const [error, setError] = useState<string | null>(null);
  useEffect(() => {
    if (!valid) { setError("The scheme has errors: fix them to see its SRM."); return; }
    let live = true;
    const t = setTimeout(() => {
      api.srm(scheme).then((r) => { if (live) { setSrm(r); setError(null); } }, (e: unknown) => { if (live) setError(e instanceof ApiError ? e.message : String(e)); });
    }, 250);
    return () => { live = false; clearTimeout(t); };
  }, [scheme, valid]);
  if (error) return <p className="muted" data-testid="srm-error">{error}</p>;
  if (!srm) return <p className="muted">Computing…</p>;
  const groups = groupColumns(srm);
  const cols = groups.flatMap((g) => g.cols);
  return (
    <div className="srm" data-testid="srm">
      <h4>Structure-distribution matrix A<sub>jk</sub></h4>
      <p className="muted small">Row j: mass; column k: device. A<sub>jk</sub> distributes the moment M<sub>k</sub> on the device's first link to mass j; the same coefficients give the constraint Σ<sub>j</sub> A<sub>jk</sub> ω̇<sub>j</sub> = 0 of a rigid device (METHOD §2).</p>
      <table className="matrix" data-testid="srm-table">
        <thead>
          <tr><th rowSpan={2}>mass</th>{groups.map((g) => <th key={g.group} colSpan={g.cols.length} className={`grp grp-${g.group}`}>{GROUP_TITLE[g.group] ?? g.group}</th>)}</tr>
          <tr>{cols.map((c) => <th key={c} className={`grp-${srm.groups[c]}`}>{srm.devices[c]}</th>)}</tr>
        </thead>
        <tbody>
          {srm.masses.map((m, j) => (
            <tr key={m}><th>{m}</th>{cols.map((c) => <td key={c}>{fmtCell(srm.A[j]?.[c] ?? 0)}</td>)}</tr>
          ))}
        </tbody>
      </table>
      {srm.a_devices.length > 0 && (
        <>
          <h4>a<sub>ik</sub> of the internal-moment equations (17) for the rigid devices</h4>
          <table className="matrix" data-testid="a-table">
            <thead><tr><th />{srm.a_devices.map((d) => <th key={d}>{d}</th>)}</tr></thead>
            <tbody>{srm.a_devices.map((d, i) => <tr key={d}><th>{d}</th>{srm.a_devices.map((_, k) => <td key={k}>{fmtCell(srm.a[i]?.[k] ?? 0)}</td>)}</tr>)}</tbody>
          </table>
        </>
      )}
    </div>
  );
}

export function GearView({ scheme, valid }: { scheme: Scheme; valid: boolean }): ReactElement {
  const masses = (scheme.masses ?? []).map((m) => m.id);
  const guess = gearEnds(scheme);
  const [chosenInput, setInput] = useState(guess.input);
  const [chosenOutput, setOutput] = useState(guess.output);
  // a choice that names no mass of this scheme (another scheme was opened, a mass was deleted or
  // renamed) falls back to the guess for this scheme
  const input = masses.includes(chosenInput) ? chosenInput : guess.input;
  const output = masses.includes(chosenOutput) ? chosenOutput : guess.output;
  const [result, setResult] = useState<Record<string, unknown> | null>(null);
  const [msg, setMsg] = useState<string | null>(null);
  const compute = () => {
    setMsg("Computing…");
    api.gears(scheme, input, output).then((r) => { setResult(r as Record<string, unknown>); setMsg(null); }, (e: unknown) => {
      setResult(null);
      setMsg(e instanceof ApiError && e.status === 501 ? "The gear table is not available on this server yet." : e instanceof Error ? e.message : String(e));
    });
  };
  // the table is the `rows` list (or the first list of objects) of the answer
  const rows = result ? ((Array.isArray(result.rows) ? result.rows : Object.values(result).find((v) => Array.isArray(v) && typeof v[0] === "object")) as Record<string, unknown>[] | undefined) ?? [] : [];
  const facts = result ? Object.entries(result).filter(([, v]) => !Array.isArray(v) || typeof v[0] !== "object") : [];
  const keys = rows.length ? Object.keys(rows[0]!) : [];
  return (
    <div className="gears" data-testid="gears">
      <div className="row">
        <label>Input <select data-testid="gear-input" value={input} onChange={(e) => setInput(e.target.value)}>{masses.map((m) => <option key={m}>{m}</option>)}</select></label>
        <label>Output <select data-testid="gear-output" value={output} onChange={(e) => setOutput(e.target.value)}>{masses.map((m) => <option key={m}>{m}</option>)}</select></label>
        <button onClick={compute} disabled={!valid || !input || !output}>Gear table</button>
      </div>
      {msg && <p className="muted" data-testid="gears-message">{msg}</p>}
      {facts.length > 0 && <p className="muted small" data-testid="gear-facts">{facts.map(([k, v]) => `${k}: ${fmtValue(v)}`).join(" · ")}</p>}
      {rows.length > 0 && (
        <table className="matrix" data-testid="gear-table">
          <thead><tr>{keys.map((k) => <th key={k}>{k}</th>)}</tr></thead>
          <tbody>{rows.map((r, i) => <tr key={i}>{keys.map((k) => <td key={k}>{fmtValue(r[k])}</td>)}</tr>)}</tbody>
        </table>
      )}
    </div>
  );
}

/** A first guess of a gearbox's input and output: link 1 of the first differential and the carrier
 * of the last one (the MZKT-7922 box: J4 and J9); else the first and last masses. */
export function gearEnds(scheme: Scheme): { input: string; output: string } {
  const masses = (scheme.masses ?? []).map((m) => m.id);
  const diffs = (scheme.devices ?? []).filter((d) => d.kind === "differential" && d.links.every((l) => masses.includes(l)));
  if (diffs.length) return { input: diffs[0]!.links[0]!, output: diffs[diffs.length - 1]!.links[2]! };
  return { input: masses[0] ?? "", output: masses[masses.length - 1] ?? "" };
}

function fmtValue(v: unknown): string {
  if (typeof v === "number") return String(+v.toPrecision(4));
  if (Array.isArray(v)) return v.join(" + ");
  if (v === null || v === undefined) return "—";
  return String(v);
}
