"""`make bench-ui` (part of `make bench`): the live slider, end to end in the real browser.

Starts the real server (``python -m vsdyn.api`` serving frontend/dist) on a free port of
127.0.0.1 and the Debian Chromium (headless, Playwright), opens the MZKT-7922 1 -> 2 shift
(example ``mzkt7922``), gives the capacity of clutch F2 a slider from the Properties panel and
drags it with the mouse: each drag presses the thumb, moves it by a few pixels and releases it,
then waits until the charts show the run of the new value. Measured per drag, in the page's
clock (``performance.now()``):

* latency: from the ``input`` event of the slider (its ``timeStamp``) to the moment the
  redrawn charts in view are on screen (the charts in view are drawn first; the charts write
  ``data-drawn-visible-at`` after their ``Plotly.react`` and the next frame, and
  ``data-drawn-at`` once the charts scrolled out of view are redrawn too);
* its parts: input -> the run's request sent on its WebSocket (opened ahead while the slider is
  pressed), -> the run's ``summary`` received (the server's checks, the solver, encoding and
  sending the rows), -> charts drawn (rows already decoded; panels built; while dragging the
  preview painted on the canvas over the axes Plotly drew last where it fits them, else and on
  release ``Plotly.react``). How many drags were painted quickly is counted (charts with the
  ``quick`` class).

Then a fast drag (many input events, no waiting): how many runs started, were superseded
(cancel sent), stopped by the server, and finished. Prints a table; the figures are recorded in
the README.
"""

from __future__ import annotations

import argparse
import os
import platform
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any

from playwright.sync_api import Page, expect, sync_playwright

