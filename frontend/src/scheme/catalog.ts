// What the editor knows about each kind of device and load of `vsdyn.scheme/1`
// (SCHEME-FORMAT.md): link names, parameter fields with units, bounds and defaults.
import type { Device, DeviceKind, Load, LoadKind, Mass, Scheme } from "../api/types";

export type FieldType = "number" | "signal" | "numbers";

export interface FieldSpec {
  key: string;
  label: string;
  unit?: string;
  type: FieldType;
  required?: boolean;
  /** inclusive lower bound */
  min?: number;
  /** exclusive lower bound */
  gt?: number;
  default?: number;
  help: string;
}

export type Group = "friction" | "rigid" | "elastic" | "other";

export interface KindSpec {
  title: string;
  links: string[];
  group: Group;
  fields: FieldSpec[];
  help: string;
}

const friction: FieldSpec[] = [
  { key: "capacity", label: "Capacity", unit: "N·m", type: "number", required: true, min: 0, help: "Kinetic friction moment at engagement 1" },
  { key: "engagement", label: "Engagement", type: "signal", default: 1, help: "Engagement 0…1 over time (below 0 means 0)" },
  { key: "static_factor", label: "Static factor", type: "number", min: 1, default: 1, help: "Static / kinetic capacity (≥ 1)" },
  { key: "friction_area", label: "Friction area", unit: "m²", type: "number", gt: 0, help: "Optional: enables specific friction power and work" },
];

export const DEVICE_KINDS: Record<DeviceKind, KindSpec> = {
  shaft: { title: "Rigid shaft", links: ["a", "b"], group: "rigid", fields: [], help: "ω_a = ω_b" },
  gear: {
    title: "Gear pair", links: ["a", "b"], group: "rigid",
    fields: [{ key: "ratio", label: "Ratio u", type: "number", required: true, help: "ω_a = u·ω_b" }],
    help: "ω_a = u·ω_b",
  },
  differential: {
    title: "Differential", links: ["1", "2", "carrier"], group: "rigid",
    fields: [{ key: "ratio", label: "Internal ratio u", type: "number", required: true, help: "ω₁ − u·ω₂ − (1−u)·ω₃ = 0" }],
    help: "Planetary set; link 3 is the carrier",
  },
  clutch: { title: "Friction clutch", links: ["a", "b"], group: "friction", fields: friction, help: "Locks or slips between two masses" },
  brake: { title: "Friction brake", links: ["a"], group: "friction", fields: friction, help: "Clutch to the ground" },
  one_way_clutch: { title: "One-way clutch", links: ["a", "b"], group: "friction", fields: [], help: "a may overrun b; locks when ω_a would fall below ω_b" },
  spring_damper: {
    title: "Elastic shaft", links: ["a", "b"], group: "elastic",
    fields: [
      { key: "stiffness", label: "Stiffness c", unit: "N·m/rad", type: "number", required: true, gt: 0, help: "Torsional stiffness" },
      { key: "damping", label: "Damping d", unit: "N·m·s/rad", type: "number", min: 0, default: 0, help: "Viscous damping in parallel" },
      { key: "ratio", label: "Ratio u", type: "number", default: 1, help: "Relative speed ω_a − u·ω_b" },
      { key: "torque0", label: "Initial moment", unit: "N·m", type: "number", default: 0, help: "Initial elastic moment" },
    ],
    help: "Spring and dashpot",
  },
  damper: {
    title: "Damper to ground", links: ["a"], group: "other",
    fields: [{ key: "damping", label: "Damping d", unit: "N·m·s/rad", type: "number", required: true, min: 0, help: "Moment −d·ω_a" }],
    help: "Free damper on a mass",
  },
  torque_converter: {
    title: "Torque converter", links: ["pump", "turbine"], group: "other",
    fields: [
      { key: "speed_ratio", label: "Speed ratio i", type: "numbers", required: true, help: "i = ω_turbine/ω_pump, increasing" },
      { key: "pump_coefficient", label: "Pump coefficient λ", unit: "N·m·s²", type: "numbers", required: true, help: "Pump load λ(i)·ω_p·|ω_p|" },
      { key: "torque_ratio", label: "Torque ratio K", type: "numbers", required: true, help: "Turbine moment / pump moment" },
    ],
    help: "Pump and turbine; the stator reacts on the ground",
  },
};

export const LOAD_KINDS: Record<LoadKind, KindSpec> = {
  torque: {
    title: "External moment", links: ["mass"], group: "other",
    fields: [{ key: "torque", label: "Moment M_B", unit: "N·m", type: "signal", required: true, help: "External moment on the mass over time" }],
    help: "Engine or road moment as a signal",
  },
  speed_curve: {
    title: "Speed curve", links: ["mass"], group: "other",
    fields: [
      { key: "speed", label: "Speeds", unit: "rad/s", type: "numbers", required: true, help: "Increasing speeds" },
      { key: "torque", label: "Moments", unit: "N·m", type: "numbers", required: true, help: "Moment at each speed" },
      { key: "scale", label: "Scale", type: "signal", default: 1, help: "Scale over time (throttle)" },
    ],
    help: "Moment as a function of speed: engine full-load curve, fan, air drag",
  },
};

