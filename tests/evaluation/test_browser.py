"""The leaderboard page in a real headless browser (Debian's chromium through selenium and chromedriver): it loads
without console errors or network requests, shows one table row per entry, sorting by a column works, the table fits
a 1280 px window, the replay viewer animates and seeks, the description links resolve and the CSP is enforced.
Skipped when chromium, chromedriver or selenium is missing (CI installs them)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from marinetraffic.evaluation import leaderboard, runner

CHROMEDRIVER = Path("/usr/bin/chromedriver")
MINI = """\
name: mini-v1
split: public
description: two short episodes
thumbnails: [dynamic-2-v1]
entries:
  - {scenario: static-line-1-v1, seeds: [0]}
  - {scenario: dynamic-2-v1, seeds: [0]}
"""


@pytest.fixture(scope="module")
def driver():
    webdriver = pytest.importorskip("selenium.webdriver")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None or not CHROMEDRIVER.exists():
        pytest.skip("chromium / chromedriver not installed (apt-get install -y chromium chromium-driver)")
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-dev-shm-usage", "--window-size=1280,1600"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    browser = webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=options)
    yield browser
    browser.quit()


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    root = tmp_path_factory.mktemp("page")
    suite = root / "mini-v1.yaml"
    suite.write_text(MINI)
    for policy in ("random", "los-pid", "hold-rudder"):
        runner.evaluate(policy, suite, out=root / "results" / f"{policy}.mini-v1.json", backend="serial")
    leaderboard.build(root / "results", root, verify=False)  # a test suite: rendering only
    return root / "index.html"


def _open(driver, path: Path):
    driver.get_log("browser")  # drop messages of earlier pages
    driver.get_log("performance")
    driver.get(path.as_uri())
    from selenium.webdriver.common.by import By

    return driver.find_elements(By.CSS_SELECTOR, "#board tbody tr")


def _no_errors_or_requests(driver, path: Path):
    errors = [m for m in driver.get_log("browser") if m["level"] in ("SEVERE", "WARNING")]
    assert errors == [], errors
    import json

    requested = set()
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        if message["method"] == "Network.requestWillBeSent":
            requested.add(message["params"]["request"]["url"])
    assert requested <= {path.as_uri()}, requested


def _column(driver, index: int) -> list[str]:
    return driver.execute_script(
        "return Array.from(document.querySelectorAll('#board tbody tr')).map("
        "r => r.cells[arguments[0]].getAttribute('data-sort'));", index)


def test_page_loads_with_one_row_per_entry_and_sorts(driver, page):
    from selenium.webdriver.common.by import By

    rows = _open(driver, page)
    assert len(rows) == 3
    _no_errors_or_requests(driver, page)
    assert driver.title == "marinetraffic leaderboard"
    assert len(driver.find_elements(By.CSS_SELECTOR, "svg.thumb")) == 3
    assert driver.find_element(By.ID, "family-chart").is_displayed()
    heads = driver.find_elements(By.CSS_SELECTOR, "#board thead th")
    names = [h.text for h in heads]
    score = names.index("Public")
    # ranked by score on load
    values = [float(v) for v in _column(driver, score)]
    assert values == sorted(values, reverse=True)
    policy = names.index("Policy")
    heads[policy].click()  # text column: ascending first
    assert _column(driver, policy) == sorted(_column(driver, policy))
    assert heads[policy].get_attribute("aria-sort") == "ascending"
    heads[policy].click()
    assert _column(driver, policy) == sorted(_column(driver, policy), reverse=True)
    heads[score].click()  # numbers: descending first, then ascending
    values = [float(v) for v in _column(driver, score)]
    assert values == sorted(values, reverse=True)
    heads[score].click()
    values = [float(v) for v in _column(driver, score)]
    assert values == sorted(values)
    assert len(driver.find_elements(By.CSS_SELECTOR, "#board tbody tr")) == 3  # sorting keeps every row
    _no_errors_or_requests(driver, page)


def test_committed_page_loads(driver):
    path = leaderboard.leaderboard_folder() / "index.html"
    results = list((leaderboard.leaderboard_folder() / "results").glob("*.json"))
    if not path.exists() or not results:
        pytest.skip("no committed leaderboard yet")
    policies = {p.name.split(".")[0] for p in results}
    rows = _open(driver, path)
    assert len(rows) == len(policies)
    _no_errors_or_requests(driver, path)


# ---- the score-v2 board on synthetic results (synthetic_board.py): width, links, replay, CSP -----------------------

@pytest.fixture(scope="module")
def board_page(tmp_path_factory):
    from synthetic_board import write_board

    root = tmp_path_factory.mktemp("board")
    leaderboard.build(write_board(root / "results"), root, verify=False)
    return root / "index.html"


def test_the_table_fits_a_1280_px_window(driver, board_page):
    driver.set_window_size(1280, 800)
    try:
        _open(driver, board_page)
        width = driver.execute_script("return window.innerWidth")
        assert width == 1280
        assert driver.execute_script("return document.documentElement.scrollWidth") <= 1280
        right = driver.execute_script("return document.getElementById('board').getBoundingClientRect().right")
        assert right <= driver.execute_script("return document.documentElement.clientWidth")
        heads = [h.text.replace("\n", " ") for h in driver.find_elements("css selector", "#board thead th")]
        assert heads[:5] == ["#", "Policy", "Public", "Held-out", "Δ LOS-PID"]
        assert {"Clear. med (L)", "Clear. p5 (L)", "Near miss", "Grounding", "Safe COLREG", "Undecided",
                "CR-GW"} <= set(heads)
        _no_errors_or_requests(driver, board_page)
    finally:
        driver.set_window_size(1280, 1600)


def test_new_columns_sort(driver, board_page):
    from selenium.webdriver.common.by import By

    _open(driver, board_page)
    heads = driver.find_elements(By.CSS_SELECTOR, "#board thead th")
    names = [h.text.replace("\n", " ") for h in heads]
    for column in ("Clear. p5 (L)", "Near miss", "Held-out"):
        index = names.index(column)
        heads[index].click()  # numbers: descending first, missing values last
        values = _column(driver, index)
        shown = [float(v) for v in values if v != ""]
        assert shown == sorted(shown, reverse=True) and values[len(shown):] == [""] * (len(values) - len(shown))
        heads[index].click()
        shown = [float(v) for v in _column(driver, index) if v != ""]
        assert shown == sorted(shown)
    assert len(driver.find_elements(By.CSS_SELECTOR, "#board tbody tr")) == 4
    _no_errors_or_requests(driver, board_page)


def _ship_positions(driver):
    return driver.execute_script(
        "return Array.from(document.querySelectorAll('#replay-view .ship-dot')).map("
        "c => [parseFloat(c.getAttribute('cx')), parseFloat(c.getAttribute('cy'))]);")


def test_the_replay_viewer_animates_and_seeks(driver, board_page):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    _open(driver, board_page)
    slider = driver.find_element(By.ID, "replay-time")
    start = _ship_positions(driver)
    assert len(start) == 2 and len(driver.find_elements(By.CSS_SELECTOR, "#replay-view polygon.ship")) == 2
    assert driver.find_element(By.CSS_SELECTOR, "#replay-view path.scale") is not None
    driver.find_element(By.ID, "replay-play").click()
    WebDriverWait(driver, 60).until(lambda d: float(slider.get_attribute("value")) >= 100)
    driver.find_element(By.ID, "replay-play").click()  # pause
    paused = float(slider.get_attribute("value"))
    moved = _ship_positions(driver)
    assert all(a != b for a, b in zip(start, moved))  # both ships moved (the target sails west at 5 m/s)
    assert driver.find_element(By.ID, "replay-clock").text.endswith(" s")  # time stamps: a clock in seconds
    assert float(slider.get_attribute("value")) == paused  # paused means paused
    # seeking to the end puts every ship on its last stored sample (the page's own data block)
    driver.execute_script("var s=document.getElementById('replay-time');s.value=1000;"
                          "s.dispatchEvent(new Event('input'));")
    data = driver.execute_script("return JSON.parse(document.getElementById('replay-data').textContent)")
    ships = data["episodes"][0]["ships"]
    end = _ship_positions(driver)
    for ship, (cx, cy) in zip(ships, end):
        x, y = ship["xy"][-1]
        assert (cx, cy) == pytest.approx((y, -x), abs=0.06)
    # another episode loads from its thumbnail
    figures = driver.find_elements(By.CSS_SELECTOR, "figure[data-replay]")
    assert len(figures) == 4
    figures[2].click()
    assert driver.find_element(By.ID, "replay-episode").get_attribute("value") == "2"
    assert _ship_positions(driver) != end or data["episodes"][2]["ships"] != ships
    _no_errors_or_requests(driver, board_page)


def test_description_links_resolve_and_the_csp_holds(driver, board_page):
    from selenium.webdriver.common.by import By

    from marinetraffic.viz.leaderboard_page import CSP

    _open(driver, board_page)
    csp = driver.find_element(By.CSS_SELECTOR, 'meta[http-equiv="Content-Security-Policy"]').get_attribute("content")
    assert csp == CSP and "default-src 'none'" in csp
    hrefs = driver.execute_script("return Array.from(document.querySelectorAll('a.card-link')).map(a => a.href)")
    assert len(hrefs) == 4
    from urllib.parse import unquote, urlparse

    for href in hrefs:
        assert href.startswith("file://") and Path(unquote(urlparse(href).path)).is_file()
    # an inline script the page did not ship would be refused: the policy is enforced, not just declared
    driver.execute_script("var s=document.createElement('script');s.src='https://example.invalid/x.js';"
                          "document.body.appendChild(s);")
    refused = [m for m in driver.get_log("browser") if "Content Security Policy" in m["message"]]
    assert refused, "the CSP did not refuse an external script"
    first = driver.execute_script("return document.querySelector('#board tbody tr').getAttribute('data-policy')")
    page = Path(unquote(urlparse(hrefs[0]).path))
    driver.get_log("performance")
    driver.get(hrefs[0])
    assert driver.find_element(By.TAG_NAME, "h1").text.startswith(first)
    _no_errors_or_requests(driver, page)
    driver.find_element(By.LINK_TEXT, "Back to the leaderboard").click()
    assert driver.title == "marinetraffic leaderboard"
