"""The Study panel (issue 10, item 2, the editor part) against the real service: parameters
picked on the canvas, figures chosen, the study run with its progress, cancelled, and its
chart (a heat map for two parameters, a line for one, parallel coordinates for three); a click
on a point opens that run's charts, which are the service's run of that variant."""

from __future__ import annotations

import json
import re
import urllib.request
from typing import Any

from playwright.sync_api import Page, expect

from tests.e2e.helpers import RUN_TIMEOUT, open_app, select, set_field
from tests.e2e.test_classroom import axe_violations

# where a data point of the study chart is on the page (Plotly's axes map data to pixels)
POINT = """([x, y]) => {
  const gd = document.querySelector("[data-testid=study-chart]");
  const xa = gd._fullLayout.xaxis, ya = gd._fullLayout.yaxis, r = gd.getBoundingClientRect();
  return [r.left + xa._offset + xa.d2p(x), r.top + ya._offset + ya.d2p(y)]; }"""

# the speeds chart's traces: name -> last value
SPEEDS = """() => Object.fromEntries(document.querySelector("[data-testid='chart-speeds']").data
  .map((t) => [t.name.split(" ")[1], t.y[t.y.length - 1]]))"""


def get(server: str, path: str) -> Any:
    with urllib.request.urlopen(server + path, timeout=60) as r:
        return json.loads(r.read())


def open_mzkt(page: Page) -> None:
    """Open the MZKT-7922 example from the gallery and wait until its last mass is drawn
    (on a busy server the example's fetch can take a while); a click the gallery did not
    take yet is made again."""
    for _ in range(3):
        example = page.get_by_test_id("example-mzkt7922")
        if example.count():
            example.click()
        try:
            expect(page.get_by_test_id("node-J11")).to_be_visible(timeout=30_000)
            return
        except AssertionError:
            continue
    expect(page.get_by_test_id("node-J11")).to_be_visible()


def add_to_study(page: Page, item: str, ref: str) -> None:
    select(page, item)
    page.get_by_test_id("param-pick").select_option(ref)
    page.get_by_test_id("add-to-study").click()
    expect(page.get_by_test_id("tab-study")).to_have_attribute("aria-selected", "true")
    expect(page.get_by_test_id(f"study-param-{ref.replace('.', '-')}")).to_be_visible()


def set_range(page: Page, ref: str, start: str, stop: str, num: str) -> None:
    tid = f"study-param-{ref.replace('.', '-')}"
    page.get_by_test_id(f"{tid}-start").fill(start)
    page.get_by_test_id(f"{tid}-stop").fill(stop)
    page.get_by_test_id(f"{tid}-num").fill(num)


def study_id(page: Page) -> int:
    href = page.get_by_test_id("study-csv").get_attribute("href") or ""
    m = re.search(r"/api/studies/(\d+)/results.csv", href)
    assert m, href
    return int(m.group(1))


def test_two_parameters_heat_map_and_a_click_opens_that_run(page: Page, server: str) -> None:
    open_app(page, server)
    open_mzkt(page)
    add_to_study(page, "F2", "F2.capacity")
    expect(page.get_by_test_id("study-run")).to_be_disabled()  # no figure yet
    expect(page.get_by_test_id("study-errors")).to_contain_text("figures: add at least one")
    set_range(page, "F2.capacity", "2000", "4000", "3")
    add_to_study(page, "F1", "F1.engagement.table.2.0")
    set_range(page, "F1.engagement.table.2.0", "1.35", "1.55", "3")

    page.get_by_test_id("study-add-figure").click()  # a shift duration first
    page.get_by_test_id("study-figure-0-release").select_option("F1")
    page.get_by_test_id("study-figure-0-apply").select_option("F2")
    page.get_by_test_id("study-add-figure").click()
    page.get_by_test_id("study-figure-1-kind").select_option("peak_torque")
    page.get_by_test_id("study-figure-1-device").select_option("E3")
    run = page.get_by_test_id("study-run")
    expect(run).to_have_text("▶ Run study (9 runs)")
    run.click()
    status = page.get_by_test_id("study-status")
    expect(status).to_have_attribute("data-status", "done", timeout=RUN_TIMEOUT)
    expect(status).to_contain_text("9 of 9")
    chart = page.get_by_test_id("study-chart")
    expect(chart).to_have_attribute("data-kind", "heatmap")
    assert axe_violations(page) == []

    # the heat map is the service's results: columns, then the figure over the grid
    sid = study_id(page)
    res = get(server, f"/api/studies/{sid}/results")
    assert res["columns"] == [
        "F2.capacity",
        "F1.engagement.table.2.0",
        "shift_duration.F1.F2",
        "peak_torque.E3",
    ]
    z = chart.evaluate("(gd) => gd.data[0].z")
    # grid: the first parameter varies slowest; the heat map's x is F2.capacity, y the time
    assert z == [[res["rows"][3 * i + j][2] for i in range(3)] for j in range(3)]
    assert all(isinstance(v, float) and 0 < v < 1.5 for row in z for v in row)
    # the other figure
    page.get_by_test_id("study-figure").select_option("peak_torque.E3")
    expect(chart).to_have_attribute("data-kind", "heatmap")
    page.wait_for_function(
        "(v) => document.querySelector('[data-testid=study-chart]')?.data?.[0]?.z?.[0]?.[0] === v",
        arg=res["rows"][0][3],
        polling=200,
    )

    # a click on the cell F2.capacity = 4000, t = 1.55 opens run 3·2 + 2 = 8
    x, y = page.evaluate(POINT, [4000, 1.55])
    page.mouse.click(x, y)
    expect(page.get_by_test_id("tab-results")).to_have_attribute("aria-selected", "true")
    expect(page.get_by_test_id("run-status")).to_contain_text(f"study #{sid}, run 8")
    expect(page.get_by_test_id("run-status")).to_contain_text("F2.capacity = 4000")
    expect(page.get_by_test_id("chart-speeds").locator(".main-svg").first).to_be_visible()
    page.wait_for_function(
        "() => document.querySelector(\"[data-testid='chart-speeds']\")?.data", polling=200
    )
    drawn = page.evaluate(SPEEDS)
    direct = get(server, f"/api/studies/{sid}/runs/8")
    assert drawn and all(drawn[m] == direct["series"][f"omega.{m}"][-1] for m in drawn)
    other = get(server, f"/api/studies/{sid}/runs/0")
    assert drawn["J11"] != other["series"]["omega.J11"][-1]

    # with the keyboard: the table of the runs has a button per run
    page.get_by_test_id("tab-study").click()
    page.get_by_test_id("study-table").locator("summary").click()
    page.get_by_test_id("study-open-0").focus()
    page.keyboard.press("Enter")
    expect(page.get_by_test_id("run-status")).to_contain_text(f"study #{sid}, run 0:")


