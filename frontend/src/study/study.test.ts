import { describe, expect, it } from "vitest";
import type { Scheme } from "../api/types";
import { addParam, buildStudy, emptyStudy, figureName, figureTargets, keepStudy, loadStudy, newFigure, STUDY_KEY, type StudyDraft } from "./study";
import { pickedRun, studyPlot } from "./plots";

const scheme: Scheme = {
  format: "vsdyn.scheme/1",
  name: "t",
  masses: [{ id: "J1", inertia: 0.5, omega0: 100 }, { id: "J2", inertia: 2 }],
  devices: [
    { id: "F1", kind: "clutch", links: ["J1", "J2"], capacity: 150, engagement: 1, friction_area: 0.02 },
    { id: "F2", kind: "brake", links: ["J2"], capacity: 80, engagement: { table: [[0, 1], [0.5, 0]] } },
    { id: "E", kind: "spring_damper", links: ["J1", "J2"], stiffness: 100 },
  ],
  loads: [],
  simulation: { t_end: 1 },
};

const withParams = (...refs: string[]): StudyDraft => refs.reduce((d, r) => addParam(d, scheme, r), emptyStudy());

describe("study document", () => {
  it("a parameter starts as five points over half to 1.5 times its value", () => {
    const d = withParams("F1.capacity", "F1.capacity");
    expect(d.parameters).toHaveLength(1);
    expect(d.parameters[0]).toMatchObject({ ref: "F1.capacity", mode: "range", start: "75", stop: "225", num: "5", values: "75 150 225" });
  });

  it("builds vsdyn.study/1 from the draft: grid, zip, random", () => {
    let d = withParams("F1.capacity", "F2.engagement.table.1.0");
    d = { ...d, parameters: [{ ...d.parameters[0]!, mode: "values", values: "100, 200 300" }, { ...d.parameters[1]!, num: "4" }], figures: [newFigure(scheme, "shift_duration"), newFigure(scheme, "energy_residual")] };
    const b = buildStudy(d, scheme);
    if (!b.ok) throw new Error(b.errors.join("; "));
    expect(b.total).toBe(12);
    expect(b.doc).toMatchObject({
      format: "vsdyn.study/1", design: "grid",
      parameters: [{ ref: "F1.capacity", values: [100, 200, 300] }, { ref: "F2.engagement.table.1.0", range: { start: 0.25, stop: 0.75, num: 4 } }],
      figures: [{ kind: "shift_duration", release: "F1", apply: "F2" }, { kind: "energy_residual" }],
    });
    expect(b.doc.scheme).toBe(scheme);
    const zip = buildStudy({ ...d, design: "zip" }, scheme);
    expect(zip.ok ? [] : zip.errors).toEqual(["design zip: every parameter needs as many values (3, 4)"]);
    const random = buildStudy({ ...d, design: "random", samples: "16", seed: "7" }, scheme);
    expect(random.ok && random.doc.design).toEqual({ random: { samples: 16, seed: 7 } });
    expect(random.ok && random.doc.parameters).toEqual([{ ref: "F1.capacity", low: 75, high: 225 }, { ref: "F2.engagement.table.1.0", low: 0.25, high: 0.75 }]);
  });

  it("names every field that does not read", () => {
    const d = withParams("F1.capacity");
    const bad = { ...d, parameters: [{ ...d.parameters[0]!, num: "2.5", start: "x" }], figures: [newFigure(scheme, "peak_torque"), { kind: "peak_torque", device: "F9" } as const, newFigure(scheme, "peak_torque")] };
    const b = buildStudy(bad, scheme);
    expect(b.ok ? [] : b.errors).toEqual([
      "parameters[0] F1.capacity: points: a whole number ≥ 1",
      "parameters[0] F1.capacity: start and stop must be numbers",
      "figures[2]: peak_torque.F1 is there twice",
      "figures[1] peak_torque: choose a device",
    ]);
    expect(buildStudy(emptyStudy(), scheme)).toEqual({ ok: false, errors: ["parameters: add one from the Properties panel (Add to study)", "figures: add at least one"] });
    const box = buildStudy({ ...d, design: "random", parameters: [{ ...d.parameters[0]!, low: "5", high: "5" }], figures: [newFigure(scheme, "energy_residual")] }, scheme);
    expect(box.ok ? [] : box.errors).toEqual(["parameters[0] F1.capacity: low must be below high"]);
  });

  it("offers the devices and masses a figure may name; names columns as the server does", () => {
    expect(figureTargets(scheme, "peak_specific_power")).toEqual(["F1"]);
    expect(figureTargets(scheme, "friction_work")).toEqual(["F1", "F2"]);
    expect(figureTargets(scheme, "peak_torque")).toEqual(["F1", "F2", "E"]);
    expect(figureTargets(scheme, "final_speed")).toEqual(["J1", "J2"]);
    expect(figureName(newFigure(scheme, "final_speed"))).toBe("final_speed.J2");
    expect(figureName({ kind: "shift_duration", release: "F1", apply: "F2" })).toBe("shift_duration.F1.F2");
    expect(figureName({ kind: "energy_residual", name: "balance" })).toBe("balance");
  });
});

