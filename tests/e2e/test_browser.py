"""The product in a real browser, used as a new user would (issue 5)."""

from __future__ import annotations

import re
import time
from pathlib import Path
from typing import Any

from playwright.sync_api import Page, expect

from tests.e2e.helpers import (
    RUN_TIMEOUT,
    Shot,
    close_gallery,
    drop,
    mass_handle,
    open_app,
    points,
    run_to_end,
    select,
    set_field,
    start_run,
    wire,
)


def test_mzkt_example_runs_and_shows_shift_events(page: Page, server: str, shot: Shot) -> None:
    open_app(page, server)
    shot("01-gallery")
    gallery = page.get_by_test_id("examples-dialog")
    mzkt = gallery.get_by_test_id("example-mzkt7922")
    expect(mzkt, "the MZKT-7922 example is in the gallery").to_be_visible()
    expect(mzkt).to_contain_text("MZKT")
    mzkt.click()
    expect(gallery).to_be_hidden()
    expect(page.locator(".vs-mass")).to_have_count(11)
    expect(page.get_by_test_id("why-not")).to_have_count(0)
    shot("02-opened")

    # 30 s of simulated time; that the charts grow while a run streams is checked in
    # test_stop_cancels_a_long_run, on a run long enough to be watched (no timing assumption)
    set_field(page, "f-t_end", "30")
    run_to_end(page)
    expect(page.get_by_test_id("progress").locator("div")).to_have_attribute(
        "style", re.compile("100")
    )

    assert points(page, "speeds") > 50
    assert points(page, "clutches") > 50
    expect(page.locator("[data-testid='chart-speeds'] .main-svg").first).to_be_visible()
    expect(page.locator("[data-testid='chart-clutches'] .main-svg").first).to_be_visible()
    events = page.get_by_test_id("events")
    expect(events).to_contain_text("F1")
    expect(events).to_contain_text("F2")
    shot("04-finished")

    # the gear table of the planetary box (paper: F1+F4 6.231 ... F3+F5 -1.600)
    page.get_by_test_id("tab-gears").click()
    page.get_by_test_id("gears").get_by_role("button", name="Gear table").click()
    gears = page.get_by_test_id("gear-table")
    expect(gears).to_contain_text("6.231")
    expect(gears).to_contain_text("-5.538")
    shot("05-gear-table")


def test_build_two_mass_clutch_from_empty_canvas(page: Page, server: str, shot: Shot) -> None:
    open_app(page, server)
    close_gallery(page)
    shot("01-empty")

    drop(page, "mass", 260, 200)
    drop(page, "mass", 640, 200)
    drop(page, "device:clutch", 420, 90)
    drop(page, "load:torque", 250, 330)
    expect(page.locator(".vs-mass")).to_have_count(2)
    expect(page.get_by_test_id("node-F1")).to_be_visible()
    shot("02-dropped")

    wire(page, page.get_by_test_id("handle-F1-0"), mass_handle(page, "J1", "R"))
    wire(page, page.get_by_test_id("handle-F1-1"), mass_handle(page, "J2", "L"))
    wire(page, page.get_by_test_id("handle-T1-0"), mass_handle(page, "J1", "B"))
    expect(page.locator(".react-flow__edge")).to_have_count(3)

    select(page, "J1")
    set_field(page, "f-omega0", "100")
    set_field(page, "f-inertia", "0.5")
    select(page, "J2")
    set_field(page, "f-inertia", "2")
    select(page, "F1")
    set_field(page, "f-capacity", "150")
    select(page, "T1")
    set_field(page, "f-torque-value", "50")
    expect(page.get_by_test_id("why-not")).to_have_count(0, timeout=10_000)
    expect(page.locator(".vs-node.has-error")).to_have_count(0)
    shot("03-wired")

    run_to_end(page)
    expect(page.get_by_test_id("event-item").filter(has_text="F1 lock")).to_have_count(1)
    assert points(page, "speeds") > 50
    expect(page.locator("[data-testid='chart-clutches'] .main-svg").first).to_be_visible()
    expect(page.locator("[data-testid='chart-clutches'] .shapelayer path").first).to_be_attached()
    shot("04-locked")

    # the scheme survives a reload (autosave)
    page.reload()
    expect(page.get_by_test_id("node-F1")).to_be_visible()
    expect(page.get_by_test_id("examples-dialog")).to_have_count(0)