def test_one_parameter_line_progress_and_cancel(page: Page, server: str) -> None:
    open_app(page, server)
    open_mzkt(page)
    # 100 s runs: the study takes long enough to be cancelled while it runs
    set_field(page, "f-t_end", "100")
    set_field(page, "f-output_interval", "0.5")
    add_to_study(page, "J11", "J11.inertia")
    tid = "study-param-J11-inertia"
    page.get_by_test_id(f"{tid}-mode").select_option("values")
    values = " ".join(str(200 + 2 * k) for k in range(60))
    page.get_by_test_id(f"{tid}-values").fill(values)
    page.get_by_test_id("study-add-figure").click()
    page.get_by_test_id("study-figure-0-kind").select_option("final_speed")
    page.get_by_test_id("study-figure-0-mass").select_option("J11")
    page.get_by_test_id("study-run").click()
    status = page.get_by_test_id("study-status")
    # progress is shown as the runs finish
    page.wait_for_function(
        "() => { const el = document.querySelector('[data-testid=study-status]');"
        " return !!el && /running: [1-9]\\d* of 60/.test(el.textContent); }",
        timeout=RUN_TIMEOUT,
        polling=200,
    )
    page.get_by_test_id("study-cancel").click()
    expect(status).to_have_attribute("data-status", "cancelled", timeout=60_000)
    sid = study_id(page)
    res = get(server, f"/api/studies/{sid}/results")
    assert res["status"] == "cancelled" and 0 < res["done"] < 60
    expect(status).to_contain_text(f"cancelled: {res['done']} of 60")
    expect(page.get_by_test_id("study-chart")).to_have_attribute("data-kind", "line")
    line = page.get_by_test_id("study-chart").evaluate("(gd) => gd.data[0]")
    done = [r for r in res["rows"] if r[1] is not None]
    assert line["x"] == sorted(r[0] for r in done)
    assert line["y"] == [r[1] for r in sorted(done)]
    assert line["customdata"] == [res["rows"].index(r) for r in sorted(done)]
    expect(page.get_by_test_id("study-run")).to_be_enabled()

    # after a reload the set-up and the study are there again
    page.reload()
    page.get_by_test_id("tab-study").click()
    expect(page.get_by_test_id(f"{tid}-values")).to_have_value(values)
    expect(status).to_contain_text(f"cancelled: {res['done']} of 60")
    expect(page.get_by_test_id("study-chart")).to_have_attribute("data-kind", "line")


def test_three_parameters_parallel_coordinates(page: Page, server: str) -> None:
    open_app(page, server)
    open_mzkt(page)
    add_to_study(page, "F2", "F2.capacity")
    add_to_study(page, "F1", "F1.capacity")
    add_to_study(page, "J11", "J11.inertia")
    page.get_by_test_id("study-design-random").check()
    page.get_by_test_id("study-samples").fill("8")
    page.get_by_test_id("study-add-figure").click()
    page.get_by_test_id("study-figure-0-release").select_option("F1")
    page.get_by_test_id("study-figure-0-apply").select_option("F2")
    expect(page.get_by_test_id("study-run")).to_have_text("▶ Run study (8 runs)")
    page.get_by_test_id("study-run").click()
    expect(page.get_by_test_id("study-status")).to_have_attribute(
        "data-status", "done", timeout=RUN_TIMEOUT
    )
    chart = page.get_by_test_id("study-chart")
    expect(chart).to_have_attribute("data-kind", "parallel")
    sid = study_id(page)
    res = get(server, f"/api/studies/{sid}/results")
    runs = chart.evaluate(
        "(gd) => [...new Set(gd.data.flatMap((t) => t.customdata).filter((v) => v !== null))]"
    )
    defined = [i for i, r in enumerate(res["rows"]) if r[3] is not None]
    assert sorted(runs) == defined and len(defined) >= 6
    # a click on a run's point on the figure's axis opens it
    trace = chart.evaluate("(gd) => gd.data[0]")
    index = trace["customdata"][3]
    x, y = page.evaluate(POINT, [trace["x"][3], trace["y"][3]])
    page.mouse.click(x, y)
    expect(page.get_by_test_id("run-status")).to_contain_text(f"study #{sid}, run {index}:")
