import { describe, expect, it } from "vitest";
import type { Scheme } from "../api/types";
import { friendlyMessage, parseSchemeFile } from "./util";

describe("parseSchemeFile", () => {
  it("accepts vsdyn.scheme/1 and says what is wrong otherwise", () => {
    expect(parseSchemeFile('{"simulation": {"t_end": 1}}').format).toBe("vsdyn.scheme/1");
    expect(() => parseSchemeFile("{")).toThrow(/not JSON/);
    expect(() => parseSchemeFile("[]")).toThrow(/JSON object/);
    expect(() => parseSchemeFile('{"format": "x/2", "simulation": {}}')).toThrow(/format/);
    expect(() => parseSchemeFile('{"masses": []}')).toThrow(/simulation/);
  });
});

describe("friendlyMessage", () => {
  const scheme: Scheme = {
    masses: [{ id: "J1", inertia: 1 }],
    devices: [{ id: "D", kind: "differential", links: ["J1", "J1", ""], ratio: 2 }],
    loads: [{ id: "T", kind: "torque", mass: "", torque: 1 }],
    simulation: { t_end: 1 },
  };
  it("names an open link by its label", () => {
    expect(friendlyMessage(scheme, { path: "devices[0].links[2]", device: "D", message: "x", severity: "error" })).toBe("link carrier is not connected");
    expect(friendlyMessage(scheme, { path: "devices[0].links[1]", device: "D", message: "twice", severity: "error" })).toBe("twice");
    expect(friendlyMessage(scheme, { path: "loads[0].mass", device: "T", message: "x", severity: "error" })).toBe("not connected to a mass");
  });
});

import { fmtCell, gearEnds, groupColumns } from "./SrmView";

describe("SRM and gear helpers", () => {
  it("formats cells as the paper's table and groups columns", () => {
    expect([fmtCell(0), fmtCell(1), fmtCell(-2.4615384), fmtCell(1e-12 + 3)]).toEqual(["", "1", "-2.462", "3"]);
    expect(groupColumns({ devices: ["E", "F1", "D"], groups: ["elastic", "friction", "rigid"] })).toEqual([
      { group: "friction", cols: [1] }, { group: "rigid", cols: [2] }, { group: "elastic", cols: [0] },
    ]);
  });
  it("guesses the gearbox ends from the differentials", () => {
    const s: Scheme = {
      masses: ["J4", "J5", "J7", "J8", "J9"].map((id) => ({ id, inertia: 1 })),
      devices: [
        { id: "D1", kind: "differential", links: ["J4", "J5", "J7"], ratio: -0.8 },
        { id: "D3", kind: "differential", links: ["J7", "J8", "J9"], ratio: -2.46 },
      ],
      simulation: { t_end: 1 },
    };
    expect(gearEnds(s)).toEqual({ input: "J4", output: "J9" });
    expect(gearEnds({ ...s, devices: [] })).toEqual({ input: "J4", output: "J9" });
  });
});
