// @vitest-environment jsdom
import { cleanup, fireEvent, render, screen } from "@testing-library/react";
import { afterEach, describe, expect, it, vi } from "vitest";
import type { Scheme } from "../api/types";
import { Properties } from "./Properties";

const scheme: Scheme = {
  masses: [{ id: "J1", inertia: 1 }, { id: "J2", inertia: 2 }],
  devices: [{ id: "F1", kind: "clutch", links: ["J1", ""], capacity: 100, engagement: 1 }],
  simulation: { t_end: 2 },
};

afterEach(cleanup);

describe("Properties", () => {
  it("commits valid numbers and says inline what is wrong with the others", () => {
    const onChange = vi.fn();
    render(<Properties scheme={scheme} selected={["F1"]} diagnostics={[]} onChange={onChange} onSelect={() => {}} />);
    const cap = screen.getByTestId("f-capacity") as HTMLInputElement;
    fireEvent.change(cap, { target: { value: "12x" } });
    expect(cap.getAttribute("aria-invalid")).toBe("true");
    expect(onChange).not.toHaveBeenCalled();
    fireEvent.change(cap, { target: { value: "2,5e2" } });
    fireEvent.change(cap, { target: { value: "250" } });
    const [next, key] = onChange.mock.calls.at(-1)!;
    expect(key).toBe("F1.capacity");
    expect((next as Scheme).devices![0]).toMatchObject({ capacity: 250 });
  });

  it("edits a friction table (mu over slip speed) row by row; empty leaves it out", () => {
    const onChange = vi.fn();
    const withMu: Scheme = { ...scheme, devices: [{ ...scheme.devices![0]!, mu_pos: [[0, 0.4]] } as NonNullable<Scheme["devices"]>[number]] };
    render(<Properties scheme={withMu} selected={["F1"]} diagnostics={[]} onChange={onChange} onSelect={() => {}} />);
    const mu = screen.getByTestId("f-mu_pos") as HTMLTextAreaElement;
    expect(mu.value).toBe("0 0.4");
    fireEvent.change(mu, { target: { value: "0 0.5\n10 x" } });
    expect(mu.getAttribute("aria-invalid")).toBe("true");
    expect(onChange).not.toHaveBeenCalled();
    fireEvent.change(mu, { target: { value: "0 0.5\n10 0.3" } });
    expect((onChange.mock.calls.at(-1)![0] as Scheme).devices![0]).toMatchObject({ mu_pos: [[0, 0.5], [10, 0.3]] });
    fireEvent.change(mu, { target: { value: "" } });
    expect((onChange.mock.calls.at(-1)![0] as Scheme).devices![0]).not.toHaveProperty("mu_pos");
  });

  it("a shift trigger is structured data: series, sense, value", () => {
    const onChange = vi.fn();
    render(<Properties scheme={scheme} selected={["F1"]} diagnostics={[]} onChange={onChange} onSelect={() => {}} />);
    fireEvent.change(screen.getByTestId("f-trigger-on"), { target: { value: "on" } });
    expect((onChange.mock.calls.at(-1)![0] as Scheme).devices![0]).toMatchObject({ trigger: { series: "omega.J1", above: 0 } });
  });

  it("edits an existing trigger and removes it", () => {
    const onChange = vi.fn();
    const trig: Scheme = { ...scheme, devices: [{ ...scheme.devices![0]!, trigger: { series: "omega.J1", above: 5 } } as NonNullable<Scheme["devices"]>[number]] };
    render(<Properties scheme={trig} selected={["F1"]} diagnostics={[]} onChange={onChange} onSelect={() => {}} />);
    expect(Array.from((screen.getByTestId("f-trigger-series") as HTMLSelectElement).options).map((o) => o.value)).toEqual(["omega.J1", "omega.J2", "slip.F1"]);
    fireEvent.change(screen.getByTestId("f-trigger-sense"), { target: { value: "below" } });
    expect((onChange.mock.calls.at(-1)![0] as Scheme).devices![0]).toMatchObject({ trigger: { series: "omega.J1", below: 5 } });
    fireEvent.change(screen.getByTestId("f-trigger-ratio"), { target: { value: "omega.J2" } });
    expect((onChange.mock.calls.at(-1)![0] as Scheme).devices![0]).toMatchObject({ trigger: { series: "omega.J1", above: 5, ratio_to: "omega.J2" } });
    fireEvent.change(screen.getByTestId("f-trigger-on"), { target: { value: "off" } });
    expect((onChange.mock.calls.at(-1)![0] as Scheme).devices![0]).not.toHaveProperty("trigger");
  });

  it("shows server diagnostics beside the field they name", () => {
    render(<Properties scheme={scheme} selected={["F1"]} onChange={() => {}} onSelect={() => {}}
      diagnostics={[{ path: "devices[0].links[1]", device: "F1", message: "clutch F1 links to unknown mass ''", severity: "error" }]} />);
    expect(screen.getByText("clutch F1 links to unknown mass ''")).toBeTruthy();
    expect((screen.getByTestId("f-link-1") as HTMLSelectElement).value).toBe("");
  });

  it("edits a signal: switch to a step, preview drawn", () => {
    const onChange = vi.fn();
    render(<Properties scheme={scheme} selected={["F1"]} diagnostics={[]} onChange={onChange} onSelect={() => {}} />);
    fireEvent.click(screen.getByRole("radio", { name: "step" }));
    expect((onChange.mock.calls.at(-1)![0] as Scheme).devices![0]).toMatchObject({ engagement: { step: { time: 1, before: 1, after: 0 } } });
    expect(screen.getByTestId("signal-preview")).toBeTruthy();
  });

  it("refuses a taken id and renames a mass with its references", () => {
    const onChange = vi.fn(), onSelect = vi.fn();
    render(<Properties scheme={scheme} selected={["J1"]} diagnostics={[]} onChange={onChange} onSelect={onSelect} />);
    const id = screen.getByTestId("f-id");
    fireEvent.change(id, { target: { value: "J2" } });
    expect(screen.getByText("this id is taken")).toBeTruthy();
    fireEvent.change(id, { target: { value: "Engine" } });
    expect((onChange.mock.calls.at(-1)![0] as Scheme).devices![0]!.links).toEqual(["Engine", ""]);
    expect(onSelect).toHaveBeenCalledWith("Engine");
  });
});
