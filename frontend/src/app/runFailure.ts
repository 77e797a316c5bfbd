// A run that failed on the server (e.g. a step size underflow) as problems: one per item the
// message names, so that each is outlined on the canvas, with the simulated time of the failure.
import type { Diagnostic, Scheme } from "../api/types";

/** Ids of the scheme's items named in a message (whole words), devices first. */
export function namedItems(message: string, scheme: Scheme): string[] {
  const ids = [...(scheme.devices ?? []), ...(scheme.masses ?? []), ...(scheme.loads ?? [])].map((x) => x.id);
  const words = new Set(message.split(/[^A-Za-z0-9_]+/));
  return ids.filter((id) => words.has(id));
}

export function runFailureDiagnostics(message: string, t: number, scheme: Scheme): Diagnostic[] {
  const text = `the run failed at t = ${t.toPrecision(4)} s: ${message.replace(/^the simulation failed: /, "")}`;
  const items = namedItems(message, scheme);
  if (!items.length) return [{ path: "(run)", device: null, message: text, severity: "error" }];
  return items.map((id) => ({ path: "(run)", device: id, message: text, severity: "error" }));
}