ROOT = Path(__file__).resolve().parents[1]
DIST = ROOT / "frontend" / "dist"
CHROMIUM = os.environ.get("VSDYN_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
SLIDER = "slider-F2-capacity"
TARGET_MS = 100.0

# bench-only instrumentation: when each WebSocket is created, sends its run and gets its summary
WS_PROBE = """
(() => {
  const Orig = window.WebSocket;
  window.__ws = [];
  window.__inputs = [];
  window.__changes = [];
  document.addEventListener("input", (e) => window.__inputs.push(e.timeStamp), true);
  document.addEventListener("change", (e) => window.__changes.push(e.timeStamp), true);
  window.WebSocket = class extends Orig {
    constructor(...args) {
      super(...args);
      const rec = { created: performance.now(), sent: null, summary: null };
      window.__ws.push(rec);
      const send = this.send.bind(this);
      this.send = (data) => { if (rec.sent === null) rec.sent = performance.now(); send(data); };
      this.addEventListener("message", (ev) => {
        const summary = String(ev.data).startsWith('{"type": "summary"');
        if (rec.summary === null && summary) rec.summary = performance.now();
      });
    }
  };
})();
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def start_server(data: Path) -> tuple[subprocess.Popen[bytes], str]:
    port = _free_port()
    env = {
        **os.environ,
        "VSDYN_HOST": "127.0.0.1",
        "VSDYN_PORT": str(port),
        "VSDYN_STATIC_DIR": str(DIST),
        "VSDYN_DB_PATH": str(data / "vsdyn.sqlite3"),
        "PYTHONPATH": os.pathsep.join([str(ROOT / "backend"), os.environ.get("PYTHONPATH", "")]),
    }
    log = open(data / "server.log", "wb")  # noqa: SIM115 - lives as long as the server
    proc = subprocess.Popen(
        [sys.executable, "-m", "vsdyn.api"], cwd=data, env=env, stdout=log, stderr=subprocess.STDOUT
    )
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 90
    while True:
        if proc.poll() is not None:
            raise SystemExit(f"the server exited: {(data / 'server.log').read_text()}")
        try:
            with urllib.request.urlopen(url + "/api/examples", timeout=2) as r:
                if r.status == 200:
                    return proc, url
        except OSError:
            pass
        if time.monotonic() > deadline:
            proc.kill()
            raise SystemExit("the server did not answer in 90 s")
        time.sleep(0.3)


def thumb_x(page: Page) -> tuple[float, float]:
    """Where the thumb of the slider is (centre), from its value and the input's box."""
    box = page.get_by_test_id(f"{SLIDER}-input").bounding_box()
    assert box is not None
    frac = page.get_by_test_id(f"{SLIDER}-input").evaluate(
        "(el) => (el.valueAsNumber - Number(el.min)) / (Number(el.max) - Number(el.min))"
    )
    thumb = 16.0  # Chromium's default range thumb
    return box["x"] + thumb / 2 + frac * (box["width"] - thumb), box["y"] + box["height"] / 2


def settled(page: Page) -> None:
    """No live run in flight and the charts show the last finished one."""
    page.wait_for_function(
        """() => {
          const s = document.querySelector("[data-testid=sliders]");
          const c = document.querySelector("[data-testid=charts]");
          if (!s || !c) return false;
          const n = (k) => Number(s.getAttribute("data-live-" + k));
          return n("started") === n("finished") + n("superseded") && s.dataset.liveKey !== ""
            && c.dataset.drawnKey === s.dataset.liveKey;
        }""",
        timeout=60_000,
    )


def _timings(page: Page, start: str) -> dict[str, float]:
    t = page.evaluate(
        """(start) => ({
          events: start === "input" ? window.__inputs : window.__changes,
          ws: window.__ws,
          drawn: Number(document.querySelector("[data-testid=charts]").dataset.drawnAt),
          visible: Number(document.querySelector("[data-testid=charts]").dataset.drawnVisibleAt),
          quick: document.querySelectorAll("[data-testid=charts] .chart.quick").length,
        })""",
        start,
    )
    # the run drawn: sent after the event (spare sockets opened ahead send nothing until used)
    last = t["events"][-1]
    ws = [w for w in t["ws"] if w["summary"] is not None and (w["sent"] or 0) >= last][-1]
    return {
        "latency": t["visible"] - t["events"][-1],
        "all": t["drawn"] - t["events"][-1],
        "from_first": t["drawn"] - t["events"][0],
        "events": len(t["events"]),
        "to_ws": ws["sent"] - t["events"][-1],
        "ws_to_summary": ws["summary"] - ws["sent"],
        "summary_to_drawn": t["visible"] - ws["summary"],
        "quick": t["quick"],
    }


def drag(page: Page, dx: float) -> tuple[dict[str, float], dict[str, float]]:
    """One drag of the thumb by dx pixels: press, move (waits for the redraw while the button is
    held), release (waits for the redraw of the run on the scheme's own grid). Timings in ms."""
    page.evaluate("() => { window.__inputs = []; window.__changes = []; }")
    x, y = thumb_x(page)
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + dx, y, steps=1)
    page.wait_for_function("() => window.__inputs.length > 0", timeout=10_000)
    settled(page)
    moving = _timings(page, "input")
    page.mouse.up()
    page.wait_for_function("() => window.__changes.length > 0", timeout=10_000)
    settled(page)
    return moving, _timings(page, "change")


def pct(values: list[float], q: float) -> float:
    s = sorted(values)
    k = max(0, min(len(s) - 1, round(q / 100 * (len(s) - 1))))
    return s[k]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--drags", type=int, default=40, help="measured drags (default 40)")
    ap.add_argument("--warmup", type=int, default=5)
    args = ap.parse_args()
    if not (DIST / "index.html").is_file():
        raise SystemExit(f"{DIST}/index.html is missing: run `npm run build` first")
    with tempfile.TemporaryDirectory() as tmp:
        proc, url = start_server(Path(tmp))
        try:
            with sync_playwright() as pw:
                browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
                page = browser.new_page(viewport={"width": 1500, "height": 950})
                page.add_init_script(WS_PROBE)
                load0 = os.getloadavg()[0]
                rows = run(page, url, args.drags, args.warmup)
                rows["load"] = (load0, os.getloadavg()[0])
                browser.close()
        finally:
            proc.terminate()
            proc.wait(10)
    report(rows)
    return 0


