import { describe, expect, it } from "vitest";
import { decodeFrame } from "../api/client";
import { RunAccumulator } from "./data";
import { axesUsed, dashPattern, fits, frameOf, px, py, traceSignature, type Frame } from "./quick";

// what Plotly keeps of a drawn chart (the part frameOf reads)
const gd = {
  _fullLayout: {
    width: 600, height: 300, _size: { l: 50, t: 30, w: 530, h: 240 },
    xaxis: { type: "linear", _offset: 50, _length: 530, range: [0, 3], autorange: false },
    yaxis: { type: "linear", _offset: 30, _length: 240, range: [-10, 110], autorange: true },
    yaxis2: { type: "linear", _offset: 180, _length: 90, range: [-0.2, 1.2], autorange: false },
  },
};

describe("quick redraw while a slider is dragged", () => {
  it("reads the axes Plotly drew, and nothing from a chart not drawn or not linear", () => {
    const f = frameOf(gd, ["y", "y2"])!;
    expect(f.x).toEqual({ offset: 50, length: 530, range: [0, 3], auto: false });
    expect(f.y.y!.auto).toBe(true);
    expect(f.y.y2!.range).toEqual([-0.2, 1.2]);
    expect(frameOf({}, ["y"])).toBeNull();
    expect(frameOf(gd, ["y3"])).toBeNull();
    const log = { _fullLayout: { ...gd._fullLayout, yaxis: { ...gd._fullLayout.yaxis, type: "log" } } };
    expect(frameOf(log, ["y"])).toBeNull();
  });

  it("maps values to pixels as the axes do", () => {
    const f = frameOf(gd, ["y"])!;
    expect(px(f.x, 0)).toBe(50);
    expect(px(f.x, 3)).toBe(580);
    expect(py(f.y.y!, 110)).toBe(30);
    expect(py(f.y.y!, -10)).toBe(270);
    expect(py(f.y.y!, 50)).toBe(150);
  });

  it("fits only when every shown value is inside its autoranged axis", () => {
    const f = frameOf(gd, ["y", "y2"]) as Frame;
    const t = (y: (number | null)[], extra: Record<string, unknown> = {}) => ({ x: y.map((_, i) => i), y, ...extra });
    expect(fits([t([0, 50, 100, null, NaN])], f)).toBe(true);
    expect(fits([t([0, 111])], f)).toBe(false);
    expect(fits([t([-11])], f)).toBe(false);
    expect(fits([t([0, 500], { visible: "legendonly" })], f)).toBe(true); // hidden: not drawn
    expect(fits([t([5], { yaxis: "y2" })], f)).toBe(true); // a fixed range (λ lanes) clips
    expect(fits([t([5], { yaxis: "y3" })], f)).toBe(false);
    expect(axesUsed([t([1]), t([1], { yaxis: "y2" }), t([2])])).toEqual(["y", "y2"]);
  });

  it("tells traces apart by name, axis, visibility and style, not by data", () => {
    const a = [{ name: "ω J1", x: [0], y: [1], line: { color: "#1f77b4" } }];
    const b = [{ name: "ω J1", x: [0, 1], y: [5, 6], line: { color: "#1f77b4" } }];
    expect(traceSignature(a)).toBe(traceSignature(b));
    expect(traceSignature(a)).not.toBe(traceSignature([{ ...a[0]!, visible: "legendonly" }]));
    expect(traceSignature(a)).not.toBe(traceSignature([{ ...a[0]!, line: { color: "#ff7f0e" } }]));
    expect(traceSignature(a)).not.toBe(traceSignature([{ ...a[0]!, yaxis: "y2" }]));
  });

  it("dashes like Plotly", () => {
    expect(dashPattern(undefined, 2)).toEqual([]);
    expect(dashPattern("dot", 1)).toEqual([3, 3]);
    expect(dashPattern("dash", 1)).toEqual([9, 9]);
    expect(dashPattern("dash", 4)).toEqual([12, 12]);
  });
});

describe("binary rows", () => {
  it("decodes little-endian frames and refuses sizes that are not whole rows", () => {
    const buf = new ArrayBuffer(2 * 3 * 8);
    const v = new DataView(buf);
    [0, 1.5, NaN, 0.002, -2, 3e300].forEach((x, i) => v.setFloat64(8 * i, x, true));
    const f = decodeFrame(buf, "f64", 3)!;
    expect(Array.from(f)).toEqual([0, 1.5, NaN, 0.002, -2, 3e300]);
    expect(decodeFrame(buf, "f64", 4)).toBeNull();
    expect(decodeFrame(buf, "json", 3)).toBeNull();
    const f32 = decodeFrame(new Float32Array([0.5, 1, 2, 0.75, 3, 4]).buffer, "f32", 3)!;
    expect(Array.from(f32)).toEqual([0.5, 1, 2, 0.75, 3, 4]);
  });

  it("accumulates frames into the same columns as JSON rows (NaN as null)", () => {
    const a = new RunAccumulator(), b = new RunAccumulator();
    a.header(["omega.J1", "omega.J2"], 1);
    b.header(["omega.J1", "omega.J2"], 1);
    a.rows([0, 0.5], [[1, null], [2, 3]]);
    b.frame(new Float64Array([0, 1, NaN, 0.5, 2, 3]));
    expect(b.data()).toEqual(a.data());
    expect(b.t).toBe(0.5);
    expect(() => b.frame(new Float64Array([1, 2]))).toThrow(/rows of 3/);
  });
});
