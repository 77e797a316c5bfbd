"""Issue 11: classroom mode (items 10, 11), responsiveness (5, 6), keyboard (9)."""

from __future__ import annotations

import re
from pathlib import Path

from playwright.sync_api import Page, expect

from tests.e2e.helpers import (
    ALL_NODES_INSIDE,
    RUN_TIMEOUT,
    Shot,
    close_gallery,
    open_app,
    run_to_end,
    select,
    set_field,
    start_run,
)


def open_example(page: Page, name: str) -> None:
    if not page.get_by_test_id("examples-dialog").is_visible():
        page.get_by_test_id("btn-examples").click()
    page.get_by_test_id(f"example-{name}").click()
    expect(page.get_by_test_id("examples-dialog")).to_be_hidden()


A11 = r"a_{\mathrm{F1},\mathrm{F1}} = \frac{1}{J_{1}} + \frac{1}{J_{2}} = "


def test_equations_of_the_drawn_scheme(page: Page, server: str, shot: Shot) -> None:
    page.context.grant_permissions(["clipboard-read", "clipboard-write"])
    open_app(page, server)
    open_example(page, "case3")
    page.get_by_test_id("tab-equations").click()
    eqs = page.get_by_test_id("equations")
    expect(eqs).to_be_visible(timeout=20_000)
    # KaTeX rendered every section of the paper's notation
    for section in ["srm", "a", "internal", "motion", "elastic", "logic"]:
        expect(page.get_by_test_id(f"eq-{section}").locator(".katex").first).to_be_visible()
    latex = page.get_by_test_id("eq-latex")
    # case3: a_F1F1 = 1/J1 + 1/J2 = 1/0.4 + 1/0.08 = 15
    expect(latex).to_have_value(re.compile(re.escape(A11 + "15")))
    expect(page.get_by_test_id("eq-motion-J1")).to_contain_text("ω")
    shot("01-equations")
    # the equations follow an edit: J1 = 0.5 gives a_F1F1 = 2 + 12.5 = 14.5
    select(page, "J1")
    set_field(page, "f-inertia", "0.5")
    expect(latex).to_have_value(re.compile(re.escape(A11 + "14.5")), timeout=10_000)
    # copyable as LaTeX
    page.get_by_test_id("eq-copy").click()
    expect(page.get_by_role("status")).to_contain_text("copied")
    copied = page.evaluate("navigator.clipboard.readText()")
    assert copied == latex.input_value() and r"\begin{gather*}" in copied
    # after a run: the state λ is shown; F1 locked and F2 released at the end of the shift, so
    # the unlock condition (21) of F1 and the lock condition (22) of F2 are the current ones
    run_to_end(page)
    page.get_by_test_id("tab-equations").click()
    expect(page.get_by_test_id("eq-state")).to_contain_text("F1 locked")
    expect(page.get_by_test_id("eq-state")).to_contain_text("F2 slipping")
    expect(page.get_by_test_id("eq-logic-F1-21")).to_have_attribute("data-current", "true")
    expect(page.get_by_test_id("eq-logic-F2-22")).to_have_attribute("data-current", "true")
    expect(page.get_by_test_id("eq-logic-F2-21")).to_have_attribute("data-current", "false")
    expect(page.get_by_test_id("eq-int-F2")).to_have_attribute("data-lambda", "1")
    expect(page.locator(".eq-current").first).to_be_visible()
    shot("02-equations-state")


