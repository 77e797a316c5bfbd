"""Issue 11, items 7-8: the canvas and the charts read well."""

from __future__ import annotations

from pathlib import Path

from playwright.sync_api import Page, expect

from tests.e2e.helpers import (
    ALL_NODES_INSIDE,
    Shot,
    centre,
    close_gallery,
    drop,
    import_scheme,
    open_app,
    run_to_end,
)


def test_canvas_keeps_drops_in_place_and_fits_examples(page: Page, server: str, shot: Shot) -> None:
    open_app(page, server)
    close_gallery(page)
    canvas = page.get_by_test_id("canvas").bounding_box()
    assert canvas is not None
    drop(page, "mass", 300, 200)
    first = page.get_by_test_id("node-J1")
    expect(first).to_be_visible()
    drop(page, "mass", 600, 200)
    expect(page.get_by_test_id("node-J2")).to_be_visible()
    # the first item stays where it was dropped (it used to jump to the centre)
    x, y = centre(first)
    assert abs(x - (canvas["x"] + 300)) < 40 and abs(y - (canvas["y"] + 200)) < 60, (x, y)
    # inertia reads as a quantity, not as an id
    expect(first.locator(".node-sub")).to_have_text("1 kg·m²")
    # an example is fitted to the view, with readable labels
    page.get_by_test_id("btn-examples").click()
    page.get_by_test_id("example-mzkt7922").click()
    expect(page.locator(".vs-mass")).to_have_count(11)
    page.wait_for_function(ALL_NODES_INSIDE, polling=200)
    heights = page.locator(".vs-mass .node-title").evaluate_all(
        "els => els.map(e => parseFloat(getComputedStyle(e).fontSize)"
        " * e.getBoundingClientRect().width / e.offsetWidth)"
    )
    assert min(heights) >= 9, heights  # on-screen font size in px (was 6 px)
    shot("01-mzkt-fitted")


def test_charts_name_series_by_label_with_units(page: Page, server: str, shot: Shot) -> None:
    open_app(page, server)
    page.get_by_test_id("example-case3").click()
    expect(page.get_by_test_id("node-F1")).to_be_visible()  # opened (it is fetched first)
    run_to_end(page)
    speeds = page.get_by_test_id("chart-speeds")
    expect(speeds.locator(".legendtext", has_text="engine + sun").first).to_be_attached()
    expect(speeds.locator(".ytitle")).to_have_text("ω, rad/s")
    page.get_by_test_id("speed-unit").select_option("rpm")
    expect(speeds.locator(".ytitle")).to_have_text("n, rpm")
    # per-area friction power has its own chart, with its unit
    expect(page.get_by_test_id("chart-specific").locator(".ytitle").first).to_have_text(
        "power, W/m²"
    )
    # clicking a mass does not hide the other charts' series
    page.get_by_test_id("node-J1").locator(".node-title").click()
    expect(page.get_by_test_id("chart-clutches").locator(".legendtoggle").first).to_be_attached()
    visible = page.get_by_test_id("chart-clutches").locator(".scatterlayer .trace")
    expect(visible.first).to_be_visible()
    # a tick-list of series: unticking one hides it from its chart
    drawn = speeds.locator(".scatterlayer .trace")
    n = drawn.count()
    page.get_by_test_id("series-list").locator("summary").click()
    page.get_by_test_id("series-omega.J1").uncheck()
    expect(drawn).to_have_count(n - 1)
    page.get_by_test_id("series-omega.J1").check()
    expect(drawn).to_have_count(n)
    page.get_by_test_id("chart-height").select_option("600")
    box = speeds.bounding_box()
    assert box is not None and box["height"] >= 580, box
    shot("01-charts")


def test_error_messages_stay_inside_the_canvas(page: Page, server: str, tmp_path: Path) -> None:
    """An item in error at the right edge opens its message to its left, not cut off."""
    scheme = {
        "format": "vsdyn.scheme/1",
        "name": "edge",
        "masses": [
            {"id": "J1", "inertia": 1.0, "x": 0, "y": 0},
            {"id": "J2", "inertia": 0.0, "x": 900, "y": 0},
        ],
        "devices": [
            {"id": "F1", "kind": "clutch", "links": ["J1", "J2"], "capacity": 1, "x": 400, "y": 0}
        ],
        "simulation": {"t_end": 1.0},
    }
    open_app(page, server)
    close_gallery(page)
    import_scheme(page, tmp_path, scheme, "edge")
    page.wait_for_function(ALL_NODES_INSIDE, polling=200)
    # J2 (J = 0) is the rightmost item; its message is long
    box = page.get_by_test_id("node-J2").get_by_test_id("node-error")
    expect(box).to_be_visible(timeout=10_000)
    canvas = page.get_by_test_id("canvas").bounding_box()
    b = box.bounding_box()
    assert canvas is not None and b is not None
    assert b["x"] >= canvas["x"] and b["x"] + b["width"] <= canvas["x"] + canvas["width"], (
        b,
        canvas,
    )