export const MASS_FIELDS: FieldSpec[] = [
  { key: "inertia", label: "Inertia J", unit: "kg·m²", type: "number", required: true, gt: 0, help: "Moment of inertia" },
  { key: "omega0", label: "Initial speed ω₀", unit: "rad/s", type: "number", default: 0, help: "Initial angular speed" },
];

export const SIMULATION_FIELDS: FieldSpec[] = [
  { key: "t_end", label: "End time", unit: "s", type: "number", required: true, gt: 0, help: "Simulated time" },
  { key: "output_interval", label: "Output interval", unit: "s", type: "number", gt: 0, help: "Output grid step (default t_end/1000)" },
  { key: "rtol", label: "rtol", type: "number", gt: 0, help: "Relative tolerance (default 1e-6)" },
  { key: "atol", label: "atol", type: "number", gt: 0, help: "Absolute tolerance (default 1e-6)" },
  { key: "max_step", label: "Max step", unit: "s", type: "number", gt: 0, help: "Largest step" },
];

export const ID_RE = /^[A-Za-z_][A-Za-z0-9_]*$/;

/** Check one numeric field against its bounds; returns the message or null. */
export function checkNumber(spec: FieldSpec, value: unknown): string | null {
  if (value === undefined || value === null || value === "") return spec.required ? "required" : null;
  if (typeof value !== "number" || !Number.isFinite(value)) return "not a number";
  if (spec.gt !== undefined && !(value > spec.gt)) return `must be > ${spec.gt}`;
  if (spec.min !== undefined && value < spec.min) return `must be ≥ ${spec.min}`;
  return null;
}

/** A new id with the given prefix, unique in the scheme. */
export function freshId(scheme: Scheme, prefix: string): string {
  const used = allIds(scheme);
  for (let i = 1; ; i++) {
    const id = `${prefix}${i}`;
    if (!used.has(id)) return id;
  }
}

export function allIds(scheme: Scheme): Set<string> {
  const ids = new Set<string>();
  for (const m of scheme.masses ?? []) ids.add(m.id);
  for (const d of scheme.devices ?? []) ids.add(d.id);
  for (const l of scheme.loads ?? []) ids.add(l.id);
  return ids;
}

const DEVICE_PREFIX: Record<DeviceKind, string> = {
  shaft: "S", gear: "P", differential: "D", clutch: "F", brake: "F", one_way_clutch: "O",
  spring_damper: "E", damper: "K", torque_converter: "TC",
};

export function newMass(scheme: Scheme, x = 0, y = 0): Mass {
  return { id: freshId(scheme, "J"), inertia: 1, omega0: 0, x, y };
}

/** A device of the given kind with the defaults a user can run straight away. */
export function newDevice(scheme: Scheme, kind: DeviceKind, x = 0, y = 0): Device {
  const id = freshId(scheme, DEVICE_PREFIX[kind]);
  const links = DEVICE_KINDS[kind].links.map(() => "");
  const base = { id, links, x, y };
  switch (kind) {
    case "shaft": return { ...base, kind };
    case "gear": return { ...base, kind, ratio: 2 };
    case "differential": return { ...base, kind, ratio: -2 };
    case "clutch": return { ...base, kind, capacity: 100, engagement: 1, static_factor: 1 };
    case "brake": return { ...base, kind, capacity: 100, engagement: 1, static_factor: 1 };
    case "one_way_clutch": return { ...base, kind };
    case "spring_damper": return { ...base, kind, stiffness: 1000, damping: 1 };
    case "damper": return { ...base, kind, damping: 0.1 };
    case "torque_converter":
      return { ...base, kind, speed_ratio: [0, 0.5, 0.85, 1], pump_coefficient: [0.003, 0.003, 0.0025, 0], torque_ratio: [2.2, 1.6, 1, 1] };
  }
}

export function newLoad(scheme: Scheme, kind: LoadKind, x = 0, y = 0): Load {
  const id = freshId(scheme, kind === "torque" ? "T" : "C");
  if (kind === "torque") return { id, kind, mass: "", torque: 10, x, y };
  return { id, kind, mass: "", speed: [0, 100, 200], torque: [100, 120, 0], scale: 1, x, y };
}

export function emptyScheme(): Scheme {
  return {
    format: "vsdyn.scheme/1",
    name: "Untitled",
    masses: [],
    devices: [],
    loads: [],
    simulation: { t_end: 1, output_interval: 0.001 },
  };
}
