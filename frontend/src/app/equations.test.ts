import { describe, expect, it } from "vitest";
import type { Scheme, SRMResponse } from "../api/types";
import { buildEquations, currentLambda, num, signedSum, toLatex } from "./equations";

// the paper's Case 1 with a clutch: two masses, one clutch F1 (J1-J2), a load on J1
const scheme: Scheme = {
  name: "two masses",
  masses: [{ id: "J1", inertia: 0.5 }, { id: "J2", inertia: 2 }],
  devices: [{ id: "F1", kind: "clutch", links: ["J1", "J2"], capacity: 150 }, { id: "E", kind: "spring_damper", links: ["J1", "J2"], stiffness: 1000, damping: 2 }],
  loads: [{ id: "T1", kind: "torque", mass: "J1", torque: 50 }],
  simulation: { t_end: 1 },
};
const srm: SRMResponse = {
  masses: ["J1", "J2"], devices: ["F1", "E"], kinds: ["clutch", "spring_damper"], groups: ["friction", "elastic"],
  A: [[1, 1], [-1, -1]], a_devices: ["F1"], a: [[2.5]],
};

describe("equations of the scheme", () => {
  it("numbers and signed sums", () => {
    expect(num(2)).toBe("2");
    expect(num(2.46153846)).toBe("2.462");
    expect(num(1e-7)).toBe("1\\cdot 10^{-7}");
    expect(signedSum([[1, "a"], [-2, "b"], [0, "c"], [-1, "d"]])).toBe("a - 2\\,b - d");
    expect(signedSum([])).toBe("0");
  });

  it("a_ik (16) symbolic and numeric: a_11 = 1/J_1 + 1/J_2", () => {
    const s = buildEquations(scheme, srm);
    const a = s.find((x) => x.id === "a")!;
    expect(a.equations[0]!.tex).toBe("a_{\\mathrm{F1},\\mathrm{F1}} = \\frac{1}{J_{1}} + \\frac{1}{J_{2}} = 2.5");
  });

  it("(17), (19), (18) and (21)-(22) in the general form", () => {
    const s = buildEquations(scheme, srm);
    const by = (id: string) => s.find((x) => x.id === id)!.equations;
    expect(by("internal")[0]!.tex).toContain("2.5\\,(1-\\lambda_{\\mathrm{F1}})\\,M_{\\mathrm{F1}} = B_{\\mathrm{F1}}");
    expect(by("internal")[0]!.tex).toContain("2\\,M_{(1)} - 0.5\\,M_{(2)} - 2.5\\,\\lambda_{\\mathrm{F1}}\\,M_{F\\,\\mathrm{F1}}");
    expect(by("motion")[0]!.tex).toBe("0.5\\,\\dot\\omega_{1} = M_{(1)} - \\left(M_{M\\,\\mathrm{F1}}\\right), \\qquad M_{(1)} = M_{B\\,\\mathrm{T1}}(t) - M_{Y\\,\\mathrm{E}} - d_{\\mathrm{E}}\\,\\Delta\\omega_{\\mathrm{E}}");
    expect(by("elastic")[0]!.tex).toContain("= 1000\\left(\\omega_{1} - \\omega_{2}\\right)");
    expect(by("logic").map((e) => e.id)).toEqual(["logic-F1", "logic-F1-21", "logic-F1-22"]);
    expect(by("logic")[0]!.tex).toContain("\\Delta\\omega_{\\mathrm{F1}} = \\omega_{1} - \\omega_{2}");
  });

  it("the current λ: a slipping clutch's row of (17) is M = 0 and its lock condition (22) is current", () => {
    const slipping = buildEquations(scheme, srm, { lambda: { F1: 1 } });
    const internal = slipping.find((x) => x.id === "internal")!.equations[0]!;
    expect(internal).toMatchObject({ lambda: 1, current: true });
    expect(internal.tex).toMatch(/^M_\{\\mathrm\{F1\}\} = 0/);
    const logic = slipping.find((x) => x.id === "logic")!.equations;
    expect(logic.filter((e) => e.current).map((e) => e.id)).toEqual(["logic-F1-22"]);
    expect(logic[0]!.tex).toContain("\\colorbox");
    const locked = buildEquations(scheme, srm, { lambda: { F1: 0 } });
    expect(locked.find((x) => x.id === "logic")!.equations.filter((e) => e.current).map((e) => e.id)).toEqual(["logic-F1-21"]);
    expect(locked.find((x) => x.id === "internal")!.equations[0]!.tex).toContain("2.5\\,M_{\\mathrm{F1}} = B_{\\mathrm{F1}}");
  });

  it("copyable LaTeX; λ from the last row of a run", () => {
    const text = toLatex(scheme, buildEquations(scheme, srm));
    expect(text).toContain("\\begin{gather*}");
    expect(text).toContain("a_{ik} = \\sum_j");
    expect(currentLambda({ "lambda.F1": [1, 1, 0, null], "omega.J1": [1] })).toEqual({ F1: 0 });
    expect(currentLambda({ "omega.J1": [1] })).toBeNull();
  });
});
