"""The device library of issue 9 in a real browser: the new kinds in the palette, their
symbols, properties from the schema, the SRM tab, and their series and events in a run."""

from __future__ import annotations

from playwright.sync_api import Page, expect

from tests.e2e.helpers import (
    ALL_NODES_INSIDE,
    Shot,
    close_gallery,
    drop,
    open_app,
    points,
    run_to_end,
    select,
)


def test_msl_friction_law_heat_trigger_and_bearing_friction(
    page: Page, server: str, shot: Shot
) -> None:
    open_app(page, server)
    page.get_by_test_id("example-clutch_heat").click()
    expect(page.get_by_test_id("node-BF")).to_be_visible()
    expect(page.get_by_test_id("node-BF")).to_have_attribute("data-kind", "bearing_friction")
    expect(page.get_by_test_id("why-not")).to_have_count(0, timeout=10_000)

    # properties of the MSL form, their units from the JSON Schema
    select(page, "F1")
    expect(page.get_by_test_id("f-fn_max")).to_have_value("4000")
    expect(page.get_by_test_id("f-mu_pos")).to_have_value("0 0.35\n30 0.3\n150 0.25")
    expect(page.get_by_test_id("properties")).to_contain_text("J/K")
    expect(page.get_by_test_id("f-trigger-series")).to_have_value("omega.J1")
    expect(page.get_by_test_id("f-trigger-sense")).to_have_value("above")
    expect(page.get_by_test_id("f-trigger-value")).to_have_value("220")
    select(page, "BF")
    expect(page.get_by_test_id("f-tau_pos")).to_have_value("0 2\n200 4")

    # the SRM tab shows the bearing friction among the friction devices
    page.get_by_test_id("tab-srm").click()
    table = page.get_by_test_id("srm-table")
    expect(table.locator("thead tr").nth(1)).to_contain_text("F1")
    expect(table.locator("thead tr").nth(1)).to_contain_text("BF")
    shot("01-srm")

    # the run: the trigger fires at 0.3 s (w = 100 + 400 t = 220), the clutch locks; its
    # temperature has a chart of its own
    page.get_by_test_id("tab-results").click()
    run_to_end(page)
    events = page.get_by_test_id("events")
    expect(events).to_contain_text("F1 trigger")
    expect(events).to_contain_text("F1 lock")
    assert points(page, "temperatures") > 50
    expect(page.locator("[data-testid='chart-temperatures'] .main-svg").first).to_be_visible()
    shot("02-run")


def test_backlash_from_the_palette_and_the_msl_backlash_run(
    page: Page, server: str, shot: Shot
) -> None:
    open_app(page, server)
    close_gallery(page)
    drop(page, "device:elasto_backlash", 300, 150)
    drop(page, "device:bearing_friction", 500, 150)
    expect(page.get_by_test_id("node-BL1")).to_have_attribute("data-kind", "elasto_backlash")
    expect(page.get_by_test_id("node-BF1")).to_be_visible()
    select(page, "BL1")
    expect(page.get_by_test_id("f-b")).to_have_value("0.1")
    shot("01-palette")

    page.get_by_test_id("btn-examples").click()
    page.get_by_test_id("example-msl_backlash").click()
    expect(page.get_by_test_id("node-BL")).to_be_visible()
    expect(page.get_by_test_id("why-not")).to_have_count(0, timeout=10_000)
    run_to_end(page)
    events = page.get_by_test_id("events")
    expect(events).to_contain_text("BL free")
    expect(events).to_contain_text("BL contact")
    assert points(page, "moments") > 50
    shot("02-run")


def test_lossy_gear_from_the_palette_and_the_msl_lossy_gear_demo(
    page: Page, server: str, shot: Shot
) -> None:
    open_app(page, server)
    close_gallery(page)
    drop(page, "device:lossy_gear", 300, 150)
    expect(page.get_by_test_id("node-LG1")).to_have_attribute("data-kind", "lossy_gear")
    select(page, "LG1")
    expect(page.get_by_test_id("f-eta_mf1")).to_have_value("0.95")
    expect(page.get_by_test_id("properties")).to_contain_text("Efficiency, b drives")
    shot("01-palette")

    page.get_by_test_id("btn-examples").click()
    page.get_by_test_id("example-msl_lossy_gear1").click()
    expect(page.get_by_test_id("node-gear")).to_have_attribute("data-kind", "lossy_gear")
    expect(page.get_by_test_id("why-not")).to_have_count(0, timeout=10_000)
    # the SRM the solver uses: the gear's column and its loss element's
    page.get_by_test_id("tab-srm").click()
    head = page.get_by_test_id("srm-table").locator("thead tr").nth(1)
    expect(head).to_contain_text("gear.loss")
    page.get_by_test_id("tab-results").click()
    run_to_end(page)
    # every mode of MSL's demo: rolling backward, stuck at 0.0805 s, forward at 0.1995 s, ...
    events = page.get_by_test_id("events")
    expect(events).to_contain_text("gear.loss lock")
    expect(events).to_contain_text("gear.loss unlock")
    assert points(page, "speeds") > 50
    shot("02-run")

    # MSL's lossTable (five numbers per row) in the properties of LossyGearDemo3's gear
    page.get_by_test_id("btn-examples").click()
    page.get_by_test_id("example-msl_lossy_gear3").click()
    expect(page.get_by_test_id("node-gear")).to_be_visible()
    select(page, "gear")
    expect(page.get_by_test_id("f-loss_table")).to_have_value("0 0.25 0.25 0.625 2.5")
    page.get_by_test_id("f-loss_table").fill("0 0.25 0.25 0.625")
    expect(page.get_by_test_id("properties")).to_contain_text("line 1: expected 5 numbers")


