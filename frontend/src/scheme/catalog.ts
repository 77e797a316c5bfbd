// What the editor knows about each kind of device and load of `vsdyn.scheme/1`
// (SCHEME-FORMAT.md): link names, groups and the editor's labels of the parameter fields. Units, help,
// bounds and defaults are not typed here: they are read from the JSON Schema (schemaFields.ts).
import { components } from "../api/openapi.json";
import type { Device, DeviceKind, Load, LoadKind, Mass, Scheme } from "../api/types";
import { modelFacts, modelOfKind, type SchemaNode } from "./schemaFields";

/** "table": rows [x, value] (a friction coefficient over slip speed, over temperature) */
export type FieldType = "number" | "signal" | "numbers" | "table" | "trigger";

/** A parameter field as the editor shows it. `label` and `type` are the editor's; unit, help,
 * bounds, default and required come from the scheme's JSON Schema (schemaFields.ts). */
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
  /** inclusive upper bound */
  max?: number;
  /** exclusive upper bound */
  lt?: number;
  default?: number;
  /** numbers per row of a "table" (default 2) */
  columns?: number;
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

type UiField = Pick<FieldSpec, "key" | "label" | "type" | "columns">;
const SCHEMAS = (components as unknown as { schemas: Record<string, SchemaNode> }).schemas;
/** A model by name; pydantic may split one into `Name-Input` / `Name-Output`. */
const model = (name: string): SchemaNode | undefined => SCHEMAS[name] ?? SCHEMAS[`${name}-Input`];

/** The editor's fields of a model, each completed with the model's facts from the JSON Schema. */
export function fieldsFrom(model: SchemaNode | undefined, ui: UiField[]): FieldSpec[] {
  const facts = modelFacts(model);
  return ui.map((u) => {
    const f = facts.get(u.key);
    const spec: FieldSpec = { ...u, help: f?.help ?? "" };
    if (!f) return spec;
    if (f.unit) spec.unit = f.unit;
    if (f.required) spec.required = true;
    if (f.min !== undefined) spec.min = f.min;
    if (f.gt !== undefined) spec.gt = f.gt;
    if (f.max !== undefined) spec.max = f.max;
    if (f.lt !== undefined) spec.lt = f.lt;
    if (f.default !== undefined) spec.default = f.default;
    return spec;
  });
}

const kindFields = (kind: string, ui: UiField[]) => fieldsFrom(modelOfKind(SCHEMAS, kind), ui);

// the heat model of a device that turns work into heat (clutch plates, a brake disc)
const HEAT_UI: UiField[] = [
  { key: "heat_capacity", label: "Heat capacity", type: "number" },
  { key: "thermal_conductance", label: "Conductance to ambient", type: "number" },
  { key: "ambient_temperature", label: "Ambient temperature", type: "number" },
  { key: "temperature0", label: "Initial temperature", type: "number" },
];

const FRICTION_UI: UiField[] = [
  { key: "capacity", label: "Capacity", type: "number" },
  { key: "engagement", label: "Engagement", type: "signal" },
  { key: "static_factor", label: "Static factor", type: "number" },
  { key: "friction_area", label: "Friction area", type: "number" },
  // the MSL form of the friction law (instead of capacity)
  { key: "fn_max", label: "Normal force fn_max", type: "number" },
  { key: "cgeo", label: "Geometry cgeo", type: "number" },
  { key: "mu_pos", label: "μ over slip |Δω|", type: "table" },
  { key: "peak", label: "Peak (static μ₀/μ(0))", type: "number" },
  ...HEAT_UI,
  { key: "mu_temperature", label: "μ factor over T", type: "table" },
  // a shift schedule: the engagement profile starts when a condition holds
  { key: "trigger", label: "Start on", type: "trigger" },
];

const LOSSY_UI: UiField[] = [
  { key: "ratio", label: "Ratio u", type: "number" },
  { key: "eta_mf1", label: "Efficiency, a drives", type: "number" },
  { key: "eta_mf2", label: "Efficiency, b drives", type: "number" },
  { key: "tau_bf1", label: "Bearing friction, a drives", type: "number" },
  { key: "tau_bf2", label: "Bearing friction, b drives", type: "number" },
  { key: "loss_table", label: "Loss table |ω| η₁ η₂ τ_bf1 τ_bf2", type: "table", columns: 5 },
];

