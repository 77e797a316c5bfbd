// A thin typed client of the VSDyn service. Paths and bodies are checked against the generated
// OpenAPI types (schema.d.ts); the WebSocket protocol is not part of OpenAPI and is typed here.
import type { paths } from "./schema";
import type {
  Diagnostic, ErrorBody, ExampleInfo, GearsResponse, ResultEvent, RunInfo, RunRecord, Scheme, SchemeInfo,
  SchemeRecord, SRMResponse, StudyCreated, StudyInfo, StudyResults, StudyRun, ValidateResponse,
} from "./types";
import type { StudyDoc } from "../study/study";

export class ApiError extends Error {
  constructor(readonly status: number, message: string, readonly body: Partial<ErrorBody> | null = null) {
    super(message);
  }
  /** scheme diagnostics the server sent with the error (an invalid scheme), if any */
  get diagnostics(): Diagnostic[] {
    return this.body?.diagnostics ?? [];
  }
}

type Json = Record<string, unknown> | unknown[];

function detailMessage(detail: unknown): string | null {
  if (typeof detail === "string") return detail;
  if (Array.isArray(detail))
    return detail.map((d) => (d && typeof d === "object" && "msg" in d ? String((d as { msg: unknown }).msg) : JSON.stringify(d))).join("; ");
  if (detail && typeof detail === "object" && "message" in detail) return String((detail as { message: unknown }).message);
  return null;
}

async function request<T>(method: string, path: keyof paths | string, body?: Json): Promise<T> {
  const init: RequestInit = { method, headers: { Accept: "application/json" } };
  if (body !== undefined) {
    init.body = JSON.stringify(body);
    init.headers = { ...init.headers, "Content-Type": "application/json" };
  }
  const res = await fetch(path, init);
  const text = await res.text();
  let data: unknown = null;
  try { data = text ? JSON.parse(text) : null; } catch { data = text; }
  if (!res.ok) {
    const body = data && typeof data === "object" && !Array.isArray(data) ? (data as Partial<ErrorBody>) : null;
    const msg = body?.message || detailMessage(body?.detail ?? data) || `${method} ${path}: HTTP ${res.status}`;
    throw new ApiError(res.status, msg, body);
  }
  return data as T;
}

const enc = encodeURIComponent;

export const api = {
  examples: () => request<ExampleInfo[]>("GET", "/api/examples"),
  example: (name: string) => request<Scheme>("GET", `/api/examples/${enc(name)}`),
  validate: (scheme: Scheme) => request<ValidateResponse>("POST", "/api/validate", scheme),
  srm: (scheme: Scheme) => request<SRMResponse>("POST", "/api/srm", scheme),
  gears: (scheme: Scheme, input: string, output: string) => request<GearsResponse>("POST", "/api/gears", { scheme, input, output }),
  listSchemes: () => request<SchemeInfo[]>("GET", "/api/schemes"),
  getScheme: (id: number) => request<SchemeRecord>("GET", `/api/schemes/${enc(id)}`),
  createScheme: (name: string, scheme: Scheme) => request<SchemeRecord>("POST", "/api/schemes", { name, scheme }),
  updateScheme: (id: number, name: string, scheme: Scheme, version: number) =>
    request<SchemeRecord>("PUT", `/api/schemes/${enc(id)}`, { name, scheme, version }),
  deleteScheme: (id: number) => request<unknown>("DELETE", `/api/schemes/${enc(id)}`),
  runs: (schemeId: number) => request<RunInfo[]>("GET", `/api/schemes/${enc(schemeId)}/runs`),
  run: (runId: number) => request<RunRecord>("GET", `/api/runs/${enc(runId)}`),
  runCsvUrl: (runId: number) => `/api/runs/${enc(runId)}.csv`,
  createStudy: (doc: StudyDoc) => request<StudyCreated>("POST", "/api/studies", doc as unknown as Json),
  getStudy: (id: number) => request<StudyInfo>("GET", `/api/studies/${enc(id)}`),
  cancelStudy: (id: number) => request<StudyInfo>("POST", `/api/studies/${enc(id)}/cancel`),
  studyResults: (id: number) => request<StudyResults>("GET", `/api/studies/${enc(id)}/results`),
  studyRun: (id: number, index: number) => request<StudyRun>("GET", `/api/studies/${enc(id)}/runs/${enc(index)}`),
  studyCsvUrl: (id: number) => `/api/studies/${enc(id)}/results.csv`,
};

// --- WebSocket /api/simulate/ws ---------------------------------------------------------------

