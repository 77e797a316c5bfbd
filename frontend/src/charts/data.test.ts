import { describe, expect, it } from "vitest";
import type { Scheme } from "../api/types";
import { buildPanels, decimationIndices, drawTrace, eventMarks, mergeGhosts, RunAccumulator, seriesLabel, seriesOf, toCSV } from "./data";

const scheme: Scheme = {
  masses: [{ id: "J1", inertia: 1 }, { id: "J2", inertia: 1 }],
  devices: [
    { id: "F1", kind: "clutch", links: ["J1", "J2"], capacity: 10 },
    { id: "E", kind: "spring_damper", links: ["J1", "J2"], stiffness: 10 },
  ],
  simulation: { t_end: 1 },
};
const names = ["omega.J1", "omega.J2", "torque.F1", "lambda.F1", "power.F1", "work.F1", "torque.E"];

function stream(): RunAccumulator {
  const acc = new RunAccumulator();
  acc.header(names, 1);
  acc.rows([0, 0.1], [[1, 0, 5, 1, 2, 0, 0], [2, 1, 5, 1, 2, 0.2, 1]]);
  acc.event({ time: 0.15, device: "F1", event: "lock" });
  acc.progress(0.15, 1);
  acc.rows([0.2], [[2, 2, 3, 0, 0, 0.3, null]]);
  return acc;
}

describe("RunAccumulator", () => {
  it("assembles streamed chunks into columns", () => {
    const acc = stream();
    const run = acc.data();
    expect(run.time).toEqual([0, 0.1, 0.2]);
    expect(run.series["omega.J2"]).toEqual([0, 1, 2]);
    expect(run.series["torque.E"]).toEqual([0, 1, null]);
    expect(run.events).toHaveLength(1);
    expect(acc.fraction).toBeCloseTo(0.2);
  });

  it("rejects rows that do not match the header", () => {
    const acc = new RunAccumulator();
    acc.header(["omega.J1"], 1);
    expect(() => acc.rows([0], [[1, 2]])).toThrow(/header has 1/);
    expect(() => acc.rows([0, 1], [[1]])).toThrow(/2 times but 1 rows/);
  });
});

