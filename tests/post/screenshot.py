"""Screenshots of a report page in headless Chromium (the docs' report-*.png).

    .venv/bin/python -m tests.post.screenshot REPORT.html OUT.png [ELEMENT_ID] [HEIGHT]

scrolls to ELEMENT_ID (e.g. ``g1``, the second figure group) when given.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
from pathlib import Path

CHROMIUM, CHROMEDRIVER = Path("/usr/bin/chromium"), Path("/usr/bin/chromedriver")


def chromium(width: int = 1280, height: int = 1000):
    """A headless Chromium driver with a fresh profile; returns (driver, profile folder)."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = str(CHROMIUM)
    profile = tempfile.mkdtemp(prefix="modalrub-chromium-")
    for arg in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                "--no-first-run", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}",
                f"--window-size={width},{height}"):
        opts.add_argument(arg)
    return webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=opts), profile


def main(argv: list[str]) -> int:
    page, out = Path(argv[0]).resolve(), Path(argv[1])
    element = argv[2] if len(argv) > 2 else ""
    height = int(argv[3]) if len(argv) > 3 else 1000
    driver, profile = chromium(height=height)
    try:
        driver.get(page.as_uri())
        if element:
            driver.execute_script(f"document.getElementById({element!r}).scrollIntoView()")
        driver.save_screenshot(str(out))
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
