// Small pure helpers of the app shell.
import type { Diagnostic, Scheme } from "../api/types";
import { DEVICE_KINDS } from "../scheme/catalog";

/** Check an imported file: a `vsdyn.scheme/1` object with a simulation. */
export function parseSchemeFile(text: string): Scheme {
  let data: unknown;
  try { data = JSON.parse(text); } catch (e) { throw new Error(`not JSON: ${(e as Error).message}`); }
  if (!data || typeof data !== "object" || Array.isArray(data)) throw new Error("a scheme is a JSON object");
  const o = data as Record<string, unknown>;
  if (o.format !== undefined && o.format !== "vsdyn.scheme/1") throw new Error(`format: expected vsdyn.scheme/1, got ${JSON.stringify(o.format)}`);
  if (!o.simulation || typeof o.simulation !== "object") throw new Error("simulation: required (with t_end)");
  return { format: "vsdyn.scheme/1", ...(o as Scheme) };
}

/** A diagnostic as the canvas shows it: an empty link is said to be "not connected". */
export function friendlyMessage(scheme: Scheme, d: Diagnostic): string {
  const m = /^devices\[(\d+)\]\.links\[(\d+)\]$/.exec(d.path);
  if (m) {
    const dev = scheme.devices?.[Number(m[1])];
    if (dev && dev.links[Number(m[2])] === "") return `link ${DEVICE_KINDS[dev.kind].links[Number(m[2])] ?? Number(m[2]) + 1} is not connected`;
  }
  const l = /^loads\[(\d+)\]\.mass$/.exec(d.path);
  if (l && scheme.loads?.[Number(l[1])]?.mass === "") return "not connected to a mass";
  return d.message;
}

