import { describe, expect, it } from "vitest";
import { components } from "../api/openapi.json";
import { DEVICE_KINDS, fieldsFrom, LOAD_KINDS, MASS_FIELDS, SIMULATION_FIELDS, checkNumber } from "./catalog";
import { describeBounds, modelFacts, modelOfKind, propertyFacts, type SchemaNode } from "./schemaFields";

const schemas = (components as unknown as { schemas: Record<string, SchemaNode> }).schemas;

describe("facts from the scheme's JSON Schema", () => {
  it("units and help come from x-unit and description of the committed OpenAPI snapshot", () => {
    const inertia = MASS_FIELDS.find((f) => f.key === "inertia")!;
    expect(inertia.unit).toBe(schemas.Mass!.properties!.inertia!["x-unit"]);
    expect(inertia.help).toBe(schemas.Mass!.properties!.inertia!.description);
    expect(inertia.required).toBe(true);
    const cap = DEVICE_KINDS.clutch.fields.find((f) => f.key === "capacity")!;
    expect(cap.unit).toBe("N·m");
    expect(DEVICE_KINDS.spring_damper.fields.find((f) => f.key === "damping")).toMatchObject({ unit: "N·m·s/rad", default: 0 });
    expect(SIMULATION_FIELDS.find((f) => f.key === "t_end")).toMatchObject({ unit: "s", required: true });
    expect(modelOfKind(schemas, "brake")).toBe(schemas.Brake);
    // the MSL friction law and heat: units from the schema, bearing friction a kind of its own
    expect(DEVICE_KINDS.clutch.fields.find((f) => f.key === "fn_max")).toMatchObject({ unit: "N", min: 0 });
    expect(DEVICE_KINDS.brake.fields.find((f) => f.key === "heat_capacity")).toMatchObject({ unit: "J/K", gt: 0 });
    expect(DEVICE_KINDS.clutch.fields.find((f) => f.key === "peak")).toMatchObject({ min: 1, default: 1 });
    expect(DEVICE_KINDS.bearing_friction.fields.map((f) => [f.key, f.type])).toEqual([["tau_pos", "table"], ["peak", "number"]]);
    expect(DEVICE_KINDS.bearing_friction.fields[0]!.required).toBe(true);
    expect(DEVICE_KINDS.road_load.fields.find((f) => f.key === "cd_a")).toMatchObject({ unit: "m²", min: 0 });
    expect(DEVICE_KINDS.wheel_contact.fields.find((f) => f.key === "normal_load")).toMatchObject({ unit: "N", required: true, gt: 0 });
    expect(DEVICE_KINDS.elasto_backlash.fields.find((f) => f.key === "b")).toMatchObject({ unit: "rad", min: 0, default: 0 });
    expect(DEVICE_KINDS.elasto_backlash.fields.find((f) => f.key === "c")).toMatchObject({ gt: 0, required: true });
    // the lossy gear: efficiencies in (0, 1], bearing friction in N·m
    for (const kind of ["lossy_gear", "lossy_differential"] as const) {
      expect(DEVICE_KINDS[kind].fields.find((f) => f.key === "eta_mf1")).toMatchObject({ gt: 0, max: 1, default: 1 });
      expect(DEVICE_KINDS[kind].fields.find((f) => f.key === "tau_bf2")).toMatchObject({ unit: "N·m", min: 0 });
      expect(DEVICE_KINDS[kind].fields.find((f) => f.key === "ratio")).toMatchObject({ required: true });
      expect(DEVICE_KINDS[kind].fields.find((f) => f.key === "loss_table")).toMatchObject({ type: "table", columns: 5 });
    }
  });

  it("every field of the editor is a property of its model (no drift from the backend)", () => {
    const check = (fields: { key: string; help: string }[], where: string) => {
      for (const f of fields) expect(f.help, `${where}.${f.key} has no description in the schema`).not.toBe("");
    };
    for (const [k, spec] of [...Object.entries(DEVICE_KINDS), ...Object.entries(LOAD_KINDS)]) check(spec.fields, k);
    check(MASS_FIELDS, "Mass");
    check(SIMULATION_FIELDS, "Simulation");
  });

  it("uses whatever bounds the model declares, on the property or on a numeric anyOf branch", () => {
    const model: SchemaNode = {
      properties: {
        inertia: { type: "number", exclusiveMinimum: 0, description: "J", "x-unit": "kg·m²" },
        area: { anyOf: [{ type: "number", minimum: 0, maximum: 5 }, { type: "null" }] },
        ratios: { type: "array", items: { type: "number", exclusiveMaximum: 1 } },
        free: { type: "number" },
      },
      required: ["inertia"],
    };
    const f = modelFacts(model);
    expect(f.get("inertia")).toEqual({ required: true, gt: 0, help: "J", unit: "kg·m²" });
    expect(f.get("area")).toEqual({ required: false, min: 0, max: 5 });
    expect(f.get("ratios")).toEqual({ required: false, lt: 1 });
    expect(f.get("free")).toEqual({ required: false });
    const [inertia, area] = fieldsFrom(model, [{ key: "inertia", label: "J", type: "number" }, { key: "area", label: "S", type: "number" }]);
    expect(checkNumber(inertia!, 0)).toBe("must be > 0");
    expect(checkNumber(inertia!, 0.1)).toBeNull();
    expect(checkNumber(area!, 6)).toBe("must be ≤ 5");
    expect(checkNumber(area!, -1)).toBe("must be ≥ 0");
    expect(describeBounds(propertyFacts({ minimum: 1, exclusiveMaximum: 2 }, false))).toBe("≥ 1 and < 2");
  });
});
