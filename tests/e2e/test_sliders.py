"""Live sliders (issue 10, item 1): dragging re-runs and redraws, the previous run stays faint,
runs of superseded values are cancelled by the server, and the slider is saved with the scheme.
Behaviour only; the speed is measured in bench/ui.py (`make bench-ui`)."""

from __future__ import annotations

import json
import urllib.request
from typing import Any

from playwright.sync_api import Page, expect

from tests.e2e.helpers import (
    RUN_TIMEOUT,
    open_app,
    run_to_end,
    select,
    set_field,
    wait_for_charts,
)
from tests.e2e.test_classroom import axe_violations

SLIDER = "slider-F2-capacity"

# the speeds chart's drawn traces: name, opacity, last y
SPEEDS = """() => document.querySelector("[data-testid='chart-speeds']").data.map((t) => ({
  name: t.name, opacity: t.opacity ?? 1, n: t.x.length, last: t.y[t.y.length - 1],
  y: t.y.filter((v) => v !== null) }))"""

SETTLED = """() => {
  const s = document.querySelector("[data-testid=sliders]");
  const c = document.querySelector("[data-testid=charts]");
  const n = (k) => Number(s.getAttribute("data-live-" + k));
  return n("started") > 0 && n("started") === n("finished") + n("superseded")
    && s.dataset.liveKey !== "" && c.dataset.drawnKey === s.dataset.liveKey; }"""


def stats(page: Page) -> dict[str, int]:
    data = page.get_by_test_id("sliders").evaluate("(el) => ({...el.dataset})")
    keys = ("started", "accepted", "superseded", "cancelled", "finished")
    return {k: int(data[f"live{k.title()}"]) for k in keys}


def thumb(page: Page) -> tuple[float, float]:
    el = page.get_by_test_id(f"{SLIDER}-input")
    box = el.bounding_box()
    assert box is not None
    frac = el.evaluate("(e) => (e.valueAsNumber - Number(e.min)) / (Number(e.max) - Number(e.min))")
    return box["x"] + 8 + frac * (box["width"] - 16), box["y"] + box["height"] / 2


def simulate(server: str, scheme: dict[str, Any]) -> dict[str, Any]:
    req = urllib.request.Request(
        server + "/api/simulate",
        data=json.dumps(scheme).encode(),
        headers={"Content-Type": "application/json", "Origin": server},
    )
    with urllib.request.urlopen(req, timeout=120) as r:
        out: dict[str, Any] = json.loads(r.read())
    return out


