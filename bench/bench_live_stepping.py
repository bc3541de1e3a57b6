"""Live stepping on Maze & values (issue 23: under 0.3 s per sweep on the four-room): one sweep of
rlcore.bellman alone, the page's rerun after a "Sweep" click (AppTest) and, in Chromium, the click
to the redrawn live map.  Run from the repository root: python bench/bench_live_stepping.py [--quick]

``--quick``: fewer repeats, the four-room only (CI)."""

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


def pure(preset: str, repeats: int) -> dict:
    import rlcore
    from rlcore.bellman import OPERATORS, BellmanArrays, sweeps

    mdp = rlcore.load_env(preset)
    arrays = BellmanArrays.of(mdp)
    pi = mdp.uniform_policy()
    out = {}
    for op in OPERATORS:
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            sweeps(arrays, op, 10, pi)
            times.append((time.perf_counter() - start) / 10)
        out[op] = median(times)
    return out


def server_side(preset: str, clicks: int) -> list[float]:
    at = open_view(views.MAZE, {"maze_live": True, "maze_operator": "value iteration"}, timeout=120, env=preset)
    times = []
    for _ in range(clicks):
        start = time.perf_counter()
        at.button(key="maze_sweep_go").click().run()
        times.append(time.perf_counter() - start)
    assert not at.exception, at.exception
    return times


#: One frame of the live map in the browser, as its play button and slider show it (Plotly.animate).
STEP_JS = """async (name) => {
  const gd = [...document.querySelectorAll('.js-plotly-plot')].find(e => e._transitionData && e._transitionData._frames
                                                                     && e._transitionData._frames.length);
  const t0 = performance.now();
  await window.Plotly.animate(gd, [name], {mode: 'immediate', frame: {duration: 0, redraw: true},
                                           transition: {duration: 0}});
  return (performance.now() - t0) / 1000;
}"""


def browser(preset: str, clicks: int) -> tuple[list[float], list[float]]:
    """``(server, in_browser)``: seconds from a Sweep click to the redrawn map (a round trip to the
    server), and of one step of the map's own frames (its play button's and slider's)."""
    from playwright.sync_api import sync_playwright

    with app_server() as url:
        with sync_playwright() as p:
            b = launch_chromium(p)
            page = b.new_page(viewport={"width": 1400, "height": 1000})
            page.goto(f"{url}/maze?env={preset}&maze_live=true&maze_operator=value+iteration", timeout=120_000)
            title = page.locator(".js-plotly-plot .gtitle", has_text="after 0 sweeps")
            title.first.wait_for(timeout=120_000)
            page.wait_for_timeout(1500)
            server = []
            for k in range(1, clicks + 1):
                start = time.perf_counter()
                page.get_by_role("button", name="Sweep", exact=True).click()
                page.locator(".js-plotly-plot .gtitle", has_text=f"after {k} sweeps").first.wait_for(timeout=60_000)
                server.append(time.perf_counter() - start)
                page.wait_for_timeout(300)
            page.wait_for_timeout(1000)
            frames = page.evaluate("() => { const gd = [...document.querySelectorAll('.js-plotly-plot')].find("
                                   "e => e._transitionData && e._transitionData._frames && "
                                   "e._transitionData._frames.length); "
                                   "return gd ? gd._transitionData._frames.length : 0; }")
            local = [page.evaluate(STEP_JS, str(clicks + j)) for j in range(1, min(frames, clicks + 1))]
            b.close()
    return server, local


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, the four-room only (CI)")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    presets = ("four-room",) if args.quick else ("two-room-small", "four-room", "three-room")
    for preset in presets:
        t = pure(preset, 5 if args.quick else 30)
        print(f"one sweep alone, {preset}: " + ", ".join(f"{op} {s * 1000:.3f} ms" for op, s in t.items()))
    clicks = 3 if args.quick else 10
    for preset in presets:
        t = server_side(preset, clicks)
        print(f"server rerun after a Sweep click, {preset}: median {median(t):.3f} s, max {max(t):.3f} s")
    for preset in ("four-room",) if args.quick else ("four-room", "three-room"):
        server, local = browser(preset, clicks)
        print(f"Chromium, Sweep click to redrawn live map (server round trip), {preset}: "
              f"median {median(server):.3f} s, max {max(server):.3f} s (limit 0.3 s on the four-room)")
        if local:
            print(f"Chromium, one sweep of the map's own play/slider (no server), {preset}: "
                  f"median {median(local):.3f} s, max {max(local):.3f} s")
        else:
            print(f"Chromium, {preset}: the live map has no frames (values not written on a grid this large)")


if __name__ == "__main__":
    main()