export type SimMessage =
  | { type: "header"; series: string[]; t_end: number; rows_format?: RowsFormat }
  | { type: "rows"; time: number[]; rows: (number | null)[][] }
  /** a binary rows message (rows_format f32 / f64): per row the time, then the series; NaN where
   * JSON would have null */
  | { type: "frame"; values: Float32Array | Float64Array }
  | ({ type: "event" } & ResultEvent)
  | { type: "progress"; t: number; t_end: number }
  | { type: "summary"; status: string; message?: string; summary?: Record<string, unknown>; events?: ResultEvent[]; run_id?: number | null }
  | { type: "error"; message: string; diagnostics?: Diagnostic[] };

/** How the server sends the rows (docs/api.md): JSON text, or binary frames of float32 / float64. */
export type RowsFormat = "json" | "f32" | "f64";

/** A binary rows frame as numbers; null when its size does not fit whole rows of `width`. */
export function decodeFrame(buf: ArrayBuffer, format: RowsFormat, width: number): Float32Array | Float64Array | null {
  const size = format === "f32" ? 4 : 8;
  if (format === "json" || width < 1 || buf.byteLength % (size * width) !== 0) return null;
  // little-endian on the wire; typed arrays use the platform's order, little-endian everywhere
  // browsers run (checked once below)
  if (!LITTLE_ENDIAN) {
    const v = new DataView(buf), n = buf.byteLength / size;
    const out = size === 4 ? new Float32Array(n) : new Float64Array(n);
    for (let i = 0; i < n; i++) out[i] = size === 4 ? v.getFloat32(4 * i, true) : v.getFloat64(8 * i, true);
    return out;
  }
  return size === 4 ? new Float32Array(buf) : new Float64Array(buf);
}
const LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

export interface SimHandlers {
  onMessage: (m: SimMessage) => void;
  /** the socket closed; `clean` is false when it closed before a summary or error arrived */
  onClose: (clean: boolean, reason: string) => void;
}

export function simulateUrl(loc: Pick<Location, "protocol" | "host"> = window.location): string {
  return `${loc.protocol === "https:" ? "wss:" : "ws:"}//${loc.host}/api/simulate/ws`;
}

// A socket opened ahead of a run (a live slider is pressed or moving), so that the run's first
// message goes out with the input event instead of after the connection and the page's next
// render. The server closes a socket that sends nothing within VSDYN_HEADER_TIMEOUT (10 s): an
// older spare is not used.
const SPARE_MAX_AGE_MS = 8000;
let spare: { ws: WebSocket; born: number } | null = null;

/** Open a socket for the next run, unless one is open or opening. */
export function prepareStream(): void {
  if (spare && performance.now() - spare.born < SPARE_MAX_AGE_MS && spare.ws.readyState <= WebSocket.OPEN) return;
  spare?.ws.close();
  const ws = new WebSocket(simulateUrl());
  const mine = { ws, born: performance.now() };
  ws.onclose = () => { if (spare === mine) spare = null; };
  spare = mine;
}

function takeSpare(): WebSocket | null {
  const s = spare;
  spare = null;
  if (!s) return null;
  if (performance.now() - s.born < SPARE_MAX_AGE_MS && s.ws.readyState <= WebSocket.OPEN) { s.ws.onclose = null; return s.ws; }
  s.ws.close();
  return null;
}

/** Start a streamed run (on the spare socket if there is one). Returns a function that cancels it.
 * `rowsFormat` asks for binary rows (a server that does not know it sends JSON rows: the header
 * says which it sends). */
export function simulateStream(scheme: Scheme, schemeId: number | null, h: SimHandlers, rowsFormat: RowsFormat = "json"): () => void {
  const ws = takeSpare() ?? new WebSocket(simulateUrl());
  ws.binaryType = "arraybuffer";
  let finished = false;
  let format: RowsFormat = "json", width = 0;
  const body: Record<string, unknown> = schemeId ? { scheme, scheme_id: schemeId } : { scheme };
  if (rowsFormat !== "json") body.rows_format = rowsFormat;
  const first = () => ws.send(JSON.stringify(body));
  if (ws.readyState === WebSocket.OPEN) first(); else ws.onopen = first;
  ws.onmessage = (ev) => {
    let m: SimMessage;
    if (ev.data instanceof ArrayBuffer) {
      const values = decodeFrame(ev.data, format, width);
      if (!values) { finished = true; h.onMessage({ type: "error", message: `a binary rows message of ${ev.data.byteLength} bytes does not fit the header (${format}, ${width} columns)` }); ws.close(); return; }
      m = { type: "frame", values };
    } else {
      try { m = JSON.parse(String(ev.data)) as SimMessage; } catch { return; }
      if (m.type === "header") { format = m.rows_format ?? "json"; width = m.series.length + 1; }
    }
    if (m.type === "summary" || m.type === "error") finished = true;
    h.onMessage(m);
  };
  ws.onclose = (ev) => h.onClose(finished, ev.reason || (finished ? "" : "connection closed"));
  return () => {
    if (ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify({ type: "cancel" }));
    else if (ws.readyState === WebSocket.CONNECTING) ws.close();
  };
}
