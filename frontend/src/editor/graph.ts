// Scheme <-> graph. The scheme is the single source of truth in the editor: nodes and edges are
// derived from it (schemeToGraph) and user gestures become scheme edits (the functions below).
// Masses, devices and loads are nodes; an edge joins a device link (or a load) to a mass.
import type { Device, Load, Mass, Scheme } from "../api/types";
import { DEVICE_KINDS, allIds } from "../scheme/catalog";
import { renameRefs } from "../scheme/refs";

export type ItemKind = "mass" | "device" | "load";

export interface MassData { [k: string]: unknown; errors?: string[]; kind: "mass"; item: Mass }
export interface DeviceData { [k: string]: unknown; errors?: string[]; kind: "device"; item: Device }
export interface LoadData { [k: string]: unknown; errors?: string[]; kind: "load"; item: Load }
export type NodeData = MassData | DeviceData | LoadData;

export interface GraphNode {
  id: string;
  type: ItemKind;
  position: { x: number; y: number };
  data: NodeData;
}

export interface GraphEdge {
  id: string;
  source: string;
  sourceHandle: string;
  target: string;
  targetHandle: string;
  data: { link: number | "mass"; label: string };
}

export const MASS_SPACING = 220;

/** Bar height of a mass: grows with log10 of the inertia, bounded so that every mass is visible. */
export function massHeight(inertia: number): number {
  const h = 64 + 18 * Math.log10(Math.max(inertia, 1e-12));
  return Math.round(Math.min(150, Math.max(26, h)));
}

export const linkHandle = (i: number): string => `l${i}`;
export const parseLinkHandle = (h: string | null | undefined): number | null => {
  const m = /^l(\d+)$/.exec(h ?? "");
  return m ? Number(m[1]) : null;
};
export const LOAD_HANDLE = "m";

/** Positions for items without x/y: masses along a line, devices above between their masses, loads below. */
export function layout(scheme: Scheme): Map<string, { x: number; y: number }> {
  const pos = new Map<string, { x: number; y: number }>();
  const masses = scheme.masses ?? [];
  masses.forEach((m, i) => pos.set(m.id, { x: m.x ?? i * MASS_SPACING, y: m.y ?? 0 }));
  const lanes = new Map<number, number>();
  for (const d of scheme.devices ?? []) {
    if (d.x != null && d.y != null) { pos.set(d.id, { x: d.x, y: d.y }); continue; }
    const xs = d.links.map((l) => pos.get(l)).filter((p): p is { x: number; y: number } => !!p);
    let x = xs.length ? xs.reduce((s, p) => s + p.x, 0) / xs.length : 0;
    if (xs.length === 1) x += MASS_SPACING / 2.6;
    const bucket = Math.round(x / 40);
    const lane = lanes.get(bucket) ?? 0;
    lanes.set(bucket, lane + 1);
    const y0 = xs.length ? Math.min(...xs.map((p) => p.y)) : 0;
    pos.set(d.id, { x: x - 30, y: y0 - 130 - 110 * lane + (xs.length === 1 ? 260 + 220 * lane : 0) });
  }
  for (const l of scheme.loads ?? []) {
    if (l.x != null && l.y != null) { pos.set(l.id, { x: l.x, y: l.y }); continue; }
    const p = pos.get(l.mass) ?? { x: 0, y: 0 };
    pos.set(l.id, { x: p.x - 20, y: p.y + 190 });
  }
  return pos;
}

/** Nodes and edges of a scheme. Edges to unknown masses are dropped (validation reports them). */
export function schemeToGraph(scheme: Scheme): { nodes: GraphNode[]; edges: GraphEdge[] } {
  const pos = layout(scheme);
  const massIds = new Set((scheme.masses ?? []).map((m) => m.id));
  const nodes: GraphNode[] = [];
  const edges: GraphEdge[] = [];
  for (const m of scheme.masses ?? []) nodes.push({ id: m.id, type: "mass", position: pos.get(m.id)!, data: { kind: "mass", item: m } });
  for (const d of scheme.devices ?? []) {
    const p = pos.get(d.id)!;
    nodes.push({ id: d.id, type: "device", position: p, data: { kind: "device", item: d } });
    const names = DEVICE_KINDS[d.kind].links;
    d.links.forEach((massId, i) => {
      if (!massIds.has(massId)) return;
      const mp = pos.get(massId)!;
      edges.push({
        id: `${d.id}:${i}`, source: d.id, sourceHandle: linkHandle(i), target: massId,
        targetHandle: massSide(p, mp), data: { link: i, label: names[i] ?? String(i + 1) },
      });
    });
  }
  for (const l of scheme.loads ?? []) {
    nodes.push({ id: l.id, type: "load", position: pos.get(l.id)!, data: { kind: "load", item: l } });
    if (massIds.has(l.mass))
      edges.push({ id: `${l.id}:mass`, source: l.id, sourceHandle: LOAD_HANDLE, target: l.mass, targetHandle: "B", data: { link: "mass", label: "" } });
  }
  return { nodes, edges };
}

