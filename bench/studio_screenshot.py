"""The README's picture of the studio: ``gaitref studio`` on MOS at vx = 0.4 m/s after a check, in headless
Chromium (Debian's chromium and chromium-driver).

    python bench/studio_screenshot.py [--out docs/studio.png] [--play docs/studio_play.png]
"""

from __future__ import annotations

import argparse
import socket
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "studio.png")
    ap.add_argument("--play", type=Path, default=REPO / "docs" / "studio_play.png")
    args = ap.parse_args()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    opts = webdriver.ChromeOptions()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
              "--enable-unsafe-swiftshader", "--window-size=1400,860"):
        opts.add_argument(a)
    opts.binary_location = "/usr/bin/chromium"

    def serve(*extra: str) -> tuple[subprocess.Popen, str]:
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        p = subprocess.Popen([sys.executable, "-m", "gaitref_cli.main", "studio", *extra, "--port", str(port),
                              "--fps", "10"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=REPO)
        for line in p.stdout:
            if "http://" in line and line.startswith("gaitref studio ("):
                return p, line.split("http://")[1].split()[0]
        raise SystemExit("gaitref studio did not start")

    def shoot(d, out: Path) -> None:  # noqa: ANN001 - a selenium WebDriver
        """Close viser's notifications (the software-rendering warning), then take the picture."""
        for b in d.find_elements(By.XPATH, "//button[contains(@class, 'Notification-closeButton')]"):
            b.click()
        time.sleep(1.5)
        d.save_screenshot(str(out))
        print(f"wrote {out}")

    d = webdriver.Chrome(options=opts, service=Service("/usr/bin/chromedriver"))
    try:
        p, address = serve()
        d.get(f"http://{address}")
        time.sleep(8)
        lab = d.find_element(By.XPATH, "//label[normalize-space(.)='vx [m/s]']")
        box = d.find_element(By.ID, lab.get_attribute("for"))
        box.send_keys(Keys.CONTROL, "a")
        box.send_keys("0.4", Keys.ENTER)
        time.sleep(6)
        d.find_element(By.XPATH, "//button[normalize-space(.)='Check (open-loop physics)']").click()
        time.sleep(12)
        shoot(d, args.out)
        p.terminate()
        p, address = serve(str(REPO / "examples" / "policies" / "mos_vx0.4"))
        d.get(f"http://{address}")
        time.sleep(8)
        d.find_element(By.XPATH, "//*[@role='tab'][normalize-space(.)='Play']").click()
        time.sleep(2)
        d.find_element(By.XPATH, "//button[normalize-space(.)='Start / restart the policy']").click()
        time.sleep(15)
        shoot(d, args.play)
        p.terminate()
    finally:
        d.quit()


if __name__ == "__main__":
    main()
