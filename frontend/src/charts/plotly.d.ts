// plotly.js-cartesian-dist-min ships no types; the little of its API the charts and the study use.
declare module "plotly.js-cartesian-dist-min" {
  export interface PlotlyHTMLElement extends HTMLDivElement {
    on(event: "plotly_relayout", cb: (e: Record<string, unknown>) => void): void;
    on(event: "plotly_click", cb: (e: { points: { data: { meta?: string }; customdata?: unknown; pointNumber?: number | number[] }[] }) => void): void;
    removeAllListeners?(event: string): void;
  }
  const Plotly: {
    react(el: HTMLElement, data: unknown[], layout: Record<string, unknown>, config?: Record<string, unknown>): Promise<PlotlyHTMLElement>;
    relayout(el: HTMLElement, update: Record<string, unknown>): Promise<PlotlyHTMLElement>;
    purge(el: HTMLElement): void;
    Plots: { resize(el: HTMLElement): void };
  };
  export default Plotly;
}
