import { describe, expect, it } from "vitest";
import type { Scheme } from "../api/types";
import { AUTOSAVE_KEY, historyReducer, initHistory, loadAutosave, writeAutosave } from "./history";

const s = (name: string): Scheme => ({ name, simulation: { t_end: 1 } });

describe("history", () => {
  it("undo and redo", () => {
    let h = initHistory(s("a"));
    h = historyReducer(h, { type: "edit", scheme: s("b") });
    h = historyReducer(h, { type: "edit", scheme: s("c") });
    h = historyReducer(h, { type: "undo" });
    expect(h.scheme.name).toBe("b");
    h = historyReducer(h, { type: "undo" });
    h = historyReducer(h, { type: "undo" });
    expect(h.scheme.name).toBe("a");
    h = historyReducer(h, { type: "redo" });
    expect(h.scheme.name).toBe("b");
    h = historyReducer(h, { type: "edit", scheme: s("d") });
    expect(h.future).toEqual([]);
  });

  it("coalesces a drag into one step until sealed", () => {
    let h = initHistory(s("a"));
    for (const n of ["b", "c", "d"]) h = historyReducer(h, { type: "edit", scheme: s(n), coalesce: "drag" });
    h = historyReducer(h, { type: "seal" });
    h = historyReducer(h, { type: "edit", scheme: s("e"), coalesce: "drag" });
    expect(h.past.map((x) => x.name)).toEqual(["a", "d"]);
  });
});

describe("autosave", () => {
  it("writes and reads back; ignores junk", () => {
    const store = new Map<string, string>();
    const storage = { getItem: (k: string) => store.get(k) ?? null, setItem: (k: string, v: string) => void store.set(k, v) };
    expect(loadAutosave(storage)).toBeNull();
    writeAutosave({ scheme: s("x"), serverId: 3, serverVersion: 2 }, storage);
    expect(loadAutosave(storage)).toEqual({ scheme: s("x"), serverId: 3, serverVersion: 2 });
    store.set(AUTOSAVE_KEY, "{not json");
    expect(loadAutosave(storage)).toBeNull();
  });
});