describe("buildPanels", () => {
  it("groups series: speeds, moments, clutches with λ on y2, friction", () => {
    const panels = buildPanels(stream().data(), scheme);
    expect(panels.map((p) => [p.id, p.traces.map((t) => t.series)])).toEqual([
      ["speeds", ["omega.J1", "omega.J2"]],
      ["moments", ["torque.E"]],
      ["clutches", ["torque.F1", "lambda.F1"]],
      ["friction", ["power.F1", "work.F1"]],
    ]);
    const lam = panels[2]!.traces[1]!;
    expect(lam).toMatchObject({ yaxis: "y2", line: { shape: "hv" } });
    expect(lam.customdata).toEqual([1, 1, 0]);
    expect(panels[2]!.y2Ticks).toEqual({ vals: [0.5], text: ["F1"], range: [-0.2, 1.2] });
  });

  it("focus hides other items; overlay adds dashed traces", () => {
    const run = stream().data();
    const panels = buildPanels(run, scheme, { focus: new Set(["J2"]), overlay: run, overlayLabel: "run 1" });
    const speeds = panels[0]!.traces;
    expect(speeds.map((t) => [t.name, t.visible])).toEqual([
      ["ω J1", "legendonly"], ["ω J2", undefined], ["ω J1 (run 1)", "legendonly"], ["ω J2 (run 1)", undefined],
    ]);
    expect(speeds[3]!.line!.dash).toBe("dash");
  });

  it("a live slider's previous run is a faint ghost in its series' colour, without legend or hover", () => {
    const run = stream().data();
    const prev = { ...run, series: { ...run.series, "omega.J1": [5, 5, 5] } };
    const speeds = buildPanels(run, scheme, { ghost: prev })[0]!.traces;
    expect(speeds.map((t) => t.name)).toEqual(["ω J1", "ω J2", "ω J1 (previous)", "ω J2 (previous)"]);
    const [j1, j2, g1] = speeds;
    expect(g1!.y).toEqual([5, 5, 5]);
    expect(g1!.line!.color).toBe(j1!.line!.color);
    expect(j1!.line!.color).not.toBe(j2!.line!.color);
    expect([g1!.opacity, g1!.showlegend, g1!.hoverinfo, g1!.line!.dash]).toEqual([0.3, false, "skip", undefined]);
    expect(j1!.opacity).toBeUndefined();
    // drawn as one path per axis, under the current lines
    const drawn = mergeGhosts(speeds.map((tr) => drawTrace(tr, 0, 1, 600)));
    expect(drawn.map((d) => d.name)).toEqual(["previous run", "ω J1", "ω J2"]);
    expect(drawn[0]!.x).toEqual([0, 0.1, 0.2, null, 0, 0.1, 0.2, null]);
    expect(drawn[0]!.y).toEqual([5, 5, 5, null, 0, 1, 2, null]);
    const lanes = buildPanels(run, scheme, { ghost: prev })[2]!.traces;
    expect(mergeGhosts(lanes.map((tr) => drawTrace(tr, 0, 1, 600))).filter((d) => d.name === "previous run").map((d) => d.yaxis)).toEqual(["y", "y2"]);
  });

  it("a selection without series (a load) hides nothing", () => {
    const run = stream().data();
    const panels = buildPanels(run, scheme, { focus: new Set(["T1"]) });
    expect(panels[0]!.traces.every((t) => t.visible === undefined)).toBe(true);
  });

  it("puts each friction element's λ in its own lane", () => {
    const run = { time: [0, 1], series: { "lambda.A": [1, 0], "lambda.B": [0, 1], "torque.TC.turbine": [1, 2] }, events: [] };
    const panels = buildPanels(run, scheme);
    const lam = panels.find((p) => p.id === "clutches")!;
    expect(lam.traces.map((t) => drawTrace(t, 0, 1, 100).y)).toEqual([[1, 0], [1.5, 2.5]]);
    expect(lam.traces.map((t) => t.y)).toEqual([[1, 0], [0, 1]]); // the data itself is not shifted
    expect(lam.y2Ticks!.text).toEqual(["A", "B"]);
    expect(panels.find((p) => p.id === "moments")!.traces[0]!.meta).toBe("TC");
  });

  it("skips unknown quantities and empty panels", () => {
    expect(buildPanels({ time: [0], series: { "foo.J1": [1] }, events: [] }, scheme)).toEqual([]);
  });
});

describe("exports", () => {
  it("event marks, CSV, series of an item", () => {
    const run = stream().data();
    const m = eventMarks(run.events);
    expect(m.shapes[0]).toMatchObject({ x0: 0.15, x1: 0.15 });
    expect(m.annotations[0]!.text).toBe("F1 lock");
    const csv = toCSV(run).split("\n");
    expect(csv[0]).toBe(["time", ...names].join(","));
    expect(csv[3]).toBe("0.2,2,2,3,0,0,0.3,");
    expect(seriesOf(run, "F1")).toEqual(["torque.F1", "lambda.F1", "power.F1", "work.F1"]);
  });
});

