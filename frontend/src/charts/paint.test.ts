import { afterEach, describe, expect, it, vi } from "vitest";
import { nextPaint, PAINT_WAIT_MS } from "./paint";

describe("nextPaint", () => {
  afterEach(() => { vi.useRealTimers(); });

  it("resolves just after the next frame", async () => {
    vi.useFakeTimers();
    let frame: (() => void) | null = null;
    let resolved = false;
    void nextPaint((cb) => { frame = cb; }).then(() => { resolved = true; });
    await vi.advanceTimersByTimeAsync(10);
    expect(resolved).toBe(false); // no frame yet
    frame!();
    await vi.advanceTimersByTimeAsync(1);
    expect(resolved).toBe(true);
  });

  it("resolves when no frame comes (a hidden or stalled page), so the redraw loop goes on", async () => {
    vi.useFakeTimers();
    let resolved = false;
    void nextPaint(() => undefined).then(() => { resolved = true; });
    await vi.advanceTimersByTimeAsync(PAINT_WAIT_MS - 1);
    expect(resolved).toBe(false);
    await vi.advanceTimersByTimeAsync(2);
    expect(resolved).toBe(true);
  });
});
