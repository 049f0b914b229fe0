"""Each kind of view in a real headless Chromium: it loads with no JavaScript error, its step
control (the slider; the task menu of an object view) changes what is drawn, a screenshot is
saved; and every view loads with the network blocked."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest

from .conftest import chrome

WAIT_S = 30.0


def wait_for(driver: Any, script: str, what: str, timeout: float = WAIT_S) -> Any:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        v = driver.execute_script(script)
        if v:
            return v
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def open_page(driver: Any, path: Path, fig_id: str) -> None:
    driver.get(path.resolve().as_uri())
    wait_for(driver, f"var e=document.getElementById('{fig_id}');return e&&e.dataset.ready",
             f"{fig_id} to be drawn")


def js_errors(driver: Any) -> list[str]:
    errs = list(driver.execute_script("return window.vftwinErrors || ['no error hook']"))
    errs += [m["message"] for m in driver.get_log("browser") if m["level"] == "SEVERE"]
    return errs


def drawn(driver: Any, fig_id: str) -> dict[str, Any]:
    """What the figure draws now: its caption and the coordinates of the step's traces."""
    return driver.execute_script(f"""
        var gd = document.getElementById('{fig_id}');
        var ann = (gd.layout.annotations || []).map(a => a.text).join('|');
        var shown = gd.data.filter(t => t.visible !== false)
                           .map(t => [t.name, (t.x || []).length, JSON.stringify(t.x).length,
                                      (t.line || {{}}).color || null]);
        return {{caption: ann, traces: JSON.stringify(shown),
                 svgText: gd.querySelector('.annotation-text') ?
                          gd.querySelector('.annotation-text').textContent : ''}};""")


def click_last_slider_step(driver: Any, fig_id: str) -> None:
    from selenium.webdriver.common.action_chains import ActionChains

    rail = driver.find_element(
        "css selector", f"#{fig_id} .slider-container .slider-rail-touch-rect")
    w = rail.size["width"]
    ActionChains(driver).move_to_element_with_offset(rail, int(w / 2) - 3, 0).click().perform()


@pytest.mark.parametrize("kind", ["plan", "trial"])
def test_steps_view_loads_and_the_slider_changes_the_drawing(browser, views, screenshots, kind):
    fig = f"fig-{kind}"
    open_page(browser, views[kind], fig)
    assert js_errors(browser) == []
    before = drawn(browser, fig)
    assert "start grasp" in before["svgText"]
    browser.save_screenshot(str(screenshots / f"{kind}_start.png"))
    click_last_slider_step(browser, fig)
    n = browser.execute_script(f"return document.getElementById('{fig}')._transitionData"
                               f"._frames.length") - 1
    after = wait_for(browser, f"""var t = document.querySelector('#{fig} .annotation-text');
        return t && t.textContent.indexOf('step {n} of {n}') >= 0 && t.textContent""",
                     f"the caption of step {n}")
    now = drawn(browser, fig)
    assert now["traces"] != before["traces"], "the pads and contacts did not move"
    if kind == "trial":
        page = browser.find_element("tag name", "body").text
        assert "DROPPED at step" in page
        assert "not executed" in after or "DROPPED" in after
    browser.save_screenshot(str(screenshots / f"{kind}_last_step.png"))
    assert js_errors(browser) == []


def test_object_view_task_menu_changes_the_regions(browser, views, screenshots):
    open_page(browser, views["object"], "fig-object")
    assert js_errors(browser) == []
    before = drawn(browser, "fig-object")
    browser.save_screenshot(str(screenshots / "object_all_regions.png"))
    browser.find_element("css selector", "#fig-object .updatemenu-header").click()
    buttons = browser.find_elements("css selector", "#fig-object .updatemenu-dropdown-button")
    labels = [b.text for b in buttons]
    assert "task 1" in labels, labels
    buttons[labels.index("task 1")].click()
    wait_for(browser, "return document.querySelector('#fig-object .annotation-text')"
                      ".textContent.indexOf('start on faces') >= 0", "the task 1 caption")
    after = drawn(browser, "fig-object")
    assert after["traces"] != before["traces"]
    assert "start contact" in after["traces"]
    browser.save_screenshot(str(screenshots / "object_task1.png"))
    assert js_errors(browser) == []


def test_campaign_view_links_each_task_to_its_plan(browser, views, screenshots):
    open_page(browser, views["campaign"], "fig-failure")
    assert js_errors(browser) == []
    body = browser.find_element("tag name", "body").text
    assert "trust" in body or "check" in body or "avoid" in body
    browser.save_screenshot(str(screenshots / "campaign.png"))
    link = browser.find_element("css selector", "table a[href^='#plan-']")
    anchor = link.get_attribute("href").split("#", 1)[1]
    link.click()
    fig = f"fig-{anchor}"
    wait_for(browser, f"var e=document.getElementById('{fig}');return e&&e.dataset.ready",
             "the linked plan's figure")
    assert browser.execute_script(f"return document.getElementById('{anchor}').open")
    before = drawn(browser, fig)
    browser.execute_script(f"document.getElementById('{fig}').scrollIntoView()")
    click_last_slider_step(browser, fig)
    wait_for(browser, f"var t=document.querySelector('#{fig} .annotation-text');"
                      "return t && t.textContent.indexOf(' of ') >= 0", "a step caption")
    assert drawn(browser, fig)["traces"] != before["traces"]
    browser.save_screenshot(str(screenshots / "campaign_plan.png"))
    assert js_errors(browser) == []


def test_every_view_loads_with_the_network_blocked(views):
    d = chrome(offline=True)
    try:
        from selenium.common.exceptions import WebDriverException

        try:  # the block works: a page from the network does not load
            d.get("https://example.com/")
            blocked = "example domain" not in d.find_element("tag name", "body").text.lower()
        except WebDriverException as e:
            blocked = "ERR_" in str(e)
        assert blocked
        d.get_log("browser")  # drop that failure's messages
        for kind, path in views.items():
            fig = {"object": "fig-object", "plan": "fig-plan", "trial": "fig-trial",
                   "campaign": "fig-failure"}[kind]
            open_page(d, path, fig)
            assert d.execute_script("return typeof Plotly") == "object"
            errs = d.execute_script("return window.vftwinErrors")
            severe = [m["message"] for m in d.get_log("browser") if m["level"] == "SEVERE"]
            assert errs == [] and severe == [], (kind, errs, severe)
            n_svg = d.execute_script(f"return document.querySelectorAll('#{fig} svg').length")
            assert n_svg > 0, kind
    finally:
        d.quit()