def test_invalid_scheme_marks_the_offending_device(page: Page, server: str, shot: Shot) -> None:
    open_app(page, server)
    close_gallery(page)
    drop(page, "mass", 260, 200)
    drop(page, "mass", 640, 200)
    drop(page, "device:clutch", 420, 90)
    wire(page, page.get_by_test_id("handle-F1-0"), mass_handle(page, "J1", "R"))

    clutch = page.get_by_test_id("node-F1")
    expect(clutch).to_have_class(re.compile(r"\bhas-error\b"), timeout=10_000)
    message = clutch.get_by_test_id("node-error")
    expect(message).to_have_text("link b is not connected", timeout=10_000)
    expect(page.get_by_test_id("btn-run")).to_be_disabled()
    expect(page.get_by_test_id("why-not")).to_contain_text("Cannot run")
    shot("01-error-on-device")

    # connecting the open link clears the error
    wire(page, page.get_by_test_id("handle-F1-1"), mass_handle(page, "J2", "L"))
    expect(clutch).not_to_have_class(re.compile(r"\bhas-error\b"), timeout=10_000)
    expect(page.get_by_test_id("btn-run")).to_be_enabled()

    # delete and undo
    select(page, "F1")
    page.keyboard.press("Delete")
    expect(page.get_by_test_id("node-F1")).to_have_count(0)
    page.keyboard.press("Control+z")
    expect(page.get_by_test_id("node-F1")).to_be_visible()

    # copy and paste: the copy gets a fresh id and keeps its links to the masses
    select(page, "F1")
    page.keyboard.press("Control+c")
    page.keyboard.press("Control+v")
    expect(page.get_by_test_id("node-F2")).to_be_visible()
    expect(page.locator(".react-flow__edge")).to_have_count(4)
    shot("02-fixed")


def test_teacher_tabs_save_compare_and_files(
    page: Page, server: str, shot: Shot, tmp_path: Path
) -> None:
    open_app(page, server)
    page.get_by_test_id("example-case3").click()
    expect(page.get_by_test_id("node-F1")).to_be_visible()

    # the SRM as in the paper's table, and the gear-table tab
    page.get_by_test_id("tab-srm").click()
    table = page.get_by_test_id("srm-table")
    expect(table).to_be_visible()
    expect(table).to_contain_text("Clutches and brakes")
    expect(table.locator("thead tr").nth(1)).to_contain_text("F1")
    shot("01-srm")
    page.get_by_test_id("tab-gears").click()
    page.get_by_test_id("gears").get_by_role("button", name="Gear table").click()
    # case3, input J1 to output J3 through D (w1 + 2 w2 - 3 w3 = 0): F1 locked (w1 = w2)
    # gives 1, F2 locked (w2 = 0) gives 3
    expect(page.get_by_test_id("gear-input")).to_have_value("J1")
    expect(page.get_by_test_id("gear-output")).to_have_value("J3")
    gears = page.get_by_test_id("gear-table")
    expect(gears.locator("tr", has_text="F1")).to_contain_text(re.compile(r"gear\s*1\s*$"))
    expect(gears.locator("tr", has_text="F2")).to_contain_text(re.compile(r"gear\s*3\s*$"))

    # save on the server, run twice, overlay the stored first run
    page.get_by_test_id("btn-save").click()
    expect(page.get_by_role("status")).to_contain_text("Saved on the server")
    run_to_end(page)
    run_to_end(page)
    overlay = page.get_by_test_id("overlay")
    expect(overlay.locator("option")).to_have_count(3)  # none, run 1 of this session, stored run
    overlay.select_option(index=2)
    expect(
        page.locator("[data-testid='chart-speeds'] .legendtext", has_text="saved run").first
    ).to_be_attached(timeout=10_000)
    shot("02-overlay")

    # export the scheme, start anew, import it back
    with page.expect_download() as dl:
        page.get_by_role("button", name="Export", exact=True).click()
    path = tmp_path / "case3.vsdyn.json"
    dl.value.save_as(path)
    page.get_by_role("button", name="New", exact=True).click()
    expect(page.get_by_test_id("node-F1")).to_have_count(0)
    page.get_by_test_id("file-import").set_input_files(path)
    expect(page.get_by_test_id("node-F1")).to_be_visible()
    with page.expect_download() as csv:
        page.get_by_test_id("tab-results").click()
        run_to_end(page)
        page.get_by_test_id("dl-csv").click()
    assert csv.value.suggested_filename.endswith(".csv")