export const DEVICE_KINDS: Record<DeviceKind, KindSpec> = {
  shaft: { title: "Rigid shaft", links: ["a", "b"], group: "rigid", fields: [], help: "ω_a = ω_b" },
  gear: {
    title: "Gear pair", links: ["a", "b"], group: "rigid",
    fields: kindFields("gear", [{ key: "ratio", label: "Ratio u", type: "number" }]),
    help: "ω_a = u·ω_b",
  },
  differential: {
    title: "Differential", links: ["1", "2", "carrier"], group: "rigid",
    fields: kindFields("differential", [{ key: "ratio", label: "Internal ratio u", type: "number" }]),
    help: "Planetary set; link 3 is the carrier",
  },
  lossy_gear: {
    title: "Lossy gear", links: ["a", "b"], group: "rigid",
    fields: kindFields("lossy_gear", LOSSY_UI),
    help: "ω_a = u·ω_b with mesh efficiency and bearing friction (MSL LossyGear); sticks at rest",
  },
  lossy_differential: {
    title: "Lossy planetary set", links: ["1", "2", "carrier"], group: "rigid",
    fields: kindFields("lossy_differential", LOSSY_UI),
    help: "Planetary set whose mesh loses in the carrier's frame (MSL LossyGear on the carrier); link 3 is the carrier",
  },
  clutch: { title: "Friction clutch", links: ["a", "b"], group: "friction", fields: kindFields("clutch", FRICTION_UI), help: "Locks or slips between two masses" },
  brake: { title: "Friction brake", links: ["a"], group: "friction", fields: kindFields("brake", FRICTION_UI), help: "Clutch to the ground" },
  one_way_clutch: { title: "One-way clutch", links: ["a", "b"], group: "friction", fields: [], help: "a may overrun b; locks when ω_a would fall below ω_b" },
  bearing_friction: {
    title: "Bearing friction", links: ["a"], group: "friction",
    fields: kindFields("bearing_friction", [
      { key: "tau_pos", label: "τ over speed |ω|", type: "table" },
      { key: "peak", label: "Peak (static / τ(0))", type: "number" },
    ]),
    help: "Friction moment τ(|ω|) to the ground; sticks at rest up to peak·τ(0)",
  },
  spring_damper: {
    title: "Elastic shaft", links: ["a", "b"], group: "elastic",
    fields: kindFields("spring_damper", [
      { key: "stiffness", label: "Stiffness c", type: "number" },
      { key: "damping", label: "Damping d", type: "number" },
      { key: "ratio", label: "Ratio u", type: "number" },
      { key: "torque0", label: "Initial moment", type: "number" },
    ]),
    help: "Spring and dashpot",
  },
  wheel_contact: {
    title: "Wheel–road contact", links: ["wheel", "vehicle"], group: "friction",
    fields: kindFields("wheel_contact", [
      { key: "normal_load", label: "Normal load N", type: "number" },
      { key: "wheel_radius", label: "Wheel radius r", type: "number" },
      { key: "mu_slip", label: "μ over slip ratio", type: "table" },
      { key: "peak", label: "Peak (static / μ(0))", type: "number" },
      { key: "reference_speed", label: "Reference speed", type: "number" },
    ]),
    help: "Tyre friction μ(slip ratio)·N·r between a wheel and the vehicle (J = m r²); holds up to peak·μ(0)·N·r",
  },
  road_load: {
    title: "Road loads", links: ["a"], group: "friction",
    fields: kindFields("road_load", [
      { key: "vehicle_mass", label: "Vehicle mass m", type: "number" },
      { key: "wheel_radius", label: "Wheel radius r", type: "number" },
      { key: "rolling_resistance", label: "Rolling resistance f", type: "number" },
      { key: "grade", label: "Grade angle", type: "number" },
      { key: "cd_a", label: "Drag area c_d·A", type: "number" },
      { key: "air_density", label: "Air density ρ", type: "number" },
    ]),
    help: "Rolling resistance (holds at rest), grade and air drag of a vehicle, at its wheel mass (J = m r²)",
  },
  elasto_backlash: {
    title: "Elastic shaft with backlash", links: ["a", "b"], group: "elastic",
    fields: kindFields("elasto_backlash", [
      { key: "c", label: "Spring constant c", type: "number" },
      { key: "d", label: "Damping d", type: "number" },
      { key: "b", label: "Total backlash b", type: "number" },
      { key: "phi_rel0", label: "Unstretched angle", type: "number" },
      { key: "phi_rel_start", label: "Initial angle φ_a − φ_b", type: "number" },
    ]),
    help: "No moment in the gap; contact and free flight are events (MSL ElastoBacklash)",
  },
  damper: {
    title: "Damper to ground", links: ["a"], group: "other",
    fields: kindFields("damper", [{ key: "damping", label: "Damping d", type: "number" }]),
    help: "Free damper on a mass",
  },
  eddy_current_brake: {
    title: "Eddy current brake", links: ["a"], group: "other",
    fields: kindFields("eddy_current_brake", [
      { key: "tau_nominal", label: "Largest moment τ_nom", type: "number" },
      { key: "w_nominal", label: "Speed of τ_nom ω_nom", type: "number" },
      { key: "excitation", label: "Excitation (factor on τ_nom)", type: "signal" },
      { key: "alpha20", label: "Resistance coefficient α₂₀", type: "number" },
      { key: "t_ref", label: "Reference temperature", type: "number" },
      ...HEAT_UI,
    ]),
    help: "Moment to ground by Kloss' equation, largest at ω_nom; the disc's heat moves ω_nom (MSL EddyCurrentTorque)",
  },
  torque_converter: {
    title: "Torque converter", links: ["pump", "turbine"], group: "other",
    fields: kindFields("torque_converter", [
      { key: "speed_ratio", label: "Speed ratio i", type: "numbers" },
      { key: "pump_coefficient", label: "Pump coefficient λ", type: "numbers" },
      { key: "torque_ratio", label: "Torque ratio K", type: "numbers" },
    ]),
    help: "Pump and turbine; the stator reacts on the ground",
  },
};