def run(page: Page, url: str, drags: int, warmup: int) -> dict[str, Any]:
    page.goto(url + "/")
    page.get_by_test_id("example-mzkt7922").click()
    page.get_by_test_id("node-F2").locator(".node-title").click()
    page.get_by_test_id("param-pick").select_option("F2.capacity")
    page.get_by_test_id("add-slider").click()
    expect(page.get_by_test_id(f"{SLIDER}-input")).to_be_visible()
    page.get_by_test_id("btn-run").click()  # the first run warms the server (kernels cached)
    expect(page.get_by_test_id("run-status")).to_have_attribute(
        "data-status", "finished", timeout=180_000
    )
    out: list[dict[str, float]] = []
    released: list[dict[str, float]] = []
    for i in range(warmup + drags):
        moving, let_go = drag(page, 9.0 if (i // 6) % 2 == 0 else -9.0)
        if i >= warmup:
            out.append(moving)
            released.append(let_go)
    # a fast drag: 25 moves without waiting; older runs must be cancelled, not queued
    before = page.get_by_test_id("sliders").evaluate("(el) => ({...el.dataset})")
    x, y = thumb_x(page)
    page.mouse.move(x, y)
    page.mouse.down()
    for k in range(25):
        page.mouse.move(x - 4 * (k + 1), y, steps=1)
    page.mouse.up()
    settled(page)
    after = page.get_by_test_id("sliders").evaluate("(el) => ({...el.dataset})")
    fast = {
        k: int(after[f"live{k}"]) - int(before[f"live{k}"])
        for k in ("Started", "Superseded", "Cancelled", "Finished")
    }
    return {"drags": out, "released": released, "fast": fast}


def report(rows: dict[str, Any]) -> None:
    print(
        f"Live slider, MZKT-7922 1 -> 2 shift (F2.capacity), {len(rows['drags'])} drags, real "
        f"Chromium (headless), {platform.machine()}, Python {platform.python_version()}"
    )
    load = rows["load"]
    print(
        f"load average (1 min) of this {os.cpu_count()}-core machine: {load[0]:.1f} before, "
        f"{load[1]:.1f} after"
    )
    print("| ms | p50 | p95 | max |")
    print("|---|---|---|---|")
    for what, d in (
        ("while dragging (input event; the charts' pixel grid)", rows["drags"]),
        ("let go (change event; the scheme's own grid)", rows["released"]),
    ):
        for key, name in (
            ("latency", f"{what} -> the charts in view redrawn on screen"),
            ("to_ws", "  event -> the run's request sent on its WebSocket"),
            (
                "ws_to_summary",
                "  -> the run's summary received (server: checks, solver, rows; JSON parsed)",
            ),
            (
                "summary_to_drawn",
                "  -> charts in view drawn (panels, canvas paint or Plotly.react, next frame)",
            ),
            ("all", "  event -> every chart redrawn (also those scrolled out of view)"),
        ):
            v = [x[key] for x in d]
            print(f"| {name} | {statistics.median(v):.1f} | {pct(v, 95):.1f} | {max(v):.1f} |")
    multi = sum(1 for x in rows["drags"] if x["events"] > 1)
    print(f"drags with more than one input event: {multi}")
    quick = sum(1 for x in rows["drags"] if x["quick"] > 0)
    print(
        f"drags whose preview was painted on the canvas (the others: Plotly): {quick} of "
        f"{len(rows['drags'])}; charts painted so, at most {max(x['quick'] for x in rows['drags'])}"
    )
    f = rows["fast"]
    print(
        f"fast drag of 25 moves: runs started {f['Started']}, superseded (cancel sent) "
        f"{f['Superseded']}, stopped by the server {f['Cancelled']}, "
        f"finished and drawn {f['Finished']}"
    )
    p95 = pct([x["latency"] for x in rows["drags"]], 95)
    print(
        f"p95 while dragging {p95:.1f} ms: {'meets' if p95 <= TARGET_MS else 'misses'} "
        f"the target of {TARGET_MS:g} ms"
    )


if __name__ == "__main__":
    sys.exit(main())
