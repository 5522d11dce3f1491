"""The smoke report in a real browser: every menu page and every item opens with no script error, every image
renders, every table shows and both animations play (headless Chromium driven by Playwright).

The report is a single-page React app; what breaks it (a label that becomes a toggle, a data: URL past the
browser's limit) shows only when its JavaScript runs, so reading the HTML is not enough.
"""

from __future__ import annotations

import hashlib
import os
import shutil

import pytest

pytestmark = pytest.mark.workflow

CHROMIUM_FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-sync",
                  "--disable-background-networking", "--disable-component-update"]


def chromium_path() -> str | None:
    """The system Chromium (Debian's package; EDQD_CHROMIUM overrides), or None."""
    for candidate in (os.environ.get("EDQD_CHROMIUM"), "chromium", "chromium-browser"):
        if candidate and (path := shutil.which(candidate)):
            return path
    return None


@pytest.fixture(scope="module")
def browser():
    path = chromium_path()
    if path is None:
        message = ("no Chromium: `bash scripts/install-browser.sh` installs Debian's package (as root), or set "
                   "EDQD_CHROMIUM to a Chromium binary, to run it")
        if os.environ.get("CI"):
            pytest.fail(message)  # CI must check the report in a browser, never skip it silently
        pytest.skip(message)
    sync_api = pytest.importorskip("playwright.sync_api", reason="needs Playwright: scripts/setup.sh installs it")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=path, args=CHROMIUM_FLAGS)
        yield b
        b.close()


class Report:
    """One tab on the report that records every script error and failed console message."""

    def __init__(self, browser, path, viewport=(1400, 1000)):
        self.page = browser.new_page(viewport={"width": viewport[0], "height": viewport[1]})
        self.errors: list[str] = []
        self.page.on("pageerror", lambda e: self.errors.append(f"page error: {e}"))
        self.page.on("console", lambda m: self.errors.append(f"console {m.type}: {m.text}")
                     if m.type == "error" else None)
        self.url = path.as_uri()
        self.home()
        self.categories = self.page.evaluate(
            "Object.fromEntries(Object.entries(categories).map(([c, s]) => [c, Object.fromEntries("
            "Object.entries(s).map(([k, v]) => [k, Array.isArray(v) ? v : Object.keys(v)]))]))")
        self.results = self.page.evaluate(
            "Object.fromEntries(Object.entries(results).map(([k, v]) => [k, v.mime_type]))")

    def home(self) -> None:
        self.page.goto(self.url)
        self.page.wait_for_load_state("load")
        self.page.get_by_text("Results", exact=True).first.wait_for()

    def click_menu(self, text: str) -> None:
        self.page.locator("li a", has_text=text).filter(has_text=text).first.click()
        self.page.wait_for_timeout(150)

    def rows(self):
        """The rows of the menu's list of items (not those of the home page's own table, a docutils one)."""
        return self.page.locator("table:not(.docutils) tbody tr")

    def shown_image(self):
        """The image the content panel shows (the report's logo is not it)."""
        img = self.page.locator("div.p-3 > img").last
        img.wait_for()
        self.page.wait_for_function("img => img.complete", arg=img.element_handle())
        return img

    def shown_frame(self):
        self.page.locator("iframe").last.wait_for()
        frames = [f for f in self.page.frames if f.url.startswith("data:text/html")]
        assert frames, "no HTML item shown"
        frames[-1].wait_for_load_state("load")
        return frames[-1]


def _natural_size(img) -> tuple[int, int]:
    return tuple(img.evaluate("i => [i.naturalWidth, i.naturalHeight]"))


@pytest.fixture(scope="module")
def report(browser, smoke):
    r = Report(browser, smoke / "reports" / "report.html")
    yield r
    r.page.close()


def test_the_landing_page_names_every_section(report):
    text = report.page.inner_text("body")
    for section in ("Figures", "Tables", "Paper comparison", "Battery (default target)", "Animations", "Configuration"):
        assert section in report.categories, section
        assert f"{section}:" in text or f"{section} (" in text, f"the landing page does not describe {section}"
    assert report.errors == []


@pytest.mark.parametrize("viewport", [(1400, 1000), (1280, 720)])
def test_the_home_pages_first_line_is_in_the_window(browser, smoke, viewport):
    """Snakemake centres its content vertically: a home page taller than the window began above its top (issue 35)."""
    r = Report(browser, smoke / "reports" / "report.html", viewport)
    try:
        title = r.page.get_by_text("EDQD reproduction: Hart, Steyven & Paechter, GECCO 2018").first
        title.wait_for()
        for what, box in (("the title", title.bounding_box()),
                          ("its first line", r.page.get_by_text("These results:").first.bounding_box())):
            assert box is not None, what
            assert box["y"] >= 0, f"{what} at {box}, above the window of {viewport}"
            assert box["y"] + box["height"] <= viewport[1], f"{what} at {box}, below the window of {viewport}"
        assert r.errors == [], r.errors
    finally:
        r.page.close()


def test_the_home_page_states_the_results_not_the_command_line(report):
    """The smoke report, made without --config (tests/workflow/conftest.py), labels the smoke run's results."""
    report.home()
    text = report.page.inner_text("body")
    assert "preset smoke, 5 treatments x 2 seeds, 20 robots, 8 generations of 200 iterations" in text, text[:2000]
    assert "made at commit" in text
    assert "pairwise conclusions (Tables 2, 4 and 5) hold here" in text
    assert "30 seeds each" not in text


@pytest.mark.parametrize("page", ["Workflow", "Statistics", "About"])
def test_every_general_page_opens(report, page):
    report.home()
    report.click_menu(page)
    report.page.wait_for_timeout(300)
    assert report.errors == [], report.errors


def test_every_item_of_every_menu_page_opens_and_shows(report):
    visited: list[str] = []
    for category, subcategories in report.categories.items():
        for subcategory, paths in subcategories.items():
            report.home()
            report.click_menu(category)
            if subcategory != "Other":
                report.click_menu(subcategory)
            where = f"{category} / {subcategory}"
            rows = report.rows()
            assert report.errors == [], f"{where}: {report.errors}"
            assert rows.count() == len(paths), f"{where}: {rows.count()} rows for {len(paths)} items"
            for k in range(rows.count()):
                rows.nth(k).locator("td").last.locator("a").first.click()
                report.page.wait_for_timeout(100)
                label = rows.nth(k).locator("td").first.inner_text()
                if report.page.locator("iframe").count() == 0:
                    w, h = _natural_size(report.shown_image())
                    assert min(w, h) > 50, f"{where} / {label}: image of {w} x {h}"
                else:
                    frame = report.shown_frame()
                    assert len(frame.inner_text("body").strip()) > 20, f"{where} / {label}: empty page"
                    for img in frame.locator("img").all():
                        assert min(_natural_size(img)) > 0, f"{where} / {label}: a broken image"
                assert report.errors == [], f"{where} / {label}: {report.errors}"
                visited.append(f"{where} / {label}")
    assert len(visited) == len(report.results), visited


def test_both_animations_play(report, smoke):
    report.home()
    report.click_menu("Animations")
    rows = report.rows()
    assert rows.count() == 2
    for k in range(2):
        rows.nth(k).locator("td").last.locator("a").first.click()
        img = report.shown_image()
        w, h = _natural_size(img)
        assert (w, h) > (100, 100)
        shots = set()
        for _ in range(4):
            shots.add(hashlib.md5(img.screenshot()).hexdigest())
            report.page.wait_for_timeout(400)
        assert len(shots) > 1, "the animation does not move"
    assert report.errors == [], report.errors
