// Custom nodes of the canvas: masses (upright bars), devices and loads (symbols) with link handles.
import { Handle, Position, useStore, type Node, type NodeProps } from "@xyflow/react";
import type { CSSProperties, ReactElement } from "react";
import { DEVICE_KINDS } from "../scheme/catalog";
import { describeSignal } from "../signals/signal";
import type { DeviceData, LoadData, MassData } from "./graph";
import { linkHandle, LOAD_HANDLE, massHeight } from "./graph";
import { DeviceSymbol, LoadSymbol, MassSymbol } from "./symbols";

export type MassNode = Node<MassData, "mass">;
export type DeviceNode = Node<DeviceData, "device">;
export type LoadNode = Node<LoadData, "load">;

/** A red badge on the item; its messages show when the item is selected or hovered (so that they
 * do not cover the neighbours), and always in the Problems tab. */
function Errors({ errors, x }: { errors: string[] | undefined; x: number }): ReactElement | null {
  if (!errors?.length) return null;
  return <ErrorBox errors={errors} x={x} />;
}

/** The messages open to the right of the item, or to its left near the canvas's right edge. */
function ErrorBox({ errors, x }: { errors: string[]; x: number }): ReactElement {
  const left = useStore((s) => x * s.transform[2] + s.transform[0] > s.width - 280);
  return (
    <>
      <span className="node-badge" aria-hidden="true" title={errors.join("\n")}>!{errors.length > 1 ? errors.length : ""}</span>
      <div className={`node-errors${left ? " to-left" : ""}`} role="alert" data-testid="node-error">
        {errors.map((e, i) => <div key={i}>{e}</div>)}
      </div>
    </>
  );
}

const fmt = (v: number | null | undefined): string =>
  v === null || v === undefined ? "" : Math.abs(v) >= 1e4 || (Math.abs(v) < 1e-2 && v !== 0) ? v.toExponential(2) : String(+v.toPrecision(4));

export function MassNodeView({ data, selected, positionAbsoluteX }: NodeProps<MassNode>): ReactElement {
  const m = data.item;
  const h = massHeight(m.inertia);
  return (
    <div className={`vs-node vs-mass${selected ? " selected" : ""}${data.errors?.length ? " has-error" : ""}`} data-testid={`node-${m.id}`} data-kind="mass">
      <div className="node-title">{m.label || m.id}</div>
      <div className="mass-bar" style={{ height: h + 4 }}>
        <MassSymbol height={h} />
        <Handle type="target" id="L" position={Position.Left} className="mass-handle" style={{ top: "50%" }} />
        <Handle type="target" id="R" position={Position.Right} className="mass-handle" style={{ top: "50%" }} />
        <Handle type="target" id="B" position={Position.Bottom} className="mass-handle" />
      </div>
      <div className="node-sub" title="moment of inertia">{fmt(m.inertia)} kg·m²</div>
      <Errors errors={data.errors} x={positionAbsoluteX} />
    </div>
  );
}

/** Where each link handle of a device sits, and its label. */
function handleLayout(n: number, kind: string): { pos: Position; style: CSSProperties }[] {
  if (n === 1) return [{ pos: Position.Left, style: { top: kind === "brake" || kind === "bearing_friction" ? 28 : kind === "road_load" ? 18 : 22 } }];
  if (n === 3) return [
    { pos: Position.Left, style: { top: 30 } },
    { pos: Position.Right, style: { top: 30 } },
    { pos: Position.Bottom, style: { left: "62%" } },
  ];
  return [{ pos: Position.Left, style: { top: 30 } }, { pos: Position.Right, style: { top: 30 } }];
}

function deviceParams(d: DeviceData["item"]): string {
  switch (d.kind) {
    case "gear": case "differential": return `u = ${fmt(d.ratio)}`;
    case "lossy_gear": case "lossy_differential": return `u = ${fmt(d.ratio)}, η ${fmt(d.eta_mf1)}/${fmt(d.eta_mf2)}`;
    case "clutch": case "brake": return d.capacity != null ? `${fmt(d.capacity)} N·m` : `fn ${fmt(d.fn_max)} N`;
    case "road_load": return `${fmt(d.vehicle_mass)} kg`;
    case "wheel_contact": return `N ${fmt(d.normal_load)} N`;
    case "bearing_friction": return `τ(0) ${fmt(d.tau_pos[0]?.[1])} N·m`;
    case "spring_damper": return `c ${fmt(d.stiffness)}`;
    case "elasto_backlash": return `c ${fmt(d.c)}, b ${fmt(d.b)}`;
    case "damper": return `d ${fmt(d.damping)}`;
    case "eddy_current_brake": return `${fmt(d.tau_nominal)} N·m at ${fmt(d.w_nominal)} rad/s`;
    default: return "";
  }
}

export function DeviceNodeView({ data, selected, positionAbsoluteX }: NodeProps<DeviceNode>): ReactElement {
  const d = data.item;
  const spec = DEVICE_KINDS[d.kind];
  const hs = handleLayout(spec.links.length, d.kind);
  return (
    <div className={`vs-node vs-device${selected ? " selected" : ""}${data.errors?.length ? " has-error" : ""}`} data-testid={`node-${d.id}`} data-kind={d.kind} title={spec.title}>
      <div className="node-title">{d.label || d.id}</div>
      <div className="device-symbol">
        <DeviceSymbol kind={d.kind} />
        {spec.links.map((name, i) => (
          <Handle key={i} type="source" id={linkHandle(i)} position={hs[i]!.pos} style={hs[i]!.style} className={`link-handle${d.links[i] ? "" : " open"}`} data-testid={`handle-${d.id}-${i}`} title={`link ${name}`}>
            <span className={`handle-label hl-${hs[i]!.pos}`}>{name}</span>
          </Handle>
        ))}
      </div>
      <div className="node-sub">{deviceParams(d)}</div>
      <Errors errors={data.errors} x={positionAbsoluteX} />
    </div>
  );
}

export function LoadNodeView({ data, selected, positionAbsoluteX }: NodeProps<LoadNode>): ReactElement {
  const l = data.item;
  return (
    <div className={`vs-node vs-load${selected ? " selected" : ""}${data.errors?.length ? " has-error" : ""}`} data-testid={`node-${l.id}`} data-kind={l.kind}>
      <Handle type="source" id={LOAD_HANDLE} position={Position.Top} className={`link-handle${l.mass ? "" : " open"}`} data-testid={`handle-${l.id}-0`} />
      <LoadSymbol kind={l.kind} size={54} />
      <div className="node-title">{l.label || l.id}</div>
      <div className="node-sub">{l.kind === "torque" ? `${describeSignal(l.torque)} N·m` : "M(ω)"}</div>
      <Errors errors={data.errors} x={positionAbsoluteX} />
    </div>
  );
}

export const nodeTypes = { mass: MassNodeView, device: DeviceNodeView, load: LoadNodeView };
