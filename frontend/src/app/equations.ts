// The equations of the drawn scheme in the paper's notation, as LaTeX (classroom mode): the SRM,
// the constants a_ik (16), the algebraic equations (17) of the rigid and locked devices, the
// equations of motion (19) of the masses, the elastic moments (18) and the logical equations
// (21)-(22) of each clutch (METHOD §2-§4). Built on the client from POST /api/srm (A, a_ik).
import type { Scheme, SRMResponse } from "../api/types";

export interface Equation {
  id: string;
  tex: string;
  /** a friction device's state now: 0 locked, 1 slipping (or open); undefined when unknown */
  lambda?: number;
  /** the line that applies in the current state λ */
  current?: boolean;
}

export interface Section {
  id: "srm" | "a" | "internal" | "motion" | "elastic" | "logic";
  title: string;
  /** the general form, as printed in the paper */
  general: string;
  equations: Equation[];
}

/** `J4` -> `4` (the paper's J_4, ω_4); any other id in roman type. */
export function massSub(id: string): string {
  const m = /^J(\d+)$/.exec(id);
  return m ? m[1]! : `\\mathrm{${tex(id)}}`;
}
/** A device id as a subscript, in roman type. */
export const devSub = (id: string): string => `\\mathrm{${tex(id)}}`;
/** Escape an id for LaTeX (ids are letters, digits and _). */
export const tex = (s: string): string => s.replace(/[\\{}$&#%^~]/g, "").replace(/_/g, "\\_");

/** A number as LaTeX: integers plain, others to 4 significant digits, exponents as ·10^n. */
export function num(v: number): string {
  if (Number.isInteger(v) || Math.abs(v - Math.round(v)) < 1e-9 * Math.max(1, Math.abs(v))) return String(Math.round(v));
  const s = String(+v.toPrecision(4));
  const e = /^(-?[\d.]+)e([+-]\d+)$/.exec(s);
  return e ? `${e[1]}\\cdot 10^{${Number(e[2])}}` : s;
}

/** A signed sum of terms `coefficient · symbol`: `M_a - 2 M_b + 0.5 M_c`; "0" when empty. */
export function signedSum(terms: [number, string][]): string {
  const parts: string[] = [];
  for (const [c, sym] of terms) {
    if (c === 0) continue;
    const mag = Math.abs(c);
    const body = mag === 1 && sym ? sym : sym ? `${num(mag)}\\,${sym}` : num(mag);
    parts.push(parts.length === 0 ? (c < 0 ? `-${body}` : body) : c < 0 ? ` - ${body}` : ` + ${body}`);
  }
  return parts.length ? parts.join("") : "0";
}

const J = (m: string) => `J_{${massSub(m)}}`;
const W = (m: string) => `\\omega_{${massSub(m)}}`;
const Wdot = (m: string) => `\\dot\\omega_{${massSub(m)}}`;
const M = (d: string) => `M_{${devSub(d)}}`;
const MF = (d: string) => `M_{F\\,${devSub(d)}}`;
const MM = (d: string) => `M_{M\\,${devSub(d)}}`;
const MY = (d: string) => `M_{Y\\,${devSub(d)}}`;
const L = (d: string) => `\\lambda_{${devSub(d)}}`;
const DW = (d: string) => `\\Delta\\omega_{${devSub(d)}}`;
const Mj = (m: string) => `M_{(${massSub(m)})}`;

/** Highlight a piece of LaTeX (the current state). */
export const mark = (s: string): string => `\\colorbox{#fde68a}{$${s}$}`;

export interface BuildOptions {
  /** λ of each friction device now (from a run); absent: the general form with λ symbols */
  lambda?: Readonly<Record<string, number>> | null;
}

export function buildEquations(scheme: Scheme, srm: SRMResponse, opts: BuildOptions = {}): Section[] {
  const { masses, devices, groups, A } = srm;
  const lam = opts.lambda ?? null;
  const inertia = new Map((scheme.masses ?? []).map((m) => [m.id, m.inertia]));
  const kindOf = new Map((scheme.devices ?? []).map((d) => [d.id, d.kind]));
  const col = (d: string) => devices.indexOf(d);
  const a = (j: number, k: number) => A[j]?.[k] ?? 0;
  const friction = devices.filter((_, k) => groups[k] === "friction");
  const elastic = devices.filter((_, k) => groups[k] === "elastic");
  const isFriction = new Set(friction);
  const relSpeed = (d: string) => signedSum(masses.map((m, j) => [a(j, col(d)), W(m)] as [number, string]));

  // --- SRM ---
  const head = devices.map((d) => devSub(d)).join(" & ");
  const rows = masses.map((m, j) => `${J(m)} & ${devices.map((_, k) => (a(j, k) === 0 ? "" : num(a(j, k)))).join(" & ")}`);
  const srmTex = `A = \\begin{array}{c|${"c".repeat(devices.length)}} & ${head} \\\\ \\hline ${rows.join(" \\\\ ")} \\end{array}`;

  // --- a_ik (16) ---
  const aDev = srm.a_devices;
  const aEqs: Equation[] = [];
  for (let i = 0; i < aDev.length; i++) {
    for (let k = i; k < aDev.length; k++) {
      const v = srm.a[i]?.[k] ?? 0;
      if (v === 0) continue;
      const ci = col(aDev[i]!), ck = col(aDev[k]!);
      const terms = masses.map((m, j) => [a(j, ci) * a(j, ck), `\\frac{1}{${J(m)}}`] as [number, string]).filter(([c]) => c !== 0);
      const symbolic = terms.map(([c, s]) => [c, s.replace("\\frac{1}", Math.abs(c) === 1 ? "\\frac{1}" : `\\frac{${num(Math.abs(c))}}`)] as [number, string])
        .map(([c, s]) => [Math.sign(c), s] as [number, string]);
      aEqs.push({ id: `a-${aDev[i]}-${aDev[k]}`, tex: `a_{${devSub(aDev[i]!)},${devSub(aDev[k]!)}} = ${signedSum(symbolic)} = ${num(v)}` });
    }
  }
  const aMatrix = aDev.length
    ? `a = \\begin{pmatrix} ${aDev.map((_, i) => aDev.map((__, k) => num(srm.a[i]?.[k] ?? 0)).join(" & ")).join(" \\\\ ")} \\end{pmatrix}`
    : "";
  if (aMatrix) aEqs.push({ id: "a-matrix", tex: aMatrix });

  // --- (17) internal moments ---
  const internal: Equation[] = aDev.map((di, i) => {
    const fr = isFriction.has(di);
    const state = fr && lam ? lam[di] : undefined;
    if (state !== undefined && state >= 0.5) {
      // slipping: the row is replaced by M_i = 0 (the paper: take B_i = 0 at once)
      return { id: `int-${di}`, tex: `${M(di)} = 0 \\quad (${L(di)} = 1:\\ \\text{slipping, } ${MM(di)} = ${MF(di)})`, lambda: state, current: true };
    }
    const lhs = signedSum(aDev.map((dk, k) => {
      const c = srm.a[i]?.[k] ?? 0;
      const slipping = lam && isFriction.has(dk) && (lam[dk] ?? 0) >= 0.5;
      if (slipping) return [0, ""] as [number, string];
      const sym = isFriction.has(dk) && !lam ? `(1-${L(dk)})\\,${M(dk)}` : M(dk);
      return [c, sym] as [number, string];
    }));
    const ci = col(di);
    const bTerms: [number, string][] = masses.map((m, j) => [a(j, ci) / (inertia.get(m) ?? 1), Mj(m)] as [number, string]);
    for (const dk of friction) {
      const k = aDev.indexOf(dk);
      const c = srm.a[i]?.[k] ?? 0;
      if (c === 0) continue;
      if (!lam) bTerms.push([-c, `${L(dk)}\\,${MF(dk)}`]);
      else if ((lam[dk] ?? 0) >= 0.5) bTerms.push([-c, MF(dk)]);
    }
    const eq: Equation = { id: `int-${di}`, tex: `${lhs} = B_{${devSub(di)}} = ${signedSum(bTerms)}` };
    if (state !== undefined) { eq.lambda = state; eq.current = true; }
    return eq;
  });

  // --- (19) motion of each mass, with M_(j) ---
  const motion: Equation[] = masses.map((m, j) => {
    const rigid = signedSum(devices.map((d, k) => [groups[k] === "elastic" ? 0 : a(j, k), MM(d)] as [number, string]));
    const own: [number, string][] = [];
    for (const l of scheme.loads ?? []) if (l.mass === m) own.push([1, l.kind === "torque" ? `M_{B\\,${devSub(l.id)}}(t)` : `M_{B\\,${devSub(l.id)}}(${W(m)}, t)`]);
    for (const e of elastic) {
      const c = a(j, col(e));
      if (c === 0) continue;
      own.push([-c, MY(e)]);
      const dev = (scheme.devices ?? []).find((d) => d.id === e);
      if (dev && dev.kind === "spring_damper" && (dev.damping ?? 0) > 0) own.push([-c, `d_{${devSub(e)}}\\,${DW(e)}`]);
    }
    for (const d of scheme.devices ?? []) {
      if (d.kind === "damper" && d.links[0] === m) own.push([-1, `d_{${devSub(d.id)}}\\,${W(m)}`]);
      if (d.kind === "eddy_current_brake" && d.links[0] === m) own.push([-1, `M_{E\\,${devSub(d.id)}}(${W(m)}, T)`]);
      if (d.kind === "torque_converter") {
        if (d.links[0] === m) own.push([-1, `M_{P\\,${devSub(d.id)}}`]);
        if (d.links[1] === m) own.push([1, `M_{T\\,${devSub(d.id)}}`]);
      }
    }
    const rigidPart = rigid === "0" ? "" : ` - \\left(${rigid}\\right)`;
    return { id: `motion-${m}`, tex: `${num(inertia.get(m) ?? 0)}\\,${Wdot(m)} = ${Mj(m)}${rigidPart}, \\qquad ${Mj(m)} = ${signedSum(own)}` };
  });

  // --- (18) elastic moments ---
  const elasticEqs: Equation[] = elastic.map((e) => {
    const dev = (scheme.devices ?? []).find((d) => d.id === e);
    const c = dev && dev.kind === "spring_damper" ? dev.stiffness : undefined;
    return { id: `elastic-${e}`, tex: `\\dot ${MY(e)} = c_{${devSub(e)}}\\,${DW(e)} = ${c !== undefined ? num(c) : `c_{${devSub(e)}}`}\\left(${relSpeed(e)}\\right)` };
  });

  // --- (20)-(22) logic of each friction device ---
  const logic: Equation[] = friction.flatMap((d) => {
    const state = lam ? lam[d] : undefined;
    const kind = kindOf.get(d);
    const dw = `${DW(d)} = ${relSpeed(d)}`;
    const cap = kind === "one_way_clutch" ? "" : `, \\quad ${MF(d)} = M_{F\\,${devSub(d)}}(t)\\,\\operatorname{sign} ${DW(d)}`;
    const lock: Equation = { id: `logic-${d}-21`, tex: `(21)\\quad ${L(d)}: 0 \\to 1 \\ \\text{(unlocks) when}\\ |${M(d)}| > M^{\\mathrm{st}}_{F\\,${devSub(d)}}(t)` };
    const slip: Equation = { id: `logic-${d}-22`, tex: `(22)\\quad ${L(d)}: 1 \\to 0 \\ \\text{(locks) when}\\ ${DW(d)}_{i-1}\\,${DW(d)}_{i} \\le 0` };
    const head: Equation = { id: `logic-${d}`, tex: `${dw}${cap}` };
    if (state !== undefined) {
      head.lambda = state;
      head.tex += `, \\qquad ${mark(`${L(d)} = ${state >= 0.5 ? 1 : 0}`)}\\ \\text{${state >= 0.5 ? "slipping" : "locked"}}`;
      // the transition that is watched in this state
      (state >= 0.5 ? slip : lock).current = true;
      lock.lambda = state; slip.lambda = state;
    }
    return [head, lock, slip];
  });

  return [
    { id: "srm", title: "Structure-distribution matrix (SRM)", general: "\\textstyle\\sum_j A_{jk}\\,\\dot\\omega_j = 0 \\quad \\text{for a rigid or locked device } k", equations: [{ id: "srm-matrix", tex: srmTex }] },
    { id: "a", title: "Constants a_ik (16)", general: "a_{ik} = \\sum_j \\frac{A_{ji}\\,A_{jk}}{J_j}", equations: aEqs },
    { id: "internal", title: "Internal moments (17)", general: "\\sum_k (1-\\lambda_k)\\,a_{ik}\\,M_k = B_i, \\quad B_i = \\sum_j \\frac{A_{ji}}{J_j} M_{(j)} - \\sum_{\\text{clutches } k} \\lambda_k\\,a_{ik}\\,M_{Fk}", equations: internal },
    { id: "motion", title: "Equations of motion (19)", general: "J_j\\,\\dot\\omega_j = M_{(j)} - \\sum_{\\text{rigid } k} A_{jk}\\,M_{Mk}, \\quad M_{Mk} = \\begin{cases} M_k & \\lambda_k = 0 \\\\ M_{Fk} & \\lambda_k = 1 \\end{cases}", equations: motion },
    { id: "elastic", title: "Elastic moments (18)", general: "\\dot M_{Yl} = c_l \\sum_j A_{jl}\\,\\omega_j", equations: elasticEqs },
    { id: "logic", title: "Logical equations (21)–(22)", general: "\\Delta\\omega_k = \\sum_j A_{jk}\\,\\omega_j; \\quad \\lambda_k = 0 \\text{ locked}, \\ \\lambda_k = 1 \\text{ slipping}", equations: logic },
  ].filter((s) => s.equations.length > 0) as Section[];
}

/** The whole set as a LaTeX document body (amsmath), to copy into lecture notes. */
export function toLatex(scheme: Scheme, sections: Section[]): string {
  const lines = [`% VSDyn: equations of "${(scheme.name ?? "scheme").replace(/[%\\]/g, "")}" (method of internal moments)`];
  for (const s of sections) {
    lines.push(`\\subsection*{${s.title.replace(/_/g, "\\_")}}`, `\\[ ${s.general} \\]`, "\\begin{gather*}");
    lines.push(s.equations.map((e) => e.tex).join(" \\\\\n"));
    lines.push("\\end{gather*}");
  }
  return lines.join("\n") + "\n";
}

/** λ of each friction device at the last streamed row of a run. */
export function currentLambda(series: Record<string, (number | null)[]>): Record<string, number> | null {
  const out: Record<string, number> = {};
  let any = false;
  for (const [name, ys] of Object.entries(series)) {
    if (!name.startsWith("lambda.")) continue;
    for (let i = ys.length - 1; i >= 0; i--) { const v = ys[i]; if (v !== null && v !== undefined) { out[name.slice(7)] = v; any = true; break; } }
  }
  return any ? out : null;
}