describe("decimation for drawing", () => {
  const n = 100_000;
  const x = Array.from({ length: n }, (_, i) => i / (n - 1));
  const y = x.map((t, i) => Math.sin(40 * t) + (i === 54_321 ? 5 : 0)); // one spike

  it("keeps every peak with at most 4 points per pixel column", () => {
    const idx = decimationIndices(x, y, 0, 1, 500)!;
    expect(idx.length).toBeLessThanOrEqual(4 * 500 + 2);
    expect(idx).toContain(54_321);
    expect(idx).toContain(0);
    expect(idx).toContain(n - 1);
    for (let i = 1; i < idx.length; i++) expect(idx[i]!).toBeGreaterThan(idx[i - 1]!);
    const ys = idx.map((i) => y[i]!);
    expect(Math.max(...ys)).toBe(Math.max(...y));
    expect(Math.min(...ys)).toBe(Math.min(...y));
  });

  it("zoomed: full resolution inside the range, one point beyond each side", () => {
    const idx = decimationIndices(x, y, 0.5, 0.501, 500)!;
    const inside = x.filter((t) => t >= 0.5 && t <= 0.501).length;
    expect(idx.length).toBe(inside + 2);
  });

  it("small series are drawn as they are; the trace keeps the full data", () => {
    expect(decimationIndices([0, 1, 2], [1, 2, 3], 0, 2, 500)).toBeNull();
    const scheme2: Scheme = { masses: [{ id: "J1", inertia: 1, label: "engine" }], simulation: { t_end: 1 } };
    const [panel] = buildPanels({ time: x, series: { "omega.J1": y }, events: [] }, scheme2);
    const t = panel!.traces[0]!;
    expect(t.name).toBe("ω J1 engine");
    expect(t.hovertemplate).toBe("%{y:.5g} rad/s");
    const drawn = drawTrace(t, 0, 1, 300);
    expect((drawn.x as number[]).length).toBeLessThanOrEqual(1202);
    expect(t.y).toBe(y);
    expect(drawn).not.toHaveProperty("series");
  });

  it("labels and units: specific friction power per unit area in its own panel", () => {
    expect(seriesLabel("torque.TC.turbine", new Map([["TC", "converter"]]))).toBe("M TC turbine converter");
    const s3: Scheme = {
      masses: [{ id: "J1", inertia: 1 }],
      devices: [{ id: "B", kind: "brake", links: ["J1"], capacity: 1, friction_area: 0.1 }, { id: "C", kind: "brake", links: ["J1"], capacity: 1 }],
      simulation: { t_end: 1 },
    };
    const ps = buildPanels({ time: [0], series: { "power.B": [1], "work.B": [1], "power.C": [1], "work.C": [1] }, events: [] }, s3);
    expect(ps.map((p) => [p.id, p.yTitle, p.traces.map((t) => t.unit)])).toEqual([
      ["friction", "power, W", ["W", "J"]],
      ["specific", "power, W/m²", ["W/m²", "J/m²"]],
    ]);
  });
});

describe("temperatures", () => {
  it("temperature.<id> of a friction element goes to its own panel in K", () => {
    const s4: Scheme = { masses: [{ id: "J1", inertia: 1 }], devices: [{ id: "B", kind: "brake", links: ["J1"], capacity: 1, heat_capacity: 10 }], simulation: { t_end: 1 } };
    const ps = buildPanels({ time: [0, 1], series: { "temperature.B": [293.15, 300] }, events: [] }, s4);
    expect(ps.map((p) => [p.id, p.yTitle, p.traces.map((t) => [t.name, t.unit])])).toEqual([["temperatures", "T, K", [["T B", "K"]]]]);
  });
});

describe("readability", () => {
  it("event labels close together step down; speeds in rpm", () => {
    const m = eventMarks([{ time: 1, device: "F1", event: "lock" }, { time: 1.01, device: "F2", event: "unlock" }, { time: 5, device: "F1", event: "unlock" }], 10);
    expect(m.annotations.map((a) => a.y)).toEqual([1, 0.76, 1]);
    const [speeds] = buildPanels({ time: [0, 1], series: { "omega.J1": [0, 2 * Math.PI] }, events: [] }, scheme, { speedUnit: "rpm" });
    expect(speeds!.yTitle).toBe("n, rpm");
    expect(drawTrace(speeds!.traces[0]!, 0, 1, 100).y).toEqual([0, 60]);
    expect(speeds!.traces[0]!.y).toEqual([0, 2 * Math.PI]);
  });
});

describe("series list", () => {
  it("unticked series are shown in the legend only", () => {
    const panels = buildPanels(stream().data(), scheme, { hidden: new Set(["omega.J1"]) });
    expect(panels[0]!.traces.map((t) => [t.series, t.visible])).toEqual([["omega.J1", "legendonly"], ["omega.J2", undefined]]);
  });
});
