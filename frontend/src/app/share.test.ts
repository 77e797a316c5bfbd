import { describe, expect, it } from "vitest";
import type { Scheme } from "../api/types";
import { readFragment, shareFragment, shareUrl } from "./share";

const scheme: Scheme = {
  format: "vsdyn.scheme/1", name: "Lecture 3 — clutch",
  masses: [{ id: "J1", inertia: 0.5, x: 10, y: 20 }, { id: "J2", inertia: 2 }],
  devices: [{ id: "F1", kind: "clutch", links: ["J1", "J2"], capacity: 150 }],
  simulation: { t_end: 2, output_interval: 0.001, rtol: 1e-8 },
};

describe("share by link", () => {
  it("round-trips the scheme through the URL fragment, URL-safe", () => {
    const f = shareFragment(scheme);
    expect(f).toMatch(/^#s=[A-Za-z0-9+\-$]+$/);
    expect(readFragment(f)).toEqual({ scheme, present: false });
    expect(readFragment(shareFragment(scheme, { present: true }))).toEqual({ scheme, present: true });
    expect(shareUrl({ origin: "http://127.0.0.1:8000", pathname: "/" }, scheme)).toBe(`http://127.0.0.1:8000/${f}`);
  });
  it("can leave the run settings out; damaged or foreign fragments are said so", () => {
    const r = readFragment(shareFragment(scheme, { withSimulation: false }));
    expect(r && "scheme" in r && r.scheme.simulation).toEqual({ t_end: 2 });
    expect(readFragment("")).toBeNull();
    expect(readFragment("#other=1")).toBeNull();
    expect(readFragment("#s=%%%")).toMatchObject({ error: expect.stringContaining("damaged") });
  });
});