def test_share_by_link_and_presentation_view(page: Page, server: str, shot: Shot) -> None:
    open_app(page, server)
    open_example(page, "case3")
    page.get_by_label("Scheme name").fill("Lecture 3")
    select(page, "J4")
    set_field(page, "f-inertia", "7.5")
    page.get_by_test_id("btn-share").click()
    page.get_by_test_id("share-present").check()
    url = page.get_by_test_id("share-url").input_value()
    assert "#s=" in url and url.endswith("&view=present")
    page.keyboard.press("Escape")
    expect(page.get_by_test_id("share-dialog")).to_have_count(0)
    # a student opens the link in a fresh browser: same scheme, presentation view, no request
    # carries the scheme (it lives in the fragment)
    student = page.context.browser.new_context(viewport={"width": 1500, "height": 950})  # type: ignore[union-attr]
    try:
        other = student.new_page()
        sent: list[str] = []
        other.on("request", lambda r: sent.append(r.url))
        other.goto(url)
        expect(other.get_by_label("Scheme name")).to_have_value("Lecture 3")
        expect(other.locator(".vs-mass")).to_have_count(4)
        expect(other.get_by_test_id("app")).to_have_class(re.compile(r"\bpresent\b"))
        expect(other.get_by_test_id("examples-dialog")).to_have_count(0)
        assert all("#" not in u and "s=" not in u for u in sent), sent
        # larger fonts: the presentation view
        size = other.evaluate(
            "parseFloat(getComputedStyle(document.querySelector('.app')).fontSize)"
        )
        assert size >= 18
        # the canvas takes the whole width, the scheme fitted in it
        canvas = other.get_by_test_id("canvas").bounding_box()
        assert canvas is not None and canvas["width"] > 1200, canvas
        other.wait_for_function(ALL_NODES_INSIDE, polling=200)
        run_to_end(other)
        chart = other.locator("[data-testid='chart-speeds'] .main-svg").first
        expect(chart).to_be_visible()
        box = other.get_by_test_id("chart-speeds").bounding_box()
        assert box is not None and box["height"] >= 440, box
        other.screenshot(path=str(shot("01-teacher").parent / "02-student-present.png"))
        # the J4 edit came through the link
        other.get_by_test_id("btn-present").click()
        expect(other.get_by_test_id("app")).not_to_have_class(re.compile(r"\bpresent\b"))
        select(other, "J4")
        expect(other.get_by_test_id("f-inertia")).to_have_value("7.5")
    finally:
        student.close()


def test_keyboard_palette_dialogs_and_no_cloud_button(page: Page, server: str, shot: Shot) -> None:
    open_app(page, server)
    dialog = page.get_by_test_id("examples-dialog")
    expect(dialog).to_be_visible()
    # focus is in the dialog and stays there; Escape closes it
    for _ in range(30):
        page.keyboard.press("Tab")
        assert page.evaluate(
            "document.querySelector(\"[data-testid='examples-dialog']\")"
            ".contains(document.activeElement)"
        )
    page.keyboard.press("Escape")
    expect(dialog).to_have_count(0)
    # add a mass and a clutch from the palette with the keyboard
    page.get_by_test_id("palette-mass").focus()
    page.keyboard.press("Enter")
    expect(page.get_by_test_id("node-J1")).to_be_visible()
    page.get_by_test_id("palette-device:clutch").focus()
    page.keyboard.press("Enter")
    expect(page.get_by_test_id("node-F1")).to_be_visible()
    expect(page.get_by_role("button", name="Undo", exact=True)).to_be_enabled()
    expect(page.get_by_role("button", name="Redo", exact=True)).to_be_disabled()
    # the charts' mode bars are out of the tab order and have no cloud / share button
    open_example(page, "case1")
    run_to_end(page)
    expect(page.locator("[data-testid='chart-speeds'] .main-svg").first).to_be_visible()
    expect(page.locator(".modebar-btn").first).to_be_attached()
    expect(
        page.locator(
            ".modebar-btn[data-title*='Cloud' i], .modebar-btn[data-title*='Chart Studio' i]"
        )
    ).to_have_count(0)
    expect(page.locator(".modebar-btn:not([tabindex='-1'])")).to_have_count(0)
    shot("01-keyboard")


LONG_TASKS = """() => {
  window.__long = [];
  new PerformanceObserver((list) => {
    for (const e of list.getEntries()) window.__long.push(e.duration);
  }).observe({ type: "longtask", buffered: false });
}"""