export const LOAD_KINDS: Record<LoadKind, KindSpec> = {
  torque: {
    title: "External moment", links: ["mass"], group: "other",
    fields: kindFields("torque", [{ key: "torque", label: "Moment M_B", type: "signal" }]),
    help: "Engine or road moment as a signal",
  },
  speed_curve: {
    title: "Speed curve", links: ["mass"], group: "other",
    fields: kindFields("speed_curve", [
      { key: "speed", label: "Speeds", type: "numbers" },
      { key: "torque", label: "Moments", type: "numbers" },
      { key: "scale", label: "Scale", type: "signal" },
    ]),
    help: "Moment as a function of speed: engine full-load curve, fan, air drag",
  },
};

export const MASS_FIELDS: FieldSpec[] = fieldsFrom(model("Mass"), [
  { key: "inertia", label: "Inertia J", type: "number" },
  { key: "omega0", label: "Initial speed ω₀", type: "number" },
]);

export const SIMULATION_FIELDS: FieldSpec[] = fieldsFrom(model("Simulation"), [
  { key: "t_end", label: "End time", type: "number" },
  { key: "output_interval", label: "Output interval", type: "number" },
  { key: "rtol", label: "rtol", type: "number" },
  { key: "atol", label: "atol", type: "number" },
  { key: "max_step", label: "Max step", type: "number" },
]);

/** The series a shift trigger may watch in this scheme (SCHEME-FORMAT: trigger.series). */
export function triggerSeries(scheme: Scheme): string[] {
  const out = (scheme.masses ?? []).map((m) => `omega.${m.id}`);
  for (const d of scheme.devices ?? []) {
    const g = DEVICE_KINDS[d.kind]?.group;
    if (g === "friction") out.push(`slip.${d.id}`);
    if (g === "elastic") out.push(`torque.${d.id}`);
    if ((d.kind === "clutch" || d.kind === "brake" || d.kind === "eddy_current_brake") && d.heat_capacity != null) out.push(`temperature.${d.id}`);
  }
  return out;
}

export const ID_RE = /^[A-Za-z_][A-Za-z0-9_]*$/;

/** Check one numeric field against its bounds; returns the message or null. */
export function checkNumber(spec: FieldSpec, value: unknown): string | null {
  if (value === undefined || value === null || value === "") return spec.required ? "required" : null;
  if (typeof value !== "number" || !Number.isFinite(value)) return "not a number";
  if (spec.gt !== undefined && !(value > spec.gt)) return `must be > ${spec.gt}`;
  if (spec.min !== undefined && value < spec.min) return `must be ≥ ${spec.min}`;
  if (spec.lt !== undefined && !(value < spec.lt)) return `must be < ${spec.lt}`;
  if (spec.max !== undefined && value > spec.max) return `must be ≤ ${spec.max}`;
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
  shaft: "S", gear: "P", differential: "D", lossy_gear: "LG", lossy_differential: "LD", clutch: "F", brake: "F", one_way_clutch: "O", bearing_friction: "BF", road_load: "R", wheel_contact: "WR", elasto_backlash: "BL",
  spring_damper: "E", damper: "K", torque_converter: "TC", eddy_current_brake: "EB",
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
    case "lossy_gear": return { ...base, kind, ratio: 2, eta_mf1: 0.95, eta_mf2: 0.95, tau_bf1: 0, tau_bf2: 0 };
    case "lossy_differential": return { ...base, kind, ratio: -2, eta_mf1: 0.97, eta_mf2: 0.97, tau_bf1: 0, tau_bf2: 0 };
    case "clutch": return { ...base, kind, capacity: 100, engagement: 1, static_factor: 1 };
    case "brake": return { ...base, kind, capacity: 100, engagement: 1, static_factor: 1 };
    case "one_way_clutch": return { ...base, kind };
    case "bearing_friction": return { ...base, kind, tau_pos: [[0, 1]], peak: 1 };
    case "spring_damper": return { ...base, kind, stiffness: 1000, damping: 1 };
    case "wheel_contact": return { ...base, kind, normal_load: 5000, wheel_radius: 0.3, mu_slip: [[0, 0.9], [0.2, 0.9], [1, 0.7]], peak: 1.1, reference_speed: 1 };
    case "road_load": return { ...base, kind, vehicle_mass: 1000, wheel_radius: 0.3, rolling_resistance: 0.015, cd_a: 0.6 };
    case "elasto_backlash": return { ...base, kind, c: 1000, d: 1, b: 0.1 };
    case "damper": return { ...base, kind, damping: 0.1 };
    case "eddy_current_brake": return { ...base, kind, tau_nominal: 100, w_nominal: 10, excitation: 1 };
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
