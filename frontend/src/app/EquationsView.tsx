// Classroom mode: the equations of the drawn scheme, rendered with KaTeX (loaded when the tab is
// first opened), updated as the scheme is edited, the current state λ highlighted during a run,
// and the whole set copyable as LaTeX.
import { useEffect, useMemo, useState, type ReactElement } from "react";
import { api, ApiError } from "../api/client";
import type { Scheme, SRMResponse } from "../api/types";
import { buildEquations, toLatex } from "./equations";

type Katex = typeof import("katex").default;
let katexPromise: Promise<Katex> | null = null;
function loadKatex(): Promise<Katex> {
  katexPromise ??= Promise.all([import("katex"), import("katex/dist/katex.min.css")]).then(([m]) => m.default);
  return katexPromise;
}

function Tex({ katex, tex, display = true }: { katex: Katex; tex: string; display?: boolean }): ReactElement {
  const html = useMemo(() => katex.renderToString(tex, { displayMode: display, throwOnError: false, output: "htmlAndMathml" }), [katex, tex, display]);
  return <span className="tex" dangerouslySetInnerHTML={{ __html: html }} />;
}

interface Props { scheme: Scheme; valid: boolean; lambda: Record<string, number> | null; lambdaTime: number | null; onNotice: (s: string) => void }

export function EquationsView({ scheme, valid, lambda, lambdaTime, onNotice }: Props): ReactElement {
  const [katex, setKatex] = useState<Katex | null>(null);
  const [srm, setSrm] = useState<SRMResponse | null>(null);
  const [srmScheme, setSrmScheme] = useState<Scheme | null>(null);
  const [error, setError] = useState<string | null>(null);
  useEffect(() => { loadKatex().then(setKatex, (e: unknown) => setError(`Could not load KaTeX: ${String(e)}`)); }, []);
  useEffect(() => {
    if (!valid) { setError("The scheme has errors: fix them to see its equations."); return; }
    let live = true;
    const t = setTimeout(() => {
      api.srm(scheme).then((r) => { if (live) { setSrm(r); setSrmScheme(scheme); setError(null); } }, (e: unknown) => { if (live) setError(e instanceof ApiError ? e.message : String(e)); });
    }, 250);
    return () => { live = false; clearTimeout(t); };
  }, [scheme, valid]);
  const sections = useMemo(() => (srm && srmScheme ? buildEquations(srmScheme, srm, { lambda }) : []), [srm, srmScheme, lambda]);
  const latex = useMemo(() => (srmScheme ? toLatex(srmScheme, sections) : ""), [srmScheme, sections]);
  if (error) return <p className="muted" data-testid="eq-error">{error}</p>;
  if (!katex || !srm) return <p className="muted">Preparing the equations…</p>;
  const copy = () => {
    const done = () => onNotice("The equations are copied as LaTeX.");
    if (navigator.clipboard?.writeText) navigator.clipboard.writeText(latex).then(done, () => { selectLatex(); onNotice("Copy was refused: the LaTeX is selected, press Ctrl+C."); });
    else { selectLatex(); onNotice("The LaTeX is selected: press Ctrl+C."); }
  };
  return (
    <div className="equations" data-testid="equations">
      <div className="row">
        <button onClick={copy} data-testid="eq-copy">Copy as LaTeX</button>
        {lambda
          ? <span data-testid="eq-state">State λ at t = {lambdaTime?.toPrecision(4) ?? "?"} s: {Object.entries(lambda).map(([d, v]) => `${d} ${v >= 0.5 ? "slipping" : "locked"}`).join(", ")} (highlighted)</span>
          : <span className="muted small">Run the scheme to see its current state λ highlighted.</span>}
      </div>
      {sections.map((s) => (
        <section key={s.id} className="eq-section" data-testid={`eq-${s.id}`}>
          <h4>{s.title}</h4>
          <div className="eq-general"><Tex katex={katex} tex={s.general} /></div>
          {s.equations.map((e) => (
            <div key={e.id} className={`eq${e.current ? " eq-current" : ""}`} data-testid={`eq-${e.id}`} data-lambda={e.lambda ?? ""} data-current={e.current ? "true" : "false"}>
              <Tex katex={katex} tex={e.tex} />
            </div>
          ))}
        </section>
      ))}
      <details>
        <summary>LaTeX source</summary>
        <textarea readOnly className="eq-latex" data-testid="eq-latex" value={latex} rows={10} />
      </details>
    </div>
  );
}

function selectLatex(): void {
  const el = document.querySelector<HTMLTextAreaElement>("[data-testid='eq-latex']");
  const details = el?.closest("details");
  if (details) details.open = true;
  el?.focus(); el?.select();
}
