"""Screenshot a shipped sweep report in headless Chromium (Debian's chromium and
chromium-driver, through Selenium): a 1280 x 1000 px window scrolled to the control
comparison, written to ``docs/media/<suite>-report.png``.

    python docs/media/make_report_screenshot.py robust
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from hauq_env.fileio import atomic_save

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=1280,1000", "--hide-scrollbars")


def main(argv: list[str]) -> int:
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    suite = argv[0] if argv else "robust"
    page = ROOT / "docs" / "results" / suite / "report.html"
    if not page.is_file():
        print(f"make_report_screenshot.py: no report at {page}", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as profile:
        options = Options()
        for flag in (*FLAGS, f"--user-data-dir={profile}"):
            options.add_argument(flag)
        options.binary_location = "/usr/bin/chromium"
        driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
        try:
            driver.get(page.as_uri())
            driver.execute_script(
                "document.querySelector('h2[id^=\"control-comparison\"]').scrollIntoView()")
            png = driver.get_screenshot_as_png()
        finally:
            driver.quit()
    path = atomic_save(HERE / f"{suite}-report.png", lambda tmp: Path(tmp).write_bytes(png))
    print(f"{path}: {path.stat().st_size / 1e3:.0f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
