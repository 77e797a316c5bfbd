"""Issue 11: no silent wrong runs, no lost work (items 1-4), in the real browser."""

from __future__ import annotations

import re
from pathlib import Path

from playwright.sync_api import Page, expect

from tests.e2e.helpers import (
    RUN_TIMEOUT,
    Shot,
    close_gallery,
    import_scheme,
    open_app,
    run_to_end,
    select,
    start_run,
)

HAS_ERROR = re.compile(r"\bhas-error\b")


def open_example(page: Page, name: str) -> None:
    if not page.get_by_test_id("examples-dialog").is_visible():
        page.get_by_test_id("btn-examples").click()
    page.get_by_test_id(f"example-{name}").click()
    expect(page.get_by_test_id("examples-dialog")).to_be_hidden()


def problems_tab(page: Page) -> None:
    page.get_by_test_id("tab-problems").click()


def test_an_invalid_unapplied_field_is_a_problem_and_disables_run(
    page: Page, server: str, shot: Shot
) -> None:
    open_app(page, server)
    open_example(page, "case3")
    run = page.get_by_test_id("btn-run")
    expect(run).to_be_enabled(timeout=10_000)
    ring = page.get_by_test_id("node-J2")
    for text in ["abc", "12x", "0", "-1"]:
        select(page, "J2")
        page.get_by_test_id("f-inertia").fill(text)
        # outlined, with the reason beside it; Run disabled and says why
        expect(ring).to_have_class(HAS_ERROR, timeout=10_000)
        expect(ring.get_by_test_id("node-error")).to_contain_text(
            re.compile("inertia", re.I), timeout=10_000
        )
        expect(run).to_be_disabled()
        expect(page.get_by_test_id("why-not")).to_contain_text("Cannot run")
        problems_tab(page)
        expect(page.get_by_test_id("problems")).to_contain_text("J2")
        expect(page.get_by_test_id("tab-problems")).not_to_have_text("Problems (0)")
    shot("01-unapplied")
    # the unapplied text is kept when the item is selected again, and still counts
    select(page, "F1")
    select(page, "J2")
    expect(page.get_by_test_id("f-inertia")).to_have_value("-1")
    expect(run).to_be_disabled()
    # fixing the value clears everything
    select(page, "J2")
    page.get_by_test_id("f-inertia").fill("0.08")
    expect(ring).not_to_have_class(HAS_ERROR, timeout=10_000)
    expect(run).to_be_enabled(timeout=10_000)
    expect(page.get_by_test_id("why-not")).to_have_count(0)
    # the simulated time: "abc" in End time blocks the run too
    page.get_by_test_id("canvas").locator(".react-flow__pane").click(position={"x": 5, "y": 5})
    page.get_by_test_id("f-t_end").fill("abc")
    expect(run).to_be_disabled()
    expect(page.get_by_test_id("why-not")).to_contain_text("End time")
    page.get_by_test_id("f-t_end").fill("0.5")
    expect(run).to_be_enabled(timeout=10_000)


def test_a_notice_goes_by_itself_and_a_failure_stays(
    page: Page, server: str, tmp_path: Path
) -> None:
    # the notice of an opened example lies over the canvas's top row: it goes after 8 s
    open_app(page, server)
    open_example(page, "case3")
    open_example(page, "case1")
    notice = page.get_by_role("status")
    expect(notice).to_contain_text("Opened")
    expect(notice).to_have_count(0, timeout=12_000)
    # a failure stays until it is clicked away
    bad = tmp_path / "broken.vsdyn.json"
    bad.write_text("{not json")
    page.get_by_test_id("file-import").set_input_files(bad)
    expect(notice).to_contain_text("Cannot import broken.vsdyn.json")
    page.wait_for_timeout(9_000)  # past the 8 s of a plain notice
    expect(notice).to_contain_text("Cannot import")
    notice.click()
    expect(notice).to_have_count(0)


def test_new_and_examples_are_undoable_and_keep_the_previous_scheme(
    page: Page, server: str, shot: Shot
) -> None:
    open_app(page, server)
    open_example(page, "case3")
    expect(page.locator(".vs-mass")).to_have_count(4)
    page.get_by_label("Scheme name").fill("My case 3")
    # another example replaces it; Undo brings it back
    open_example(page, "case1")
    expect(page.locator(".vs-mass")).to_have_count(2)
    expect(page.get_by_role("status")).to_contain_text("Undo")
    page.get_by_role("button", name="Undo", exact=True).click()
    expect(page.locator(".vs-mass")).to_have_count(4)
    expect(page.get_by_label("Scheme name")).to_have_value("My case 3")
    page.keyboard.press("Control+Shift+z")
    expect(page.locator(".vs-mass")).to_have_count(2)
    page.keyboard.press("Control+z")
    expect(page.locator(".vs-mass")).to_have_count(4)
    # New, then a reload: the replaced scheme is still there to restore
    page.get_by_role("button", name="New", exact=True).click()
    expect(page.locator(".vs-mass")).to_have_count(0)
    # the autosave of the empty scheme has been written (it is debounced): wait for it
    page.wait_for_function(
        "JSON.parse(localStorage.getItem('vsdyn.autosave.v1') || '{}')"
        ".scheme?.masses?.length === 0",
        polling=200,
    )
    page.reload()
    expect(page.locator(".vs-mass")).to_have_count(0)
    page.get_by_test_id("btn-examples").click()
    restore = page.get_by_test_id("restore-previous")
    expect(restore).to_contain_text("My case 3")
    shot("01-restore")
    restore.click()
    expect(page.locator(".vs-mass")).to_have_count(4)
    expect(page.get_by_label("Scheme name")).to_have_value("My case 3")


