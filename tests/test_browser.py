"""The report in a real browser: headless Chromium through Playwright, fully offline.

Uses Debian's chromium (/usr/bin/chromium, `apt-get install chromium`); skips, saying why, only
when no chromium binary or no playwright package exists.
"""
import shutil
from pathlib import Path

import pytest

from reports import write_all
from tests.test_reports import FEATURES, make_results

CHROMIUM_CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]


def _chromium():
    for path in CHROMIUM_CANDIDATES:
        if Path(path).is_file():
            return path
    return shutil.which("chromium") or shutil.which("chromium-browser")


playwright_api = pytest.importorskip("playwright.sync_api", reason="the playwright package is not installed")
CHROMIUM = _chromium()
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium binary (/usr/bin/chromium): "
                                "`apt-get install -y chromium` to run the browser tests")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = make_results(tmp_path_factory.mktemp("browser") / "run")
    write_all(out, features=FEATURES)
    return out


@pytest.fixture(scope="module")
def browser():
    with playwright_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        yield b
        b.close()


@pytest.fixture
def page(browser):
    context = browser.new_context()
    # Offline: any request that is not a local file fails the test.
    remote = []
    context.route("**/*", lambda route: (route.continue_() if route.request.url.startswith(("file:", "data:"))
                                         else (remote.append(route.request.url), route.abort())))
    pg = context.new_page()
    pg.console_errors, pg.remote_requests = [], remote
    pg.on("console", lambda msg: pg.console_errors.append(msg.text) if msg.type == "error" else None)
    pg.on("pageerror", lambda exc: pg.console_errors.append(str(exc)))
    pg.on("requestfailed", lambda req: pg.console_errors.append(f"failed: {req.url}"))
    yield pg
    context.close()


def _broken_images(page):
    return page.evaluate("""() => Array.from(document.images)
        .filter(img => !(img.complete && img.naturalWidth > 0)).map(img => img.getAttribute('src'))""")


def test_matrix_renders_and_failing_cell_reaches_its_page(report, page):
    page.goto((report / "index.html").as_uri())
    page.wait_for_load_state("load")
    assert page.locator("#matrix tr.feature").count() == len(FEATURES)
    assert page.locator("#matrix tr.family").count() == 3
    cell = page.locator('tr[data-feature="depth.precision"] td[data-column="moderngl/softpipe"]')
    assert cell.get_attribute("data-status") == "fail"
    colour = cell.evaluate("el => getComputedStyle(el).backgroundColor")
    assert colour not in ("rgba(0, 0, 0, 0)", "rgb(255, 255, 255)"), colour     # painted, not blank
    cell.locator("a").click()
    page.wait_for_load_state("load")
    assert page.url.endswith("features/depth.precision__moderngl-softpipe.html")
    assert page.locator("#status").inner_text() == "fail"
    assert page.locator("img").count() >= 4
    assert _broken_images(page) == []
    assert page.console_errors == [] and page.remote_requests == []


def test_every_page_loads_every_image_without_console_errors(report, page):
    pages = [report / "index.html", report / "run.html", *sorted((report / "features").glob("*.html"))]
    for path in pages:
        page.goto(path.as_uri())
        page.wait_for_load_state("load")
        assert _broken_images(page) == [], path.name
    assert page.console_errors == [] and page.remote_requests == []


def test_example_table_sorts_by_metric(report, page):
    page.goto((report / "features" / "depth.precision__moderngl-softpipe.html").as_uri())
    header = page.locator("#examples th", has_text="ssim")
    header.click()
    values = page.locator("#examples tbody tr td:nth-child(5)").all_inner_texts()
    assert [float(v) for v in values] == sorted(float(v) for v in values)
    header.click()
    values = page.locator("#examples tbody tr td:nth-child(5)").all_inner_texts()
    assert [float(v) for v in values] == sorted((float(v) for v in values), reverse=True)
    assert page.console_errors == []


def test_section_link_opens_the_lecture_at_that_section(report, page):
    page.goto((report / "index.html").as_uri())
    page.locator('tr[data-feature="depth.test"] td.sec a').click()
    page.wait_for_load_state("load")
    assert page.url.endswith("lecture.html#visibility")
    heading = page.locator("h2#visibility")
    assert heading.inner_text() == "§Visibility"
    top = heading.evaluate("el => el.getBoundingClientRect().top")
    assert -1 < top < 50            # scrolled to the section (the browser may land a subpixel above)
    assert page.console_errors == [] and page.remote_requests == []
