"""The report as a reader sees it, in a headless browser (Debian's chromium through Selenium): every figure loads,
has a size, and is not mostly blank.  Skips, with the reason, where no browser is installed (``make browser``)."""

import shutil

import numpy as np
import pytest
from test_report import _report, _write_records


@pytest.fixture
def browser():
    chromium, driver = shutil.which("chromium"), shutil.which("chromedriver")
    if not (chromium and driver):
        pytest.skip("no headless browser here: apt-get install --no-install-recommends chromium chromium-driver")
    webdriver = pytest.importorskip("selenium.webdriver", reason="selenium is not installed (pip install selenium)")
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for arg in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--window-size=1400,1000",
    ):
        options.add_argument(arg)
    b = webdriver.Chrome(options=options, service=webdriver.ChromeService(executable_path=driver))
    yield b
    b.quit()


def test_every_figure_of_the_report_loads_in_a_browser_with_a_size_and_is_not_blank(browser, tmp_path):
    import io

    from PIL import Image

    runs = tmp_path / "records"
    _write_records(runs, curves=True)
    out = _report(tmp_path, runs, "--compare", "im-morl")
    assert out.returncode == 0, out.stderr
    browser.get((tmp_path / "out" / "report.html").as_uri())
    assert "Paper vs this run" in browser.find_element("tag name", "body").text
    images = browser.find_elements("tag name", "img")
    assert len(images) == 9  # phase 1's three figures, and per group the median, hypervolume and training figures
    for img in images:
        loaded = browser.execute_script("return arguments[0].complete && arguments[0].naturalWidth", img)
        width, height = browser.execute_script("return [arguments[0].naturalWidth, arguments[0].naturalHeight]", img)
        assert loaded and width > 100 and height > 100, img.get_attribute("alt")
        assert height < 3 * width, (img.get_attribute("alt"), width, height)  # no tall strip of white space
        browser.execute_script("arguments[0].scrollIntoView()", img)
        shot = np.asarray(Image.open(io.BytesIO(img.screenshot_as_png)).convert("L"))
        assert (shot < 245).mean() > 0.03, img.get_attribute("alt")  # drawn on, not mostly blank