/** Which side handle of a mass an edge from a node at p should enter. */
export function massSide(p: { x: number; y: number }, mass: { x: number; y: number }): "L" | "R" | "B" {
  if (p.y > mass.y + 150 && Math.abs(p.x - mass.x) < 60) return "B";
  return p.x + 30 < mass.x ? "L" : "R";
}

/** The scheme the graph describes (inverse of schemeToGraph): items from node data, links from edges. */
export function graphToScheme(nodes: GraphNode[], edges: GraphEdge[], base: Scheme): Scheme {
  const masses: Mass[] = [], devices: Device[] = [], loads: Load[] = [];
  const byId = new Map<string, Device | Load>();
  for (const n of nodes) {
    const at = { x: Math.round(n.position.x), y: Math.round(n.position.y) };
    if (n.data.kind === "mass") masses.push({ ...n.data.item, ...at });
    else if (n.data.kind === "device") {
      const d = { ...n.data.item, ...at, links: DEVICE_KINDS[n.data.item.kind].links.map(() => "") } as Device;
      devices.push(d); byId.set(d.id, d);
    } else {
      const l = { ...n.data.item, ...at, mass: "" } as Load;
      loads.push(l); byId.set(l.id, l);
    }
  }
  for (const e of edges) {
    const item = byId.get(e.source);
    if (!item) continue;
    if ("links" in item) {
      const i = parseLinkHandle(e.sourceHandle);
      if (i !== null && i < item.links.length) item.links[i] = e.target;
    } else item.mass = e.target;
  }
  return { ...base, masses, devices, loads };
}

// --- edits ---------------------------------------------------------------------------------

export interface Connection { source: string | null; sourceHandle?: string | null; target: string | null; targetHandle?: string | null }

/** Connect a device link or a load to a mass. Either end of the gesture may be the mass. */
export function connect(scheme: Scheme, c: Connection): Scheme | null {
  const massIds = new Set((scheme.masses ?? []).map((m) => m.id));
  let from = c.source, handle = c.sourceHandle, mass = c.target;
  if (from && massIds.has(from)) { from = c.target; handle = c.targetHandle; mass = c.source; }
  if (!from || !mass || !massIds.has(mass)) return null;
  const devices = scheme.devices ?? [];
  const di = devices.findIndex((d) => d.id === from);
  if (di >= 0) {
    const i = parseLinkHandle(handle);
    const d = devices[di]!;
    if (i === null || i >= d.links.length) return null;
    const links = [...d.links];
    links[i] = mass;
    return { ...scheme, devices: devices.map((x, k) => (k === di ? ({ ...x, links } as Device) : x)) };
  }
  const loads = scheme.loads ?? [];
  if (loads.some((l) => l.id === from))
    return { ...scheme, loads: loads.map((l) => (l.id === from ? { ...l, mass } : l)) };
  return null;
}

/** Cut an edge: the link (or the load's mass) becomes empty. */
export function disconnect(scheme: Scheme, edgeId: string): Scheme {
  const [owner, part] = edgeId.split(":");
  return {
    ...scheme,
    devices: (scheme.devices ?? []).map((d) => {
      if (d.id !== owner) return d;
      const links = [...d.links];
      links[Number(part)] = "";
      return { ...d, links } as Device;
    }),
    loads: (scheme.loads ?? []).map((l) => (l.id === owner ? { ...l, mass: "" } : l)),
  };
}

/** Remove items; links and loads that pointed at removed masses are left empty. */
export function removeItems(scheme: Scheme, ids: Iterable<string>): Scheme {
  const gone = new Set(ids);
  return {
    ...scheme,
    masses: (scheme.masses ?? []).filter((m) => !gone.has(m.id)),
    devices: (scheme.devices ?? []).filter((d) => !gone.has(d.id)).map((d) =>
      d.links.some((l) => gone.has(l)) ? ({ ...d, links: d.links.map((l) => (gone.has(l) ? "" : l)) } as Device) : d),
    loads: (scheme.loads ?? []).filter((l) => !gone.has(l.id)).map((l) => (gone.has(l.mass) ? { ...l, mass: "" } : l)),
  };
}