def test_a_slider_reruns_redraws_keeps_a_ghost_and_cancels_superseded_runs(
    page: Page, server: str
) -> None:
    open_app(page, server)
    page.get_by_test_id("example-mzkt7922").click()
    # the example is open (its 11 masses, its 3 s) before its fields are edited: set on the
    # scheme before it, t_end was replaced when the example arrived, the run took 3 s and the
    # wait below for t = 100 s on the chart timed out
    expect(page.locator(".vs-mass")).to_have_count(11)
    expect(page.get_by_test_id("f-t_end")).to_have_value("3")
    # 100 s of simulated time: a run takes long enough that a superseded one is still running
    # when its cancel arrives (no timing is asserted)
    set_field(page, "f-t_end", "100")
    set_field(page, "f-output_interval", "0.2")

    select(page, "F2")
    page.get_by_test_id("param-pick").select_option("F2.capacity")
    page.get_by_test_id("add-slider").click()
    expect(page.get_by_test_id("add-slider")).to_be_disabled()
    slider = page.get_by_test_id(f"{SLIDER}-input")
    expect(slider).to_have_attribute("min", "1500")
    expect(slider).to_have_attribute("max", "4500")
    expect(page.get_by_test_id(f"{SLIDER}-value")).to_have_text("3000")
    expect(slider).to_have_accessible_name("F2 Capacity")

    run_to_end(page)
    # the chart may not be drawn yet, or drawn only up to the last streamed rows, when the run's
    # status says finished (a partial `before` failed the ghost check once): wait for the run's
    # end, t = 100 s, on the chart, then for two reads of it in a row that agree
    wait_for_charts(
        page,
        """() => { const c = document.querySelector("[data-testid='chart-speeds']");
        return !!(c && c.data && c.data.length && c.data.every((t) => t.x && t.x.length)
          && Math.max(...c.data.map((t) => t.x[t.x.length - 1])) >= 100 - 1e-9); }""",
        RUN_TIMEOUT,
    )
    before = page.evaluate(SPEEDS)
    for _ in range(50):
        page.wait_for_timeout(200)
        again = page.evaluate(SPEEDS)
        if again == before:
            break
        before = again
    assert all(t["opacity"] == 1 for t in before), "no ghost before a slider moved"

    # drag the thumb to the left: lower capacity, a slower shift
    x, y = thumb(page)
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x - 60, y, steps=1)
    page.wait_for_function(SETTLED, timeout=RUN_TIMEOUT, polling=200)
    moving = float(page.get_by_test_id(f"{SLIDER}-value").inner_text())
    assert 1500 <= moving < 3000
    # the scheme has the new value: the Properties panel shows it
    expect(page.get_by_test_id("f-capacity")).to_have_value(
        str(int(moving)) if moving.is_integer() else str(moving)
    )
    page.mouse.up()
    page.wait_for_function(SETTLED, timeout=RUN_TIMEOUT, polling=200)
    after = page.evaluate(SPEEDS)
    assert axe_violations(page) == []  # the slider bar and the properties' tools are accessible
    ghosts = [t for t in after if t["name"] == "previous run"]
    current = [t for t in after if t["name"] != "previous run"]
    assert len(ghosts) == 1 and ghosts[0]["opacity"] == 0.3, "the previous run is a faint overlay"
    assert ghosts[0]["y"] == [v for t in before for v in t["y"]], "the ghost is the run before"
    assert [t["name"] for t in current] == [t["name"] for t in before]
    assert [t["last"] for t in current] != [t["last"] for t in before], "the charts changed"

    # values in a row, each as soon as the server has taken up the run of the one before (its
    # header arrived; a run of 100 s takes far longer): the older runs are cancelled, not queued
    s0 = stats(page)
    slider.focus()
    for k in range(6):
        page.keyboard.press("ArrowRight")
        page.wait_for_function(
            "(n) => Number(document.querySelector('[data-testid=sliders]')"
            ".getAttribute('data-live-accepted')) >= n",
            arg=s0["accepted"] + k + 1,
            timeout=RUN_TIMEOUT,
            polling=200,
        )
    page.wait_for_function(SETTLED, timeout=RUN_TIMEOUT, polling=200)
    s1 = stats(page)
    started = s1["started"] - s0["started"]
    superseded = s1["superseded"] - s0["superseded"]
    finished = s1["finished"] - s0["finished"]
    assert started >= 6
    # every run that started either finished or was superseded (none waits in a queue), and
    # some were superseded; how many finished first depends on the machine's load (a key's
    # run of 100 s can end before the next key when the browser is slow to send it: 6 of 12
    # did once under load), so that count is not asserted
    assert superseded == started - finished and superseded >= 1, s1
    # the server stops the taken-up runs that were superseded and says so (all but, rarely, one
    # or two that ended before their cancel arrived); their answers may come after the last run's
    page.wait_for_function(
        "(n) => Number(document.querySelector('[data-testid=sliders]')"
        ".getAttribute('data-live-cancelled')) >= n",
        arg=s0["cancelled"] + max(1, superseded - 2),
        timeout=60_000,
        polling=200,
    )
    expect(page.get_by_test_id("run-status")).to_have_attribute("data-status", "finished")

    # what is drawn is the run of the last value: the same as the API's run of that scheme
    value = float(page.get_by_test_id(f"{SLIDER}-value").inner_text())
    assert value > moving
    page.wait_for_function(
        "(v) => JSON.parse(localStorage.getItem('vsdyn.autosave.v1')).scheme.devices"
        ".find((d) => d.id === 'F2').capacity === v",
        arg=value,
        polling=200,
    )
    scheme = page.evaluate("() => JSON.parse(localStorage.getItem('vsdyn.autosave.v1')).scheme")
    assert scheme["sliders"] == [{"ref": "F2.capacity", "min": 1500, "max": 4500}]
    direct = simulate(server, scheme)
    drawn = {
        t["name"].split(" ")[1]: t["last"]
        for t in page.evaluate(SPEEDS)
        if t["name"] != "previous run"
    }
    for mass, last in drawn.items():
        assert abs(last - direct["series"][f"omega.{mass}"][-1]) <= 1e-9 * max(1.0, abs(last)), mass

    # the slider is saved with the scheme and comes back with it
    shown = page.get_by_test_id(f"{SLIDER}-value").inner_text()
    page.reload()
    expect(page.get_by_test_id(f"{SLIDER}-value")).to_have_text(shown)
    expect(page.get_by_test_id(f"{SLIDER}-input")).to_have_attribute("max", "4500")


