// Waiting for the browser to put what was drawn on screen, without waiting forever.

/** the longest wait for a frame: a hidden or throttled page may produce none for minutes (a
 * headless browser under load did), and the charts' redraw loop must not stop there */
export const PAINT_WAIT_MS = 200;

/** Resolves after the next frame has been produced (what was drawn is on screen), or after
 * `wait` ms if no frame comes. */
export function nextPaint(
  raf: (cb: () => void) => unknown = (cb) => requestAnimationFrame(cb),
  wait: number = PAINT_WAIT_MS,
): Promise<void> {
  return new Promise<void>((resolve) => {
    let done = false;
    const finish = () => { if (!done) { done = true; resolve(); } };
    raf(() => setTimeout(finish, 0));
    setTimeout(finish, wait);
  });
}
