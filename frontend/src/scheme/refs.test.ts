import { describe, expect, it } from "vitest";
import type { Scheme } from "../api/types";
import { replaceItem, removeItems } from "../editor/graph";
import { addSlider, clampTo, defaultRange, getRef, paramsOf, parseRef, pruneSliders, removeSlider, setRef, sliderNumber, sliderValue } from "./refs";

const scheme: Scheme = {
  format: "vsdyn.scheme/1",
  name: "t",
  masses: [{ id: "J1", inertia: 0.5, omega0: 100 }, { id: "J2", inertia: 2 }],
  devices: [{ id: "F1", kind: "clutch", links: ["J1", "J2"], capacity: 150, engagement: { table: [[0, 0], [0.1, 1], [0.3, 1]] }, static_factor: 1 }],
  loads: [
    { id: "T1", kind: "torque", mass: "J1", torque: { step: { time: 0.5, before: 10, after: 50 } } },
    { id: "C1", kind: "speed_curve", mass: "J2", speed: [0, 100], torque: [-1, -5] },
  ],
  simulation: { t_end: 1 },
};

describe("refs", () => {
  it("parses, reads and writes numbers inside items", () => {
    expect(parseRef("F1.engagement.table.1.0")).toEqual({ id: "F1", path: ["engagement", "table", 1, 0] });
    expect(parseRef("F1")).toBeNull();
    expect(getRef(scheme, "F1.capacity")).toBe(150);
    expect(getRef(scheme, "F1.engagement.table.1.0")).toBe(0.1);
    expect(getRef(scheme, "T1.torque.step.time")).toBe(0.5);
    expect(getRef(scheme, "C1.torque.1")).toBe(-5);
    expect(getRef(scheme, "F9.capacity")).toBeUndefined();
    expect(getRef(scheme, "F1.links.0")).toBeUndefined();
    const s = setRef(scheme, "F1.engagement.table.1.0", 0.2);
    expect(getRef(s, "F1.engagement.table.1.0")).toBe(0.2);
    expect(getRef(scheme, "F1.engagement.table.1.0")).toBe(0.1); // the old scheme is untouched
    expect(s.devices![0]).not.toBe(scheme.devices![0]);
    expect(s.masses![0]).toBe(scheme.masses![0]);
    expect(setRef(scheme, "F1.nothing", 3)).toBe(scheme);
  });

  it("lists the numbers of an item with their bounds", () => {
    const f1 = paramsOf(scheme, "F1");
    expect(f1.map((p) => p.ref)).toEqual([
      "F1.capacity", "F1.engagement.table.0.0", "F1.engagement.table.0.1", "F1.engagement.table.1.0", "F1.engagement.table.1.1",
      "F1.engagement.table.2.0", "F1.engagement.table.2.1", "F1.static_factor",
    ]);
    const cap = f1.find((p) => p.ref === "F1.capacity")!;
    expect(cap.unit).toBe("N·m");
    expect(cap.spec.min).toBe(0); // from the JSON Schema (capacity >= 0)
    // a table's time stays between its neighbours
    const t = f1.find((p) => p.ref === "F1.engagement.table.1.0")!;
    expect([t.spec.min, t.spec.max]).toEqual([0, 0.3]);
    expect(paramsOf(scheme, "T1").map((p) => p.ref)).toEqual(["T1.torque.step.time", "T1.torque.step.before", "T1.torque.step.after"]);
    expect(paramsOf(scheme, "J2").map((p) => p.ref)).toEqual(["J2.inertia"]); // no omega0 written
    expect(paramsOf(scheme, "C1").map((p) => p.label)).toEqual(["C1 Speeds [1]", "C1 Speeds [2]", "C1 Moments [1]", "C1 Moments [2]"]);
  });

  it("gives a slider a range within the bounds, and clamps", () => {
    const j = paramsOf(scheme, "J1").find((p) => p.ref === "J1.inertia")!;
    expect(defaultRange(j.spec, 0.5)).toEqual({ min: 0.25, max: 0.75 });
    expect(clampTo(j.spec, -3)).toBeGreaterThan(0); // inertia > 0
    const t = paramsOf(scheme, "F1").find((p) => p.ref === "F1.engagement.table.1.0")!;
    expect(defaultRange(t.spec, 0.1)).toEqual({ min: 0.05, max: 0.15 });
    expect(defaultRange(t.spec, 0.25)).toEqual({ min: 0.125, max: 0.3 });
    expect(sliderNumber(scheme, "J1.inertia", 0)).toBeGreaterThan(0); // inertia > 0
    expect(sliderNumber(scheme, "F1.capacity", 0.1 + 0.2)).toBe(0.3);
    expect(sliderNumber(scheme, "F1.engagement.table.1.0", 0.5)).toBe(0.3); // its next row's time
    const s = addSlider(scheme, { ref: "F1.capacity", min: 100, max: 120 });
    expect(sliderValue(s, s.sliders![0]!)).toBe(120);
  });

  it("sliders follow a renamed item and go with a deleted one", () => {
    let s = addSlider(scheme, { ref: "F1.capacity", min: 50, max: 300 });
    s = addSlider(s, { ref: "J1.inertia", min: 0.1, max: 1 });
    expect(pruneSliders(s)).toBe(s);
    const renamed = replaceItem(s, "F1", { ...s.devices![0]!, id: "K1" });
    expect(renamed.sliders!.map((x) => x.ref)).toEqual(["K1.capacity", "J1.inertia"]);
    expect(pruneSliders(removeItems(s, ["F1"])).sliders!.map((x) => x.ref)).toEqual(["J1.inertia"]);
    const table = setRef(addSlider(scheme, { ref: "F1.engagement.table.2.0", min: 0.2, max: 0.5 }), "F1.capacity", 10);
    const asNumber = { ...table, devices: [{ ...table.devices![0]!, engagement: 1 }] as Scheme["devices"] };
    expect(pruneSliders(asNumber).sliders).toBeUndefined();
    expect(removeSlider(s, "F1.capacity").sliders!.map((x) => x.ref)).toEqual(["J1.inertia"]);
  });
});
