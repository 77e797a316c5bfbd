import { describe, expect, it } from "vitest";
import type { Scheme } from "../api/types";
import { emptyScheme, newDevice, newMass } from "../scheme/catalog";
import {
  connect, disconnect, duplicate, extract, fixPositions, graphToScheme, itemOfPath, massHeight,
  moveItems, removeItems, replaceItem, schemeToGraph,
} from "./graph";

const case3: Scheme = {
  format: "vsdyn.scheme/1",
  name: "Case 3",
  masses: [
    { id: "J1", inertia: 0.5, omega0: 100 }, { id: "J2", inertia: 1 }, { id: "J3", inertia: 2 }, { id: "J4", inertia: 3 },
  ],
  devices: [
    { id: "F1", kind: "clutch", links: ["J1", "J2"], capacity: 150, engagement: { table: [[0, 0], [0.1, 1]] } },
    { id: "F2", kind: "brake", links: ["J2"], capacity: 50 },
    { id: "D", kind: "differential", links: ["J1", "J2", "J3"], ratio: -2 },
    { id: "E", kind: "spring_damper", links: ["J3", "J4"], stiffness: 1000, damping: 2 },
  ],
  loads: [{ id: "T1", kind: "torque", mass: "J1", torque: 50 }],
  simulation: { t_end: 1 },
};

describe("schemeToGraph", () => {
  it("makes a node per item and an edge per link", () => {
    const g = schemeToGraph(case3);
    expect(g.nodes.map((n) => n.id)).toEqual(["J1", "J2", "J3", "J4", "F1", "F2", "D", "E", "T1"]);
    expect(g.edges).toHaveLength(2 + 1 + 3 + 2 + 1);
    const d = g.edges.filter((e) => e.source === "D");
    expect(d.map((e) => [e.sourceHandle, e.target, e.data.label])).toEqual([
      ["l0", "J1", "1"], ["l1", "J2", "2"], ["l2", "J3", "carrier"],
    ]);
    expect(g.edges.find((e) => e.source === "T1")).toMatchObject({ target: "J1", targetHandle: "B" });
  });

  it("lays out items without positions and keeps given ones", () => {
    const s = { ...case3, masses: case3.masses!.map((m, i) => (i === 0 ? { ...m, x: 7, y: 9 } : m)) };
    const g = schemeToGraph(s);
    expect(g.nodes[0]!.position).toEqual({ x: 7, y: 9 });
    const positions = new Set(g.nodes.map((n) => `${n.position.x},${n.position.y}`));
    expect(positions.size).toBe(g.nodes.length);
  });

  it("drops edges to unknown or empty masses", () => {
    const s: Scheme = { ...emptyScheme(), masses: [{ id: "J1", inertia: 1 }], devices: [{ id: "S", kind: "shaft", links: ["J1", ""] }] };
    expect(schemeToGraph(s).edges.map((e) => e.id)).toEqual(["S:0"]);
  });
});

describe("graphToScheme", () => {
  it("round-trips a scheme (positions made explicit)", () => {
    const fixed = fixPositions(case3);
    const g = schemeToGraph(fixed);
    expect(graphToScheme(g.nodes, g.edges, fixed)).toEqual(fixed);
  });
});

describe("edits", () => {
  it("connects a device link to a mass from either end", () => {
    let s: Scheme = { ...emptyScheme(), masses: [{ id: "J1", inertia: 1 }, { id: "J2", inertia: 1 }] };
    s = { ...s, devices: [newDevice(s, "clutch")] };
    s = connect(s, { source: "F1", sourceHandle: "l1", target: "J2", targetHandle: "L" })!;
    s = connect(s, { source: "J1", sourceHandle: "R", target: "F1", targetHandle: "l0" })!;
    expect(s.devices![0]!.links).toEqual(["J1", "J2"]);
    expect(connect(s, { source: "F1", sourceHandle: "l5", target: "J1" })).toBeNull();
    expect(connect(s, { source: "J1", target: "J2" })).toBeNull();
    s = disconnect(s, "F1:0");
    expect(s.devices![0]!.links).toEqual(["", "J2"]);
  });

  it("removing a mass empties the links to it", () => {
    const s = removeItems(case3, ["J2", "E"]);
    expect(s.masses!.map((m) => m.id)).toEqual(["J1", "J3", "J4"]);
    expect(s.devices!.map((d) => [d.id, d.links])).toEqual([["F1", ["J1", ""]], ["F2", [""]], ["D", ["J1", "", "J3"]]]);
  });

  it("renaming a mass updates references", () => {
    const s = replaceItem(case3, "J1", { id: "Engine", inertia: 0.5 });
    expect(s.devices![0]!.links[0]).toBe("Engine");
    expect(s.loads![0]!.mass).toBe("Engine");
  });

  it("moves and duplicates", () => {
    const moved = moveItems(case3, new Map([["J1", { x: 10.4, y: 20.6 }]]));
    expect(moved.masses![0]).toMatchObject({ x: 10, y: 21 });
    const clip = extract(fixPositions(case3), new Set(["J1", "J2", "F1"]));
    const { scheme, ids } = duplicate(case3, clip);
    expect(ids).toEqual(["J5", "J6", "F3"]);
    expect(scheme.devices!.at(-1)!.links).toEqual(["J5", "J6"]);
  });

  it("maps diagnostic paths to items", () => {
    expect(itemOfPath(case3, "devices[2].links[1]")).toBe("D");
    expect(itemOfPath(case3, "masses[0].inertia")).toBe("J1");
    expect(itemOfPath(case3, "simulation.t_end")).toBeNull();
  });

  it("new items get fresh ids and bar heights grow with inertia", () => {
    const s = { ...emptyScheme(), masses: [newMass(emptyScheme())] };
    expect(newMass(s).id).toBe("J2");
    expect(massHeight(0.01)).toBeLessThan(massHeight(1));
    expect(massHeight(1)).toBeLessThan(massHeight(1000));
    expect(massHeight(1e-9)).toBe(26);
  });
});
