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
