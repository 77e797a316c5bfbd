// Share by link: the scheme (with its simulation settings) compressed into the URL fragment, so a
// teacher can hand out a link that opens the same scheme. Nothing is stored on the server, and the
// fragment is never sent to it.
import { compressToEncodedURIComponent, decompressFromEncodedURIComponent } from "lz-string";
import type { Scheme } from "../api/types";
import { parseSchemeFile } from "./util";

export interface ShareOptions { present?: boolean; withSimulation?: boolean }

/** The fragment `#s=…[&view=present]` for a scheme. Without the simulation settings the link
 * carries only the required end time. */
export function shareFragment(scheme: Scheme, opts: ShareOptions = {}): string {
  const s: Scheme = opts.withSimulation === false ? { ...scheme, simulation: { t_end: scheme.simulation.t_end } } : scheme;
  return `#s=${compressToEncodedURIComponent(JSON.stringify(s))}${opts.present ? "&view=present" : ""}`;
}

export function shareUrl(loc: Pick<Location, "origin" | "pathname">, scheme: Scheme, opts: ShareOptions = {}): string {
  return `${loc.origin}${loc.pathname}${shareFragment(scheme, opts)}`;
}

export type Shared = { scheme: Scheme; present: boolean } | { error: string };

/** Read a fragment; null when it carries no scheme. */
export function readFragment(hash: string): Shared | null {
  const params = new URLSearchParams(hash.replace(/^#/, ""));
  const data = params.get("s");
  if (data === null) return null;
  const text = decompressFromEncodedURIComponent(data);
  if (!text) return { error: "the link is damaged: its scheme cannot be read" };
  try {
    return { scheme: parseSchemeFile(text), present: params.get("view") === "present" };
  } catch (e) {
    return { error: `the link's scheme is not valid: ${(e as Error).message}` };
  }
}