def test_the_msl_friction_example_and_a_sine_that_starts_and_stops(
    page: Page, server: str, shot: Shot
) -> None:
    open_app(page, server)
    page.get_by_test_id("example-msl_friction").click()
    expect(page.get_by_test_id("node-brake")).to_be_visible()
    expect(page.get_by_test_id("why-not")).to_have_count(0, timeout=10_000)
    # the drive is a sine with a stop; its start is the default 0
    select(page, "torque")
    expect(page.get_by_test_id("f-torque-stop")).to_have_value("0.5")
    expect(page.get_by_test_id("f-torque-start")).to_have_value("0")
    shot("01-sine-stop")
    run_to_end(page)
    # MSL's sequence: the clutch locks, is torn loose by the sine, locks, is torn loose by
    # the brake's step at 0.5 s, the brake holds, the clutch locks for good
    rows = page.get_by_test_id("event-item")
    expect(rows).to_have_count(6)
    texts = [t.strip() for t in rows.all_inner_texts()]
    kinds = [" ".join(t.split()[:2]) for t in texts]  # "clutch lock @ 0.0068 s"
    assert kinds == [
        "clutch lock",
        "clutch unlock",
        "clutch lock",
        "clutch unlock",
        "brake lock",
        "clutch lock",
    ], texts
    # a stop before the start is refused, naming the field; emptied, the stop is gone and the
    # sine drives to the end: the clutch is never torn loose by the brake's step alone
    page.get_by_test_id("f-torque-stop").fill("-1")
    expect(page.get_by_test_id("why-not")).to_contain_text("stop must be > start", timeout=10_000)
    page.get_by_test_id("f-torque-stop").fill("")
    expect(page.get_by_test_id("why-not")).to_have_count(0, timeout=10_000)
    shot("02-run")


MASSES = {
    "msl_elastic_bearing": 5,
    "msl_rolling_wheel": 1,
    "msl_generation_of_fmus": 6,
    "msl_eddy_current_brake": 1,
}


def test_the_msl_examples_of_a_mounted_gear_a_rolling_wheel_three_lines_and_an_eddy_brake(
    page: Page, server: str, shot: Shot
) -> None:
    # each opens from the gallery with every node on the canvas, is valid, and runs to its
    # end with speeds on the chart and no event (all three are smooth)
    open_app(page, server)
    for k, (name, node) in enumerate(
        (
            ("msl_elastic_bearing", "idealGear"),
            ("msl_rolling_wheel", "road"),
            ("msl_generation_of_fmus", "springDamper"),
            ("msl_eddy_current_brake", "eddyCurrentTorque"),
        )
    ):
        if k:
            page.get_by_test_id("btn-examples").click()
        page.get_by_test_id(f"example-{name}").click()
        expect(page.get_by_test_id(f"node-{node}")).to_be_visible()
        page.wait_for_function(ALL_NODES_INSIDE, polling=200)
        expect(page.get_by_test_id("why-not")).to_have_count(0, timeout=10_000)
        page.get_by_test_id("tab-results").click()
        run_to_end(page)
        expect(page.get_by_test_id("event-item")).to_have_count(0)
        assert points(page, "speeds") > 50
        lines = page.locator("[data-testid='chart-speeds'] .scatterlayer path.js-line")
        expect(lines).to_have_count(MASSES[name])  # one speed per mass, drawn
        shot(f"{k + 1:02d}-{name}")
    # the eddy current brake's disc temperature has its chart, its moment is a series
    assert points(page, "temperatures") > 50
    assert points(page, "moments") > 50
    assert page.context.errors == []  # type: ignore[attr-defined]


def test_the_brake_loop_example_holds_until_its_least_cut(
    page: Page, server: str, shot: Shot
) -> None:
    # the classroom example of a statically indeterminate set: it opens from the gallery,
    # runs, and lets go only at 1.2 s (BA and C; BB holds), not where its least-squares
    # split passes BA's limit (0.96 s)
    open_app(page, server)
    page.get_by_test_id("example-brake_loop").click()
    expect(page.get_by_test_id("node-C")).to_be_visible()
    page.wait_for_function(ALL_NODES_INSIDE, polling=200)
    expect(page.get_by_test_id("why-not")).to_have_count(0, timeout=10_000)
    page.get_by_test_id("tab-results").click()
    run_to_end(page)
    events = page.get_by_test_id("event-item")
    expect(events).to_have_text(["BA unlock @ 1.2000 s", "C unlock @ 1.2000 s"])
    assert points(page, "speeds") > 50
    shot("brake-loop")
    assert page.context.errors == []  # type: ignore[attr-defined]