def test_stop_cancels_a_long_run(page: Page, server: str, shot: Shot) -> None:
    open_app(page, server)
    page.get_by_test_id("example-mzkt7922").click()
    expect(page.get_by_test_id("node-F5")).to_be_visible()
    # long in wall time even for the compiled solver (~150x real time): 3000 s simulated
    set_field(page, "f-output_interval", "0.02")
    set_field(page, "f-t_end", "3000")
    start_run(page)
    status = page.get_by_test_id("run-status")
    expect(status).to_contain_text("Running t = ", timeout=RUN_TIMEOUT)
    # the chart is drawn while the run streams, and grows: conditions, not sleeps
    running_points = (
        "document.querySelector(\"[data-testid='run-status']\").dataset.status === 'running'"
        " && Number(document.querySelector(\"[data-testid='chart-speeds']\")"
        "?.dataset.points) > %d"
    )
    page.wait_for_function(running_points % 10, timeout=RUN_TIMEOUT, polling=200)
    first = points(page, "speeds")
    page.wait_for_function(running_points % first, timeout=RUN_TIMEOUT, polling=200)
    expect(page.locator("[data-testid='chart-speeds'] .main-svg").first).to_be_visible()
    shot("01-running")
    page.get_by_test_id("btn-stop").click()
    expect(status).to_have_attribute("data-status", "stopped", timeout=30_000)
    expect(page.get_by_test_id("btn-run")).to_be_visible()
    shot("02-stopped")


# the right end of each drawn line against the right end of its plot area, in pixels
LINE_ENDS = """() => [...document.querySelectorAll("[data-testid='chart-speeds'],"
  + "[data-testid='chart-moments']")].map((chart) => {
    const drag = chart.querySelector(".nsewdrag");
    if (!drag) return null; // not drawn yet
    const area = drag.getBoundingClientRect();
    const ends = [...chart.querySelectorAll(".scatterlayer path.js-line")]
      .map((p) => p.getBoundingClientRect().right);
    const line = Math.max(...ends);
    return { id: chart.dataset.testid, area: area.right, width: area.width, line };
  })"""


def test_charts_are_drawn_to_the_end_of_the_run(page: Page, server: str) -> None:
    # the streamed rows grow the same arrays: each redraw must tell Plotly that the data
    # changed, or the lines stay where they were at an earlier redraw (they stopped at the
    # F2 lock, 1.67 s of 3 s, on the MZKT shift)
    open_app(page, server)
    page.get_by_test_id("example-mzkt7922").click()
    expect(page.get_by_test_id("node-F1")).to_be_visible()
    run_to_end(page)
    ends: list[dict[str, object]] = []

    def reaches_the_end() -> bool:
        ends[:] = page.evaluate(LINE_ENDS)
        return len(ends) == 2 and all(
            e is not None and float(e["line"]) >= float(e["area"]) - 0.02 * float(e["width"])  # type: ignore[arg-type]
            for e in ends
        )

    deadline = time.monotonic() + 10.0
    while not reaches_the_end() and time.monotonic() < deadline:
        page.wait_for_timeout(200)
    assert reaches_the_end(), ends


def test_an_example_that_arrives_after_the_gallery_is_closed_replaces_nothing(
    page: Page, server: str
) -> None:
    open_app(page, server)
    gallery = page.get_by_test_id("examples-dialog")
    expect(gallery).to_be_visible()
    # the server's answer for the example is held until the gallery is closed
    held: list[Any] = []
    page.route("**/api/examples/case3", lambda route: held.append(route))
    page.get_by_test_id("example-case3").click()
    expect(page.get_by_test_id("example-opening")).to_contain_text("case3")
    expect(page.get_by_test_id("example-mzkt7922"), "one example at a time").to_have_attribute(
        "aria-disabled", "true"
    )
    assert held, "the request for the example is on its way"
    page.keyboard.press("Escape")
    expect(gallery).to_be_hidden()
    drop(page, "mass", 300, 200)  # the user goes on with a scheme of their own
    expect(page.locator(".vs-mass")).to_have_count(1)
    with page.expect_response("**/api/examples/case3"):
        held[0].fulfill(response=held[0].fetch())
    # two frames after the answer: any replacement of the scheme would be drawn by then
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    expect(page.locator(".vs-mass")).to_have_count(1)
    assert page.context.errors == []  # type: ignore[attr-defined]