def test_slider_range_and_removal_and_a_deleted_item_takes_its_slider(
    page: Page, server: str
) -> None:
    open_app(page, server)
    page.get_by_test_id("example-case3").click()
    select(page, "F1")
    page.get_by_test_id("param-pick").select_option("F1.capacity")
    page.get_by_test_id("add-slider").click()
    row = page.get_by_test_id("slider-F1-capacity")
    expect(row).to_be_visible()
    lo = page.get_by_test_id("slider-F1-capacity-min")
    hi = page.get_by_test_id("slider-F1-capacity-max")
    # a range end that breaks min < max is refused where it is typed
    hi.fill(lo.input_value())
    expect(hi).to_have_attribute("aria-invalid", "true")
    expect(row.get_by_role("alert")).to_contain_text("must be above")
    hi.fill("1000")
    expect(hi).to_have_attribute("aria-invalid", "false")
    expect(page.get_by_test_id("slider-F1-capacity-input")).to_have_attribute("max", "1000")

    # one undo step per drag
    value = page.get_by_test_id("slider-F1-capacity-value")
    original = value.inner_text()
    box = page.get_by_test_id("slider-F1-capacity-input").bounding_box()
    assert box is not None
    y = box["y"] + box["height"] / 2

    def drag_to(*fractions: float) -> None:
        page.mouse.move(box["x"] + 8 + fractions[0] * (box["width"] - 16), y)
        page.mouse.down()
        for f in fractions[1:]:
            page.mouse.move(box["x"] + 8 + f * (box["width"] - 16), y, steps=2)
        page.mouse.up()

    drag_to(0.5, 0.3, 0.2)
    first = value.inner_text()
    assert first != original
    drag_to(0.2, 0.6, 0.8)
    assert value.inner_text() not in (first, original)
    page.get_by_role("button", name="Undo").click()
    expect(value).to_have_text(first)
    page.get_by_role("button", name="Undo").click()
    expect(value).to_have_text(original)
    # removing the device removes its slider (a saved scheme never names a missing item)
    page.get_by_test_id("node-F1").click()
    page.keyboard.press("Delete")
    expect(row).to_have_count(0)
    page.keyboard.press("Control+z")
    expect(page.get_by_test_id("slider-F1-capacity")).to_be_visible()
    # and the remove button
    page.get_by_role("button", name="Remove the slider of F1 Capacity").click()
    expect(page.get_by_test_id("slider-F1-capacity")).to_have_count(0)


