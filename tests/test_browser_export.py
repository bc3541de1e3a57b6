"""For real: in Debian's Chromium, the maze page's export menu downloads a PNG of a figure."""

import io
import json

import numpy as np
from PIL import Image
from playwright.sync_api import sync_playwright

from test_browser import CHROMIUM, FLAGS, open_page, server  # noqa: F401 - the server fixture


def test_maze_page_downloads_a_png_and_the_settings(server, tmp_path):  # noqa: F811
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        page = browser.new_page(viewport={"width": 1400, "height": 1200}, accept_downloads=True)
        page.goto(server, timeout=60_000)
        open_page(page, "Maze & values")
        page.wait_for_selector(".js-plotly-plot", timeout=60_000)
        page.get_by_role("button", name="Export").first.click()
        menu = page.get_by_test_id("stPopoverBody")
        png_button = menu.get_by_role("button", name="PNG", exact=True)
        png_button.wait_for(timeout=30_000)
        page.screenshot(path=str(tmp_path / "menu.png"))
        with page.expect_download(timeout=120_000) as download:   # Chromium's first start included
            png_button.click()
        png = tmp_path / download.value.suggested_filename
        download.value.save_as(png)
        with page.expect_download(timeout=30_000) as download:
            menu.get_by_role("button", name="Settings (JSON)").click()
        settings = json.loads(download.value.path().read_text())
        # Upload another view's settings: the sidebar and the page's controls follow them.
        other = dict(settings, env="two-room", settings=dict(settings["settings"], maze_value_scale="linear"))
        upload = tmp_path / "other.json"
        upload.write_text(json.dumps(other))
        menu.locator("input[type='file']").set_input_files(str(upload))
        page.get_by_text("Maze & values — two-room").wait_for(timeout=60_000)
        page.wait_for_timeout(1000)
        linear = page.get_by_role("radio", name="linear", exact=True).first.is_checked()
        browser.close()
    assert png.name == "maze_random.png"
    image = np.asarray(Image.open(io.BytesIO(png.read_bytes())).convert("RGB"))
    assert image.shape == (900, 1600, 3) and image.std() > 20
    assert settings["page"] == "maze" and settings["env"] == "four-room"
    # The view is at its defaults (the log scale, arrows on): the file, as a link, leaves them out.
    assert "maze_value_scale" not in settings["settings"] and "maze_arrows" not in settings["settings"]
    assert linear