# a run that cannot start: a mass of 1e-300 kg·m² (J > 0, so a valid scheme) under 1e10 N·m
# has an acceleration beyond floating point; the solver names the mass and the time.
# (The tie-up of the first version is no failure any more: core v2 solves that
# statically indeterminate locked set.)
RUN_FAILURE = {
    "format": "vsdyn.scheme/1",
    "name": "Too light",
    "masses": [
        {"id": "A", "inertia": 1e-300, "omega0": 0.0, "x": 0, "y": 0},
        {"id": "B", "inertia": 1.0, "omega0": 0.0, "x": 300, "y": 0},
    ],
    "devices": [
        {"id": "C", "kind": "clutch", "links": ["A", "B"], "capacity": 10.0, "x": 150, "y": -140},
    ],
    "loads": [{"id": "T", "kind": "torque", "mass": "A", "torque": 1e10, "x": -20, "y": 200}],
    "simulation": {"t_end": 1.0},
}


def test_a_failed_run_shows_time_outline_and_problem(
    page: Page, server: str, shot: Shot, tmp_path: Path
) -> None:
    open_app(page, server)
    close_gallery(page)
    import_scheme(page, tmp_path, RUN_FAILURE, "too light")
    expect(page.get_by_test_id("node-C")).to_be_visible()
    run_to_end(page, status="error")
    status = page.get_by_test_id("run-status")
    expect(status).to_contain_text(re.compile(r"at t = \d"))
    expect(status).to_contain_text("not finite")
    for device in ["A"]:
        node = page.get_by_test_id(f"node-{device}")
        expect(node).to_have_class(HAS_ERROR)
        expect(node.get_by_test_id("node-error")).to_contain_text("the run failed at t =")
    problems_tab(page)
    expect(page.get_by_test_id("problems")).to_contain_text("the run failed at t =")
    shot("01-failed")
    # the failure does not block another try
    expect(page.get_by_test_id("btn-run")).to_be_enabled()
    start_run(page)
    expect(status).to_have_attribute("data-status", "error", timeout=RUN_TIMEOUT)


# a run too stiff to finish: 1e-12 kg·m² on a 1000 N·m/rad shaft has a mode of
# sqrt(c (J1 + J2) / (J1 J2)) = 3.16e7 rad/s that every step must follow (7e7 steps to 1 s);
# the server stops it after 250 000 steps and names the mode, the mass and the shaft
TOO_STIFF = {
    "format": "vsdyn.scheme/1",
    "name": "Too stiff",
    "masses": [
        {"id": "J1", "inertia": 1e-12, "omega0": 10.0, "x": 0, "y": 0},
        {"id": "J2", "inertia": 2.0, "omega0": 0.0, "x": 300, "y": 0},
    ],
    "devices": [
        {
            "id": "E",
            "kind": "spring_damper",
            "links": ["J1", "J2"],
            "stiffness": 1000.0,
            "x": 150,
            "y": -140,
        },
    ],
    "loads": [],
    "simulation": {"t_end": 1.0},
}


def test_a_run_too_stiff_to_finish_names_its_mode_and_outlines_the_parts(
    page: Page, server: str, shot: Shot, tmp_path: Path
) -> None:
    open_app(page, server)
    close_gallery(page)
    import_scheme(page, tmp_path, TOO_STIFF, "too stiff")
    expect(page.get_by_test_id("node-E")).to_be_visible()
    run_to_end(page, status="error")
    status = page.get_by_test_id("run-status")
    expect(status).to_contain_text("natural frequency of 3.16e+07 rad/s")
    for item in ["J1", "E"]:
        node = page.get_by_test_id(f"node-{item}")
        expect(node).to_have_class(HAS_ERROR)
        expect(node.get_by_test_id("node-error")).to_contain_text("needs about 7e+07 steps")
    expect(page.get_by_test_id("node-J2")).not_to_have_class(HAS_ERROR)
    shot("01-too-stiff")


def test_gear_table_resets_its_input_and_output_for_a_new_scheme(
    page: Page, server: str, shot: Shot
) -> None:
    open_app(page, server)
    open_example(page, "mzkt7922")
    page.get_by_test_id("tab-gears").click()
    expect(page.get_by_test_id("gear-input")).to_have_value("J4")
    page.get_by_test_id("gear-output").select_option("J11")
    open_example(page, "case3")
    page.get_by_test_id("tab-gears").click()
    expect(page.get_by_test_id("gear-input")).to_have_value("J1")
    expect(page.get_by_test_id("gear-output")).to_have_value("J3")
    page.get_by_test_id("gears").get_by_role("button", name="Gear table").click()
    answer = page.get_by_test_id("gear-table").or_(
        page.get_by_test_id("gears-message").filter(has_not_text="Computing")
    )
    expect(answer).to_be_visible()
    expect(page.get_by_test_id("gears")).not_to_contain_text("no such mass")
    shot("01-gears")
