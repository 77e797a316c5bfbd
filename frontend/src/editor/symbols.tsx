// SVG symbols of dynamic schemes, as a vehicle engineer draws them. Each is 72 × 48 units.
import type { ReactElement } from "react";
import type { DeviceKind, LoadKind } from "../api/types";

const S = { stroke: "currentColor", strokeWidth: 2, fill: "none" } as const;

function Ground({ x, y, w }: { x: number; y: number; w: number }): ReactElement {
  const hatch = [];
  for (let i = 0; i <= w; i += 6) hatch.push(<line key={i} x1={x + i} y1={y} x2={x + i - 6} y2={y + 6} {...S} strokeWidth={1} />);
  return <g><line x1={x} y1={y} x2={x + w} y2={y} {...S} />{hatch}</g>;
}

function GearPair(): ReactElement {
  return (
    <g>
      <line x1={2} y1={14} x2={22} y2={14} {...S} />
      <circle cx={30} cy={14} r={9} {...S} />
      <circle cx={44} cy={31} r={13} {...S} />
      <line x1={57} y1={31} x2={70} y2={31} {...S} />
    </g>
  );
}

function Planetary(): ReactElement {
  return (
    <g>
      <line x1={2} y1={24} x2={24} y2={24} {...S} />
      <circle cx={36} cy={24} r={7} {...S} />
      <circle cx={36} cy={24} r={18} {...S} />
      <circle cx={36} cy={10.5} r={5} {...S} />
      <circle cx={36} cy={37.5} r={5} {...S} />
      <line x1={54} y1={24} x2={70} y2={24} {...S} />
      <path d="M36 10 L46 10 L46 46" {...S} strokeWidth={1.5} />
    </g>
  );
}

const Eta = (): ReactElement => <text x={4} y={44} fontSize={10} fill="currentColor">η</text>;

