import { describe, expect, it } from "vitest";
import type { Scheme } from "../api/types";
import { runFailureDiagnostics, namedItems } from "../app/runFailure";
import { historyReducer, initHistory } from "../app/history";
import { draftDiagnostics, pruneDrafts, type Draft } from "./drafts";

const scheme: Scheme = {
  masses: [{ id: "J1", inertia: 1 }, { id: "J2", inertia: 2 }],
  devices: [{ id: "F1", kind: "clutch", links: ["J1", "J2"], capacity: 10 }],
  simulation: { t_end: 1 },
};

describe("unapplied field values", () => {
  const drafts = new Map<string, Draft>([
    ["J2::inertia", { item: "J2", label: "Inertia J", field: "inertia", text: "abc", error: "not a number" }],
    ["(scheme)::t_end", { item: null, label: "End time", field: "t_end", text: "0", error: "must be > 0" }],
    ["GONE::capacity", { item: "GONE", label: "Capacity", field: "capacity", text: "-1", error: "must be ≥ 0" }],
  ]);
  it("are error diagnostics of their item, with the schema path; drafts of deleted items are dropped", () => {
    expect(draftDiagnostics(drafts, scheme)).toEqual([
      { path: "masses[1].inertia", device: "J2", message: 'Inertia J: not a number ("abc" is not applied)', severity: "error" },
      { path: "simulation.t_end", device: null, message: 'End time: must be > 0 ("0" is not applied)', severity: "error" },
    ]);
    const pruned = pruneDrafts(drafts, scheme);
    expect([...pruned.keys()]).toEqual(["J2::inertia", "(scheme)::t_end"]);
    expect(pruneDrafts(pruned, scheme)).toBe(pruned);
  });
});

describe("a failed run", () => {
  it("names the devices of its message, with the time", () => {
    const msg = "the simulation failed: locked devices F1, J2 over-constrain the scheme (a tie-up)";
    expect(namedItems(msg, scheme)).toEqual(["F1", "J2"]);
    const ds = runFailureDiagnostics(msg, 0.125, scheme);
    expect(ds.map((d) => d.device)).toEqual(["F1", "J2"]);
    expect(ds[0]!.message).toBe("the run failed at t = 0.1250 s: locked devices F1, J2 over-constrain the scheme (a tie-up)");
    expect(runFailureDiagnostics("boom", 0, scheme)).toEqual([{ path: "(run)", device: null, message: "the run failed at t = 0.000 s: boom", severity: "error" }]);
  });
});

describe("replacing the scheme", () => {
  it("is one undo step", () => {
    const a: Scheme = { name: "a", simulation: { t_end: 1 } }, b: Scheme = { name: "b", simulation: { t_end: 1 } };
    let h = historyReducer(initHistory(a), { type: "replace", scheme: b });
    expect(h.scheme).toBe(b);
    h = historyReducer(h, { type: "undo" });
    expect(h.scheme).toBe(a);
    h = historyReducer(h, { type: "redo" });
    expect(h.scheme).toBe(b);
  });
});
