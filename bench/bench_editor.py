"""Maze editor: time of one click, on the server (AppTest rerun) and in Chromium (click to
redrawn value map).  Run from the repository root: python bench/bench_editor.py [--quick]

``--quick``: two clicks on the smallest preset only, on the server and in Chromium (CI)."""

import argparse
import os
import sys
import time
from pathlib import Path
from statistics import median

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from _app_server import app_server, launch_chromium  # noqa: E402
from _views import open_view  # noqa: E402
from rlcore import views  # noqa: E402


def server_side(preset: str, clicks: int = 6) -> list[float]:
    from appkit import editing

    at = open_view(views.EDITOR, timeout=120, env=preset)
    times = []
    for i in range(clicks):
        editing.click(at.session_state, [(2, 2 + (i // 2) % 2)], "#" if i % 2 == 0 else ".")
        start = time.perf_counter()
        at.run()
        times.append(time.perf_counter() - start)
    return times


def browser(preset: str, shape: tuple[int, int], clicks: int = 6) -> list[float]:
    from playwright.sync_api import sync_playwright

    with app_server() as url:
        with sync_playwright() as p:
            b = launch_chromium(p)
            page = b.new_page(viewport={"width": 1280, "height": 720})
            page.goto(f"{url}/editor?env={preset}", timeout=120_000)
            page.wait_for_function("() => [...document.querySelectorAll('.js-plotly-plot')]"
                                   ".filter(e => e._fullData).length >= 2", timeout=120_000)
            page.wait_for_timeout(2000)
            h, w = shape
            times = []
            for i in range(clicks):
                r, c, kind = 2, 2 + (i // 2) % 2, "#" if i % 2 == 0 else "."
                if i % 2:
                    page.get_by_text(". free").click()
                else:
                    page.get_by_text("# wall").click()
                page.wait_for_timeout(1500)
                box = page.locator(".js-plotly-plot").first.locator(".nsewdrag").first.bounding_box()
                start = time.perf_counter()
                page.mouse.click(box["x"] + (c + 0.5) / w * box["width"], box["y"] + (r + 0.5) / h * box["height"])
                page.get_by_text(f"({r},{c}) {'.' if kind == '#' else '#'}→{kind}").first.wait_for(timeout=60_000)
                page.wait_for_function("() => [...document.querySelectorAll('.js-plotly-plot')]"
                                       ".filter(e => e._fullData).length >= 3", timeout=60_000)
                times.append(time.perf_counter() - start)
                page.wait_for_timeout(1000)
            b.close()
        return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="two clicks on two-room-small only (CI)")
    args = parser.parse_args()
    clicks = 2 if args.quick else 6
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    for preset in ("two-room-small",) if args.quick else ("two-room-small", "four-room", "three-room"):
        t = server_side(preset, clicks)
        print(f"server rerun after a click, {preset}: median {median(t) * 1000:.0f} ms, max {max(t) * 1000:.0f} ms")
    shapes = {"two-room-small": (7, 8), "four-room": (13, 13)}
    for preset, shape in list(shapes.items())[:1 if args.quick else None]:
        t = browser(preset, shape, clicks)
        print(f"Chromium, click to redrawn maps, {preset}: median {median(t) * 1000:.0f} ms, "
              f"max {max(t) * 1000:.0f} ms (first {t[0] * 1000:.0f} ms)")


if __name__ == "__main__":
    main()