const symbols: Record<DeviceKind, () => ReactElement> = {
  shaft: () => <g><line x1={2} y1={24} x2={70} y2={24} {...S} strokeWidth={4} /></g>,
  gear: () => (
    <g>
      <GearPair />
      <line x1={30} y1={5} x2={30} y2={23} {...S} strokeWidth={1} />
      <line x1={44} y1={18} x2={44} y2={44} {...S} strokeWidth={1} />
    </g>
  ),
  differential: () => <Planetary />,
  // the lossy kinds: the same wheels, marked η (and the gear's support, the ground)
  lossy_gear: () => (
    <g>
      <GearPair />
      <path d="M34 20 L38 24 L34 28" {...S} strokeWidth={1} />
      <Eta />
      <Ground x={22} y={46} w={18} />
    </g>
  ),
  lossy_differential: () => <g><Planetary /><Eta /></g>,
  clutch: () => (
    <g>
      <line x1={2} y1={24} x2={30} y2={24} {...S} />
      <line x1={30} y1={6} x2={30} y2={42} {...S} strokeWidth={5} />
      <line x1={42} y1={6} x2={42} y2={42} {...S} strokeWidth={5} />
      <line x1={42} y1={24} x2={70} y2={24} {...S} />
    </g>
  ),
  brake: () => (
    <g>
      <line x1={2} y1={20} x2={30} y2={20} {...S} />
      <line x1={30} y1={4} x2={30} y2={34} {...S} strokeWidth={5} />
      <line x1={42} y1={4} x2={42} y2={34} {...S} strokeWidth={5} />
      <line x1={42} y1={20} x2={52} y2={20} {...S} />
      <line x1={52} y1={20} x2={52} y2={40} {...S} />
      <Ground x={36} y={40} w={32} />
    </g>
  ),
  one_way_clutch: () => (
    <g>
      <line x1={2} y1={24} x2={24} y2={24} {...S} />
      <circle cx={36} cy={24} r={14} {...S} />
      <path d="M28 30 L36 16 L44 30 Z" {...S} strokeWidth={1.5} />
      <line x1={50} y1={24} x2={70} y2={24} {...S} />
    </g>
  ),
  bearing_friction: () => (
    <g>
      <line x1={2} y1={20} x2={22} y2={20} {...S} />
      <circle cx={34} cy={20} r={12} {...S} />
      <circle cx={34} cy={20} r={5} {...S} />
      <circle cx={34} cy={11.5} r={2} {...S} strokeWidth={1} />
      <circle cx={34} cy={28.5} r={2} {...S} strokeWidth={1} />
      <circle cx={25.5} cy={20} r={2} {...S} strokeWidth={1} />
      <circle cx={42.5} cy={20} r={2} {...S} strokeWidth={1} />
      <line x1={34} y1={32} x2={34} y2={40} {...S} />
      <Ground x={20} y={40} w={30} />
    </g>
  ),
  spring_damper: () => (
    <g>
      <line x1={2} y1={24} x2={12} y2={24} {...S} />
      <line x1={12} y1={10} x2={12} y2={38} {...S} />
      <line x1={60} y1={10} x2={60} y2={38} {...S} />
      <line x1={60} y1={24} x2={70} y2={24} {...S} />
      <path d="M12 10 L20 10 L24 4 L30 16 L36 4 L42 16 L48 4 L52 10 L60 10" {...S} strokeWidth={1.5} />
      <line x1={12} y1={38} x2={30} y2={38} {...S} strokeWidth={1.5} />
      <path d="M40 31 L30 31 L30 45 L40 45" {...S} strokeWidth={1.5} />
      <line x1={36} y1={33} x2={36} y2={43} {...S} strokeWidth={2.5} />
      <line x1={36} y1={38} x2={60} y2={38} {...S} strokeWidth={1.5} />
    </g>
  ),
  wheel_contact: () => (
    <g>
      <line x1={2} y1={16} x2={20} y2={16} {...S} />
      <circle cx={32} cy={16} r={12} {...S} />
      <circle cx={32} cy={16} r={3} {...S} />
      <line x1={10} y1={30} x2={62} y2={30} {...S} />
      <path d="M24 30 L40 30" {...S} strokeWidth={3} />
      <line x1={52} y1={16} x2={70} y2={16} {...S} />
      <path d="M46 8 L56 8 M52 4 L56 8 L52 12" {...S} strokeWidth={1} />
    </g>
  ),
  road_load: () => (
    <g>
      <line x1={2} y1={18} x2={22} y2={18} {...S} />
      <circle cx={36} cy={18} r={14} {...S} />
      <circle cx={36} cy={18} r={3} {...S} />
      <path d="M14 40 L62 32" {...S} />
      <path d="M18 39 L14 44 M28 37 L24 42 M38 36 L34 41 M48 34 L44 39 M58 33 L54 38" {...S} strokeWidth={1} />
    </g>
  ),
  elasto_backlash: () => (
    <g>
      <line x1={2} y1={24} x2={10} y2={24} {...S} />
      <path d="M10 24 L14 16 L20 32 L26 16 L30 24 L34 24" {...S} strokeWidth={1.5} />
      <path d="M44 14 L34 14 L34 34 L44 34" {...S} strokeWidth={1.5} />
      <line x1={52} y1={18} x2={52} y2={30} {...S} strokeWidth={3} />
      <line x1={52} y1={24} x2={70} y2={24} {...S} />
    </g>
  ),
  damper: () => (
    <g>
      <line x1={2} y1={16} x2={30} y2={16} {...S} />
      <path d="M42 8 L26 8 L26 24 L42 24" {...S} strokeWidth={1.5} />
      <line x1={34} y1={10} x2={34} y2={22} {...S} strokeWidth={2.5} />
      <line x1={34} y1={16} x2={56} y2={16} {...S} strokeWidth={1.5} />
      <line x1={56} y1={16} x2={56} y2={38} {...S} />
      <Ground x={40} y={38} w={30} />
    </g>
  ),
  eddy_current_brake: () => (
    <g>
      <line x1={2} y1={16} x2={22} y2={16} {...S} />
      <line x1={22} y1={2} x2={22} y2={30} {...S} strokeWidth={4} />
      <path d="M30 6 C 36 2, 42 10, 36 16 C 30 22, 36 30, 42 26" {...S} strokeWidth={1.5} />
      <path d="M44 6 C 50 2, 56 10, 50 16 C 44 22, 50 30, 56 26" {...S} strokeWidth={1.5} />
      <line x1={22} y1={30} x2={22} y2={38} {...S} />
      <Ground x={8} y={38} w={30} />
    </g>
  ),
  torque_converter: () => (
    <g>
      <line x1={2} y1={24} x2={20} y2={24} {...S} />
      <path d="M32 4 A 14 20 0 0 0 32 44" {...S} strokeWidth={2.5} />
      <path d="M40 4 A 14 20 0 0 1 40 44" {...S} strokeWidth={2.5} />
      <line x1={20} y1={24} x2={32} y2={24} {...S} />
      <line x1={40} y1={24} x2={70} y2={24} {...S} />
      <text x={22} y={16} fontSize={8} fill="currentColor">P</text>
      <text x={45} y={16} fontSize={8} fill="currentColor">T</text>
    </g>
  ),
};

const loadSymbols: Record<LoadKind, () => ReactElement> = {
  torque: () => (
    <g>
      <path d="M20 34 A 16 16 0 1 1 52 34" {...S} />
      <path d="M52 34 L56 26 M52 34 L45 30" {...S} />
      <text x={28} y={30} fontSize={11} fill="currentColor" fontStyle="italic">M</text>
    </g>
  ),
  speed_curve: () => (
    <g>
      <line x1={14} y1={42} x2={14} y2={6} {...S} strokeWidth={1} />
      <line x1={14} y1={42} x2={62} y2={42} {...S} strokeWidth={1} />
      <path d="M14 30 C 26 10, 40 8, 60 26" {...S} />
      <text x={44} y={40} fontSize={8} fill="currentColor">ω</text>
    </g>
  ),
};

export function DeviceSymbol({ kind, size = 72 }: { kind: DeviceKind; size?: number }): ReactElement {
  const Sym = symbols[kind];
  return <svg width={size} height={(size * 48) / 72} viewBox="0 0 72 48" aria-hidden="true"><Sym /></svg>;
}

export function LoadSymbol({ kind, size = 72 }: { kind: LoadKind; size?: number }): ReactElement {
  const Sym = loadSymbols[kind];
  return <svg width={size} height={(size * 48) / 72} viewBox="0 0 72 48" aria-hidden="true"><Sym /></svg>;
}

export function MassSymbol({ height = 40, width = 16 }: { height?: number; width?: number }): ReactElement {
  return (
    <svg width={width + 4} height={height + 4} viewBox={`0 0 ${width + 4} ${height + 4}`} aria-hidden="true">
      <rect x={2} y={2} width={width} height={height} rx={2} fill="#dbe4f0" stroke="currentColor" strokeWidth={2} />
    </svg>
  );
}