# the speeds chart while a preview is painted quickly: Plotly's traces hidden, the canvas shown,
# and whether the canvas has ink where the last point of each current trace is drawn
QUICK = """() => {
  const gd = document.querySelector("[data-testid='chart-speeds']");
  const canvas = gd.querySelector("canvas.quick-layer");
  const layer = gd.querySelector(".scatterlayer");
  const fl = gd._fullLayout;
  const traces = gd.quickTraces ?? null;
  const out = { quick: gd.classList.contains("quick"), traces: null, ink: [],
    canvas: canvas ? getComputedStyle(canvas).display : null,
    plotlyTraces: layer ? getComputedStyle(layer).visibility : null };
  if (!traces || !canvas) return out;
  const ctx = canvas.getContext("2d");
  const k = canvas.width / fl.width;
  const X = fl.xaxis, Y = fl.yaxis;
  const cur = traces.filter((t) => t.name !== "previous run" && t.visible !== "legendonly");
  out.traces = traces.map((t) => ({ name: t.name, n: t.x.length, last: t.y[t.y.length - 1] }));
  for (const t of cur) {
    const i = t.y.length - 1;
    const x = X._offset + (t.x[i] - X.range[0]) / (X.range[1] - X.range[0]) * X._length;
    const y = Y._offset + Y._length - (t.y[i] - Y.range[0]) / (Y.range[1] - Y.range[0]) * Y._length;
    // the last point is at the plot's right edge: look a little to its left
    const px = ctx.getImageData(Math.round((x - 4) * k), Math.round((y - 3) * k),
      Math.ceil(5 * k), Math.ceil(7 * k)).data;
    let a = 0;
    for (let j = 3; j < px.length; j += 4) a = Math.max(a, px[j]);
    out.ink.push(a);
  }
  return out;
}"""


def test_while_dragging_the_preview_is_painted_over_the_axes_and_plotly_draws_the_release(
    page: Page, server: str
) -> None:
    open_app(page, server)
    page.get_by_test_id("example-mzkt7922").click()
    select(page, "F2")
    page.get_by_test_id("param-pick").select_option("F2.capacity")
    page.get_by_test_id("add-slider").click()
    run_to_end(page)
    page.wait_for_function(
        """() => { const c = document.querySelector("[data-testid='chart-speeds']");
        return !!(c && c.data && c.data.length && c.data.every((t) => t.x && t.x.length)); }""",
        timeout=RUN_TIMEOUT,
        polling=200,
    )

    def drag(dx: float, hold: bool) -> None:
        x, y = thumb(page)
        page.mouse.move(x, y)
        page.mouse.down()
        page.mouse.move(x + dx, y, steps=1)
        page.wait_for_function(SETTLED, timeout=RUN_TIMEOUT, polling=200)
        if not hold:
            page.mouse.up()
            page.wait_for_function(SETTLED, timeout=RUN_TIMEOUT, polling=200)

    # the first drag adds the faint previous run: new traces, so Plotly draws them
    drag(-20, hold=False)
    released = page.evaluate(SPEEDS)
    assert not page.evaluate(QUICK)["quick"]
    assert any(t["name"] == "previous run" for t in released)

    # held: the preview of the new value is painted on the canvas, Plotly's traces are hidden
    drag(-40, hold=True)
    q = page.evaluate(QUICK)
    assert q["quick"] and q["canvas"] == "block" and q["plotlyTraces"] == "hidden", q
    names = [t["name"] for t in q["traces"]]
    assert names == [t["name"] for t in released], "the same traces, the faint run first"
    assert q["ink"] and all(a > 0 for a in q["ink"]), f"no line at a last point: {q['ink']}"
    # the painted run is the new value's: a lower capacity, other speeds than drawn before
    current = [t for t in q["traces"] if t["name"] != "previous run"]
    before = [t for t in released if t["name"] != "previous run"]
    assert [t["last"] for t in current] != [t["last"] for t in before]

    # let go: Plotly draws the run of the scheme's own grid; the canvas is hidden again
    page.mouse.up()
    page.wait_for_function(SETTLED, timeout=RUN_TIMEOUT, polling=200)
    q2 = page.evaluate(QUICK)
    assert not q2["quick"] and q2["canvas"] == "none" and q2["plotlyTraces"] == "visible", q2
    final = [t for t in page.evaluate(SPEEDS) if t["name"] != "previous run"]
    # the preview (float32, the pixel grid) and the full run of the same value end alike
    for p, f in zip(current, final, strict=True):
        assert abs(p["last"] - f["last"]) <= 1e-3 * max(1.0, abs(f["last"])), (p, f)