export function moveItems(scheme: Scheme, moves: Map<string, { x: number; y: number }>): Scheme {
  const at = <T extends { id: string }>(o: T): T => {
    const p = moves.get(o.id);
    return p ? { ...o, x: Math.round(p.x), y: Math.round(p.y) } : o;
  };
  return { ...scheme, masses: (scheme.masses ?? []).map(at), devices: (scheme.devices ?? []).map(at), loads: (scheme.loads ?? []).map(at) };
}

/** Write the laid-out positions into the scheme so that every item has x, y. */
export function fixPositions(scheme: Scheme): Scheme {
  return moveItems(scheme, layout(scheme));
}

export function findItem(scheme: Scheme, id: string): { kind: ItemKind; item: Mass | Device | Load } | null {
  const m = scheme.masses?.find((x) => x.id === id);
  if (m) return { kind: "mass", item: m };
  const d = scheme.devices?.find((x) => x.id === id);
  if (d) return { kind: "device", item: d };
  const l = scheme.loads?.find((x) => x.id === id);
  if (l) return { kind: "load", item: l };
  return null;
}

/** Replace one item (possibly renaming it: references to a renamed mass, and the sliders of a
 * renamed item, follow). */
export function replaceItem(scheme: Scheme, oldId: string, next: Mass | Device | Load): Scheme {
  const found = findItem(scheme, oldId);
  if (!found) return scheme;
  const rename = next.id !== oldId;
  const ref = (x: string) => (rename && found.kind === "mass" && x === oldId ? next.id : x);
  return {
    ...scheme,
    ...(rename && scheme.sliders ? { sliders: renameRefs(scheme.sliders, oldId, next.id) } : {}),
    masses: (scheme.masses ?? []).map((m) => (m.id === oldId ? (next as Mass) : m)),
    devices: (scheme.devices ?? []).map((d) => (d.id === oldId ? (next as Device) : ({ ...d, links: d.links.map(ref) } as Device))),
    loads: (scheme.loads ?? []).map((l) => (l.id === oldId ? (next as Load) : { ...l, mass: ref(l.mass) })),
  };
}

/** Copy of the given items with fresh ids, shifted; links among copied items follow the copies. */
export function duplicate(scheme: Scheme, clip: Scheme, dx = 40, dy = 40): { scheme: Scheme; ids: string[] } {
  const rename = new Map<string, string>();
  const taken = allIds(scheme);
  const fresh = (id: string) => {
    const prefix = id.replace(/\d+$/, "") || "X";
    let i = 1;
    while (taken.has(`${prefix}${i}`)) i++;
    taken.add(`${prefix}${i}`);
    rename.set(id, `${prefix}${i}`);
  };
  for (const m of clip.masses ?? []) fresh(m.id);
  for (const d of clip.devices ?? []) fresh(d.id);
  for (const l of clip.loads ?? []) fresh(l.id);
  const ref = (x: string) => rename.get(x) ?? x;
  const shift = <T extends { id: string; x?: number | null; y?: number | null }>(o: T): T => ({ ...o, id: rename.get(o.id)!, x: (o.x ?? 0) + dx, y: (o.y ?? 0) + dy });
  const work: Scheme = {
    ...scheme,
    masses: [...(scheme.masses ?? []), ...(clip.masses ?? []).map(shift)],
    devices: [...(scheme.devices ?? []), ...(clip.devices ?? []).map((d) => ({ ...shift(d), links: d.links.map(ref) } as Device))],
    loads: [...(scheme.loads ?? []), ...(clip.loads ?? []).map((l) => ({ ...shift(l), mass: ref(l.mass) }))],
  };
  return { scheme: work, ids: [...rename.values()] };
}

/** The sub-scheme of the given ids (for copy). */
export function extract(scheme: Scheme, ids: Set<string>): Scheme {
  return {
    ...scheme,
    masses: (scheme.masses ?? []).filter((m) => ids.has(m.id)),
    devices: (scheme.devices ?? []).filter((d) => ids.has(d.id)),
    loads: (scheme.loads ?? []).filter((l) => ids.has(l.id)),
  };
}

/** Map a diagnostic path such as `devices[3].links[1]` to the id of the item it names. */
export function itemOfPath(scheme: Scheme, path: string): string | null {
  const m = /^(masses|devices|loads)\[(\d+)\]/.exec(path);
  if (!m) return null;
  const list = (scheme[m[1] as "masses" | "devices" | "loads"] ?? []) as { id: string }[];
  return list[Number(m[2])]?.id ?? null;
}
