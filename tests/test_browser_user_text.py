"""For real, in Debian's Chromium: an uploaded maze whose file name is Markdown (an image, a link,
a bare web address, a shortcode) is shown in the page's title as that text, and the browser fetches
nothing from it (issue 26)."""

import threading
from http.server import BaseHTTPRequestHandler, HTTPServer

from playwright.sync_api import sync_playwright

from test_browser import CHROMIUM, FLAGS, open_page, server  # noqa: F401 - the server fixture

DRAWN = "#######\n#..#..#\n#.~#X.#\n#.....#\n#S...G#\n#######"


def test_a_markdown_file_name_is_shown_as_text_and_fetches_nothing(server):  # noqa: F811
    requests = []

    class Pixel(BaseHTTPRequestHandler):
        def do_GET(self):  # noqa: N802 - http.server's name
            requests.append(self.path)
            self.send_response(404)
            self.end_headers()

        def log_message(self, *args):
            pass

    trap = HTTPServer(("127.0.0.1", 0), Pixel)
    threading.Thread(target=trap.serve_forever, daemon=True).start()
    host = f"127.0.0.1:{trap.server_port}"
    name = f"![p](http://{host}/pixel.png) [link](http://{host}/l) www.example.org :red[x] <b>b</b> $x$"
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            page.goto(server, timeout=60_000)
            sidebar = page.get_by_test_id("stSidebar")
            sidebar.get_by_text("Upload", exact=True).click()
            sidebar.locator("input[type='file']").set_input_files(
                files=[{"name": name + ".txt", "mimeType": "text/plain", "buffer": DRAWN.encode()}])
            open_page(page, "Maze & values")
            title = page.locator("h1", has_text="Maze & values")
            title.wait_for(timeout=60_000)
            page.wait_for_function("() => document.querySelector('h1').innerText.includes('pixel')", timeout=60_000)
            page.wait_for_timeout(1500)
            shown = title.first.inner_text().replace("\u2060", "")
            inside = title.first.evaluate("h => [...h.querySelectorAll('img, a:not([href^=\"#\"]), b, span.katex')]"
                                          ".map(e => e.outerHTML)")
            browser.close()
    finally:
        trap.shutdown()
    assert shown == f"Maze & values — {name}"
    assert inside == [] and requests == []