describe("kept in the browser", () => {
  it("the set-up and the last study come back; what does not read is ignored", () => {
    const store = new Map<string, string>();
    const storage = { getItem: (k: string) => store.get(k) ?? null, setItem: (k: string, v: string) => void store.set(k, v) };
    expect(loadStudy(storage)).toBeNull();
    const draft = withParams("F1.capacity");
    keepStudy({ draft, last: { id: 7, refs: ["F1.capacity"] } }, storage);
    expect(loadStudy(storage)).toEqual({ draft, last: { id: 7, refs: ["F1.capacity"] } });
    store.set(STUDY_KEY, "{not json");
    expect(loadStudy(storage)).toBeNull();
    store.set(STUDY_KEY, JSON.stringify({ draft: { parameters: [], figures: [] }, last: { id: "x" } }));
    expect(loadStudy(storage)).toEqual({ draft: emptyStudy(), last: null });
  });
});

describe("study charts", () => {
  const cols = ["a", "b", "c", "peak"];
  it("one parameter: a line in the parameter's order, points carry the run index", () => {
    const p = studyPlot({ columns: ["a", "peak"], rows: [[3, 30], [1, 10], [2, null]] }, 1, "peak");
    expect(p.kind).toBe("line");
    expect(p.data[0]).toMatchObject({ x: [1, 3], y: [10, 30], customdata: [1, 0] });
  });

  it("two parameters on a grid: a heat map; off a grid: points coloured by the figure", () => {
    const rows = [[1, 10, 0, 5], [1, 20, 0, 6], [2, 10, 0, 7], [2, 20, 0, null]].map((r) => [r[0]!, r[1]!, r[3]!]);
    const p = studyPlot({ columns: ["a", "b", "peak"], rows }, 2, "peak");
    expect(p.kind).toBe("heatmap");
    expect(p.data[0]).toMatchObject({ x: [1, 2], y: [10, 20], z: [[5, 7], [6, null]], customdata: [[0, 2], [1, 3]] });
    expect(pickedRun({ pointNumber: [1, 0] }, p)).toBe(1);
    const s = studyPlot({ columns: ["a", "b", "peak"], rows: [[1, 10, 5], [2, 15, 6], [3, 12, 7]] }, 2, "peak");
    expect(s.kind).toBe("scatter");
    expect((s.data[0]!.marker as { color: number[] }).color).toEqual([5, 6, 7]);
    expect(pickedRun({ customdata: 2 }, s)).toBe(2);
  });

  it("more parameters: parallel coordinates, every axis scaled to its range, runs banded by the figure", () => {
    const rows = [[0, 10, 5, 1], [1, 20, 5, 2], [2, 30, 6, 3], [1, 10, 6, null]];
    const p = studyPlot({ columns: cols, rows }, 3, "peak");
    expect(p.kind).toBe("parallel");
    const all = p.data.flatMap((t) => (t.customdata as (number | null)[]));
    expect(new Set(all.filter((v) => v !== null))).toEqual(new Set([0, 1, 2])); // run 3 has no figure
    const first = p.data[0]!;
    expect(first.x).toEqual([0, 1, 2, 3, null]);
    expect(first.y).toEqual([0, 0, 0, 0, null]); // run 0 is the lowest on every axis
    const last = p.data[p.data.length - 1]!;
    expect((last.y as (number | null)[]).slice(0, 4)).toEqual([1, 1, 1, 1]);
    expect((p.layout.annotations as { text: string }[]).map((a) => a.text).filter((t) => t.startsWith("<b>"))).toEqual(["<b>a</b>", "<b>b</b>", "<b>c</b>", "<b>peak</b>"]);
  });

  it("nothing to draw for a parameter column", () => {
    expect(studyPlot({ columns: cols, rows: [] }, 3, "a").kind).toBe("empty");
  });
});
