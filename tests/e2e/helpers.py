"""Helpers of the browser tests: every wait is for a condition in the page, never for a time."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from playwright.sync_api import Locator, Page, expect

Shot = Callable[[str], Path]
RUN_TIMEOUT = 180_000  # ms: the first run of a scheme compiles the solver kernels


def open_app(page: Page, server: str) -> None:
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(server + "/")
    expect(page.get_by_text("VSDyn", exact=True)).to_be_visible()
    page.context.errors = errors  # type: ignore[attr-defined]


def close_gallery(page: Page) -> None:
    dialog = page.get_by_test_id("examples-dialog")
    expect(dialog).to_be_visible()
    dialog.get_by_role("button", name="Close", exact=True).click()
    expect(dialog).to_be_hidden()


def drop(page: Page, palette_code: str, x: float, y: float) -> None:
    """Drag a palette entry onto the canvas at (x, y) relative to the canvas."""
    page.get_by_test_id(f"palette-{palette_code}").drag_to(
        page.get_by_test_id("canvas"), target_position={"x": x, "y": y}
    )


def centre(loc: Locator) -> tuple[float, float]:
    box = loc.bounding_box()
    assert box is not None, loc
    return box["x"] + box["width"] / 2, box["y"] + box["height"] / 2


def _settled(loc: Locator) -> tuple[float, float]:
    """The centre of an element once it has stopped moving (a node just dropped or a view
    still fitting moves for a few frames)."""
    last = centre(loc)
    for _ in range(50):
        loc.page.wait_for_timeout(20)
        now = centre(loc)
        if abs(now[0] - last[0]) < 0.5 and abs(now[1] - last[1]) < 0.5:
            return now
        last = now
    return last


def wire(page: Page, handle: Locator, target: Locator) -> None:
    """Drag from a device's link handle to a mass handle, as a user connects them: from
    where both have settled, resting on the target before the button is released. A
    drag that made no edge (the canvas moved under it) is made again, as a user would;
    the callers' edge counts still fail for a link that never connects."""
    edges = page.locator(".react-flow__edge")
    before = edges.count()
    for _ in range(3):
        x0, y0 = _settled(handle)
        x1, y1 = _settled(target)
        page.mouse.move(x0, y0)
        page.mouse.down()
        page.mouse.move((x0 + x1) / 2, (y0 + y1) / 2, steps=8)
        page.mouse.move(x1, y1, steps=8)
        page.mouse.move(x1 + 0.5, y1 + 0.5)
        page.wait_for_timeout(30)
        page.mouse.up()
        try:
            expect(edges).not_to_have_count(before, timeout=2_000)
            return
        except AssertionError:
            continue


def mass_handle(page: Page, mass: str, side: str) -> Locator:
    return page.get_by_test_id(f"node-{mass}").locator(
        f".react-flow__handle[data-handleid='{side}']"
    )


def select(page: Page, item: str) -> None:
    page.get_by_test_id(f"node-{item}").locator(".node-title").click()
    expect(page.get_by_test_id("properties")).to_contain_text(item)


def set_field(page: Page, test_id: str, value: str) -> None:
    field = page.get_by_test_id(test_id)
    field.fill(value)
    expect(field).to_have_attribute("aria-invalid", "false")


def start_run(page: Page) -> int:
    """Click Run once it is enabled; returns the run's number (data-seq of the status)."""
    status = page.get_by_test_id("run-status")
    seq = int(status.get_attribute("data-seq") or 0)
    run = page.get_by_test_id("btn-run")
    expect(run).to_be_enabled(timeout=10_000)
    run.click()
    # this run, not the status left by the previous one
    expect(status).to_have_attribute("data-seq", str(seq + 1))
    return seq + 1


def run_to_end(page: Page, status: str = "finished") -> None:
    start_run(page)
    expect(page.get_by_test_id("run-status")).to_have_attribute(
        "data-status", status, timeout=RUN_TIMEOUT
    )


def import_scheme(page: Page, tmp_path: Path, scheme: dict[str, object], name: str) -> None:
    """Import a scheme file as a user would (the Import button's file input)."""
    path = tmp_path / f"{name}.vsdyn.json"
    path.write_text(json.dumps(scheme))
    page.get_by_test_id("file-import").set_input_files(path)


def points(page: Page, chart: str) -> int:
    return int(page.get_by_test_id(f"chart-{chart}").get_attribute("data-points") or 0)


# every node of the canvas lies inside the canvas box (the view is fitted to the scheme)
ALL_NODES_INSIDE = """() => {
  const c = document.querySelector("[data-testid='canvas']").getBoundingClientRect();
  const nodes = [...document.querySelectorAll('.react-flow__node')];
  return nodes.length > 0 && nodes.every((n) => {
    const r = n.getBoundingClientRect();
    return r.left >= c.left - 1 && r.right <= c.right + 1 && r.top >= c.top - 1
      && r.bottom <= c.bottom + 1; }); }"""


CHART_STATE = """() => [...document.querySelectorAll("[data-testid^='chart-']")].map((c) => ({
  id: c.dataset.testid, points: c.dataset.points, drawn: c.dataset.drawn,
  last: c.data
    ? Math.max(...c.data.map((t) => (t.x && t.x.length ? t.x[t.x.length - 1] : -1)))
    : null,
}))"""
FRAME_COMES = """() => new Promise((r) => { requestAnimationFrame(() => r(true));
  setTimeout(() => r(false), 2000); })"""


def wait_for_charts(page: Page, predicate: str, timeout: float) -> None:
    """``page.wait_for_function(predicate)`` on a timer; on a timeout the failure says what the
    charts hold and whether the page still produces frames."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    try:
        page.wait_for_function(predicate, timeout=timeout, polling=200)
    except PlaywrightTimeout:
        state = page.evaluate(CHART_STATE)
        frames = page.evaluate(FRAME_COMES)
        status = page.get_by_test_id("run-status").text_content()
        raise AssertionError(
            f"charts not complete after {timeout / 1000:g} s: {state}; a frame came within 2 s: "
            f"{frames}; run status: {status!r}"
        ) from None
