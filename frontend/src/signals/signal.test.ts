import { describe, expect, it } from "vitest";
import { convertSignal, describeSignal, evaluate, formatTable, parseNumber, parseNumbers, parseTable, sample, signalKind } from "./signal";

describe("evaluate", () => {
  it("numbers, tables held at the ends, steps and sines", () => {
    expect(evaluate(5, 3)).toBe(5);
    const tab = { table: [[0, 0], [0.1, 1], [0.3, 1]] as [number, number][] };
    expect(evaluate(tab, -1)).toBe(0);
    expect(evaluate(tab, 0.05)).toBeCloseTo(0.5);
    expect(evaluate(tab, 9)).toBe(1);
    expect(evaluate({ step: { time: 0.5, before: 2, after: 3 } }, 0.49)).toBe(2);
    expect(evaluate({ step: { time: 0.5 } }, 0.5)).toBe(1);
    expect(evaluate({ sine: { amplitude: 2, frequency: 1, offset: 1 } }, 0.25)).toBeCloseTo(3);
    expect(evaluate(undefined, 0, 7)).toBe(7);
  });

  it("a sine from its start (the phase is its phase there) to its stop, the offset outside", () => {
    const sn = { sine: { amplitude: 2, frequency: 1, phase: 0.5, offset: 0.25, start: 1, stop: 2.5 } };
    expect(evaluate(sn, 0.99)).toBe(0.25);
    expect(evaluate(sn, 1)).toBeCloseTo(0.25 + 2 * Math.sin(0.5), 12);
    expect(evaluate(sn, 1.7)).toBeCloseTo(0.25 + 2 * Math.sin(2 * Math.PI * 0.7 + 0.5), 12);
    expect(evaluate(sn, 2.5)).toBe(0.25);
    // the preview keeps both corners sharp: the value just before each, then at it
    const { t, v } = sample(sn, 3, 10);
    const i = t.indexOf(1), j = t.indexOf(2.5);
    expect([v[i], v[i + 1]]).toEqual([0.25, 0.25 + 2 * Math.sin(0.5)]);
    expect(v[j]).toBeCloseTo(0.25 + 2 * Math.sin(2 * Math.PI * 1.5 + 0.5), 12);
    expect(v[j + 1]).toBe(0.25);
  });

  it("samples keep the step sharp", () => {
    const { t, v } = sample({ step: { time: 0.5, before: 0, after: 1 } }, 1, 10);
    const i = t.indexOf(0.5);
    expect(v[i]).toBe(0);
    expect(v[i + 1]).toBe(1);
  });
});

describe("parse", () => {
  it("numbers with decimal comma", () => {
    expect(parseNumber(" 1e-3 ")).toEqual({ ok: true, value: 0.001 });
    expect(parseNumber("0,5")).toEqual({ ok: true, value: 0.5 });
    expect(parseNumber("abc").ok).toBe(false);
    expect(parseNumber("").ok).toBe(false);
  });

  it("tables", () => {
    expect(parseTable("0 0\n0.1, 1\n# comment\n\n0.2;1")).toEqual({ ok: true, value: [[0, 0], [0.1, 1], [0.2, 1]] });
    expect(parseTable("0 0\n-1 2")).toEqual({ ok: false, error: "line 2: time goes back (-1 < 0)" });
    // wider rows (a lossy gear's loss table: |ω| η1 η2 τ_bf1 τ_bf2)
    expect(parseTable("0 0.9 0.8 0 0\n100, 0.5, 0.5, 1, 2", 5)).toEqual({ ok: true, value: [[0, 0.9, 0.8, 0, 0], [100, 0.5, 0.5, 1, 2]] });
    expect(parseTable("0 0.9 0.8", 5)).toEqual({ ok: false, error: "line 1: expected 5 numbers" });
    expect(parseTable("1 1 1 0 0\n0 1 1 0 0", 5)).toEqual({ ok: false, error: "line 2: the first column goes back (0 < 1)" });
    expect(formatTable([[0, 0.25, 0.25, 0.625, 2.5]])).toBe("0 0.25 0.25 0.625 2.5");
    expect(parseTable("0 0 0").ok).toBe(false);
    expect(parseTable("").ok).toBe(false);
    expect(formatTable([[0, 0], [0.1, 1]])).toBe("0 0\n0.1 1");
  });

  it("number lists", () => {
    expect(parseNumbers("0, 0.5 1")).toEqual({ ok: true, value: [0, 0.5, 1] });
    expect(parseNumbers("1 x").ok).toBe(false);
  });
});

describe("kinds", () => {
  it("converts between kinds keeping the level", () => {
    expect(signalKind(3)).toBe("number");
    expect(convertSignal(3, "table", 2)).toEqual({ table: [[0, 3], [2, 3]] });
    expect(convertSignal({ table: [[0, 4]] }, "number")).toBe(4);
    expect(signalKind(convertSignal(0, "step"))).toBe("step");
    expect(signalKind(convertSignal(0, "sine"))).toBe("sine");
    expect(describeSignal({ step: { time: 1, before: 0, after: 1 } })).toBe("step 0→1 @1s");
    expect(describeSignal({ sine: { amplitude: 200, frequency: 50 / Math.PI, stop: 0.5 } })).toBe("sine 200·15.92Hz 0–0.5s");
    expect(describeSignal({ sine: { amplitude: 2, frequency: 5 } })).toBe("sine 2·5Hz");
    expect(describeSignal({ sine: { start: 1.5 } })).toBe("sine 1·1Hz from 1.5s");
  });
});