def test_a_long_run_keeps_the_page_responsive(page: Page, server: str, shot: Shot) -> None:
    """Item 5: MZKT, 3600 s simulated, output every 0.05 s (72 001 rows of 48 series)."""
    open_app(page, server)
    open_example(page, "mzkt7922")
    set_field(page, "f-output_interval", "0.05")
    set_field(page, "f-t_end", "3600")
    page.evaluate(LONG_TASKS)
    t0 = page.evaluate("performance.now()")
    start_run(page)
    status = page.get_by_test_id("run-status")
    expect(status).to_have_attribute("data-status", "finished", timeout=RUN_TIMEOUT)
    wall = (page.evaluate("performance.now()") - t0) / 1000
    long_tasks: list[float] = page.evaluate("window.__long")
    assert int(page.get_by_test_id("chart-speeds").get_attribute("data-points") or 0) == 72001
    drawn = int(page.get_by_test_id("chart-speeds").get_attribute("data-drawn") or 0)
    print(
        f"\nlong run: {wall:.1f} s in the page, {len(long_tasks)} long tasks, "
        f"longest {max(long_tasks, default=0):.0f} ms, total {sum(long_tasks):.0f} ms; "
        f"drawn {drawn} of 72001 points per trace"
    )
    assert 0 < drawn <= 4 * 2000 + 2, drawn  # decimated: at most 4 points per pixel column
    # the page never froze: on this shared 2-core machine a generous bound (target 200 ms)
    assert max(long_tasks, default=0) < 600, long_tasks
    assert sum(long_tasks) < 0.5 * wall * 1000, long_tasks
    shot("01-long-run")

    # Stop takes effect at once, even while a long run streams
    start_run(page)
    page.wait_for_function(
        "Number(document.querySelector(\"[data-testid='chart-speeds']\")?.dataset.points) > 1000"
        " && document.querySelector(\"[data-testid='run-status']\").dataset.status === 'running'",
        timeout=RUN_TIMEOUT,
        polling=200,
    )
    page.evaluate(
        """() => { window.__stopAt = null;
        const s = document.querySelector("[data-testid='run-status']");
        new MutationObserver(() => {
          if (s.dataset.status === 'stopped' && window.__stopAt === null)
            window.__stopAt = performance.now();
        }).observe(s, { attributes: true }); }"""
    )
    clicked = page.evaluate(
        "() => { const t = performance.now();"
        " document.querySelector(\"[data-testid='btn-stop']\").click(); return t; }"
    )
    expect(status).to_have_attribute("data-status", "stopped", timeout=30_000)
    stop_ms = page.evaluate("window.__stopAt") - clicked
    print(f"stop took {stop_ms:.0f} ms")
    assert stop_ms < 1500, stop_ms  # target 300 ms; bound generous for a shared machine


def test_first_chart_soon_after_run_on_a_cold_page(page: Page, server: str) -> None:
    """Item 6: Plotly's partial bundle is fetched in parallel with the editor."""
    open_app(page, server)
    close_gallery(page)
    open_example(page, "case1")
    t0 = page.evaluate("performance.now()")
    start_run(page)
    expect(page.locator("[data-testid='chart-speeds'] .main-svg").first).to_be_visible(
        timeout=RUN_TIMEOUT
    )
    first = page.evaluate("performance.now()") - t0
    sizes = page.evaluate(
        "performance.getEntriesByType('resource').filter(e => e.name.includes('plotly'))"
        ".map(e => e.encodedBodySize || e.transferSize || e.decodedBodySize)"
    )
    print(f"\nfirst chart {first:.0f} ms after Run; plotly bundle {sizes} bytes")
    assert sizes and max(sizes) < 2_000_000, sizes  # the basic bundle, not the 4.6 MB one
    assert first < 5000, first


AXE = Path(__file__).resolve().parents[2] / "node_modules" / "axe-core" / "axe.min.js"
AXE_RUN = """async () => {
  const r = await axe.run(document, { resultTypes: ["violations"] });
  return r.violations.map((v) => `${v.id} (${v.impact}): ${v.nodes.slice(0, 3)
    .map((n) => n.target.join(" ")).join(", ")}`);
}"""


def axe_violations(page: Page) -> list[str]:
    if not page.evaluate("typeof window.axe !== 'undefined'"):
        # evaluated, not added as an inline <script> (the page's CSP forbids inline scripts)
        page.evaluate(AXE.read_text(encoding="utf-8") + "\n;true")
    return list(page.evaluate(AXE_RUN))


def test_accessibility_checks_pass(page: Page, server: str) -> None:
    """axe-core (the engine of @axe-core/playwright) on the gallery, the editor with results, the
    equations tab and the share dialog: no violation."""
    assert AXE.is_file(), f"{AXE} is missing: npm ci installs it (devDependency axe-core)"
    open_app(page, server)
    assert axe_violations(page) == []
    page.get_by_test_id("example-case3").click()
    expect(page.get_by_test_id("node-F1")).to_be_visible()  # opened (it is fetched first)
    run_to_end(page)
    expect(page.locator("[data-testid='chart-speeds'] .main-svg").first).to_be_visible()
    assert axe_violations(page) == []
    page.get_by_test_id("tab-equations").click()
    expect(page.get_by_test_id("equations")).to_be_visible(timeout=20_000)
    assert axe_violations(page) == []
    page.get_by_test_id("btn-share").click()
    expect(page.get_by_test_id("share-dialog")).to_be_visible()
    assert axe_violations(page) == []
