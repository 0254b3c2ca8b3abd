"""The studio end to end: ``gaitref studio`` served, its page driven in headless Chromium (Debian's chromium and
chromium-driver, which ``make install`` installs). Screenshots go to ``out/test-artifacts/studio/``.

Without Chromium these tests fail (they are part of ``make test``); ``GAITREF_SKIP_BROWSER=1`` skips them.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import free_port

REPO = Path(__file__).resolve().parents[1]
ARTIFACTS = REPO / "out" / "test-artifacts" / "studio"
CHROMIUM, CHROMEDRIVER = shutil.which("chromium"), shutil.which("chromedriver")

#: Frames per second the page is drawn at: Chromium renders WebGL in software here, and on 2 cores a page drawn
#: at the default 25 fps leaves WebDriver's commands seconds to wait each.
FPS = "5"

pytestmark = pytest.mark.slow

if os.environ.get("GAITREF_SKIP_BROWSER") == "1":
    pytest.skip("GAITREF_SKIP_BROWSER=1", allow_module_level=True)



def _serve(*args: str) -> tuple[subprocess.Popen, str, float]:
    """Start ``gaitref studio ARGS`` on a free port; (process, address, seconds until it printed it)."""
    port = free_port()
    t0 = time.perf_counter()
    p = subprocess.Popen([sys.executable, "-m", "gaitref_cli.main", "studio", *args, "--port", str(port), "--fps", FPS],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=REPO)
    for line in p.stdout:
        if line.startswith("gaitref studio (") and "http://" in line:
            return p, line.split("http://")[1].split()[0], time.perf_counter() - t0
    p.wait(10)
    raise AssertionError(f"gaitref studio did not start (exit {p.returncode})")


@pytest.fixture
def browser():
    if not (CHROMIUM and CHROMEDRIVER):
        pytest.fail("the studio's browser test needs Debian's chromium and chromium-driver (make install "
                    "installs them as root; or set GAITREF_SKIP_BROWSER=1)")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
              "--disable-background-networking", "--disable-component-update", "--disable-sync",
              "--enable-unsafe-swiftshader", "--window-size=900,650"):
        opts.add_argument(a)
    opts.binary_location = CHROMIUM
    d = webdriver.Chrome(options=opts, service=Service(CHROMEDRIVER))
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    yield d
    d.quit()


def _wait(d, predicate, what: str, seconds: float = 30.0):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        try:
            got = predicate()
            if got:
                print(f"{time.strftime('%X')} saw {what}")
                return got
        except Exception:  # noqa: BLE001 - the page is still rendering
            pass
        time.sleep(0.5)
    d.save_screenshot(str(ARTIFACTS / "timeout.png"))
    raise AssertionError(f"the page never showed {what}")


def _text(d) -> str:
    from selenium.webdriver.common.by import By

    return d.find_element(By.TAG_NAME, "body").text


def _field(d, label: str):
    from selenium.webdriver.common.by import By

    lab = d.find_element(By.XPATH, f"//label[normalize-space(.)='{label}']")
    return d.find_element(By.ID, lab.get_attribute("for"))


def _type(d, label: str, value: str) -> None:
    from selenium.webdriver.common.keys import Keys

    box = _field(d, label)
    box.send_keys(Keys.CONTROL, "a")
    box.send_keys(value)
    box.send_keys(Keys.ENTER)


def _line(text: str, start: str) -> str:
    return next((ln for ln in text.splitlines() if ln.startswith(start)), "")


def test_the_page_re_makes_checks_and_reports_bad_input(browser, ref_file):
    from selenium.webdriver.common.by import By

    server, address, started_s = _serve(str(ref_file))
    try:
        assert started_s < 30
        d = browser
        d.get(f"http://{address}")
        _wait(d, lambda: "reachable (others as set)" in _text(d), "the reachable ranges")
        d.save_screenshot(str(ARTIFACTS / "1_loaded.png"))
        before = _line(_text(d), "reachable (others as set)")
        summary = _line(_text(d), f"{3 * 30} frames")  # the reference file: 3 cycles of 30 frames
        assert summary, _text(d)
        _type(d, "vx [m/s]", "0.2")
        _wait(d, lambda: "--vx 0.2" in _text(d), "the new make command")
        _wait(d, lambda: _line(_text(d), "reachable (others as set)") not in ("", before), "new reachable ranges")
        assert "re-made in" in _text(d)
        d.save_screenshot(str(ARTIFACTS / "2_vx0.2.png"))
        d.find_element(By.XPATH, "//button[normalize-space(.)='Check (open-loop physics)']").click()
        _wait(d, lambda: "control (first posture held): STANDS" in _text(d), "a check verdict")
        assert "FALLS after" in _text(d) or "WALKS" in _text(d) or "STAYS" in _text(d)
        time.sleep(1.0)
        d.save_screenshot(str(ARTIFACTS / "3_checked.png"))
        _type(d, "double_support", "0.95")
        _wait(d, lambda: "error: double_support must be <= 0.8 (got 0.95)" in _text(d), "the one-line error")
        d.save_screenshot(str(ARTIFACTS / "4_bad_input.png"))
        _type(d, "double_support", "0.2")
        _wait(d, lambda: "re-made in" in _text(d), "recovery after the bad input")
        assert server.poll() is None, "the server died"
    finally:
        server.terminate()
        server.wait(10)


def test_the_page_plays_a_policy_steered_by_the_keyboard(browser):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    server, address, _ = _serve(str(REPO / "examples" / "policies" / "mos_vx0.4"))
    try:
        d = browser
        d.get(f"http://{address}")
        tab = _wait(d, lambda: d.find_element(By.XPATH, "//*[@role='tab'][normalize-space(.)='Play']"), "the Play tab")
        tab.click()
        start = _wait(d, lambda: d.find_element(By.XPATH, "//button[normalize-space(.)='Start / restart the policy']"),
                      "the start button")
        start.click()
        _wait(d, lambda: float(re.search(r"t = (\d+\.\d) s", _text(d)).group(1)) >= 2.0, "the policy running 2 s")
        d.find_element(By.XPATH, "//canvas[@data-engine]").click()  # focus off the fields: keys steer
        ActionChains(d).send_keys(Keys.ARROW_UP).perform()
        _wait(d, lambda: "command (+0.45," in _text(d), "the keyboard's forward nudge in the command")
        time.sleep(1.0)
        d.save_screenshot(str(ARTIFACTS / "5_play.png"))
        assert "FELL" not in _text(d)
        assert server.poll() is None
    finally:
        server.terminate()
        server.wait(10)
