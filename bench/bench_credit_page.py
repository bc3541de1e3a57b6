"""The credit page's interactions, timed through Streamlit's AppTest (the real page script).

For the open world, every thesis grid preset and a drawn 12x12 maze, in one fresh app
(so caches fill as a user's would): the first visit, then a lambda change, a seed change,
a window change, the per-episode view, a stride change, and a return to settings already
seen (cached).  Prints each interaction's wall time, the frames kept and their bytes,
and any error shown (a refusal over budget is an error, and is printed as such).
The server side only: the browser's plotly rendering comes on top (see the report).

Usage: python bench/bench_credit_page.py [--env NAME ...] [--quick]

``--quick``: the open world and the drawn maze only (seconds; CI).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from streamlit.testing.v1 import AppTest  # noqa: E402

import rlcore  # noqa: E402
from _views import open_view, widget  # noqa: E402
from rlcore.views import CREDIT, CREDIT_ENVS  # noqa: E402

MAZE_12 = "\n".join(["############"] + ["#..........#"] * 9 + ["#.........G#", "############"])
GRIDS = ["open-world"] + [n for n, p in rlcore.PRESETS.items() if p.maze is not None] + ["drawn 12x12"]
QUICK_GRIDS = ["open-world", "drawn 12x12"]


def timed(at: AppTest, label: str, action=None) -> float:
    if action is not None:
        action()
    start = time.perf_counter()
    at.run()
    seconds = time.perf_counter() - start
    errors = [e.value for e in at.error]
    note = f"  ERROR: {errors[0][:110]}" if errors else ""
    if at.exception:
        note += f"  EXCEPTION: {at.exception[0].value}"
    print(f"  {label:<34} {seconds:6.2f} s{note}", flush=True)
    return seconds


def bench_env(name: str) -> dict:
    """The page's interactions on ``name``, opened on a link to the Credit view (bench/_views.py), its
    settings changed through the widgets their declarations name."""
    environment = ({"maze": rlcore.pack_maze(MAZE_12)} if name == "drawn 12x12"
                   else {} if name == "open-world" else {"env": name})
    print(f"{name}:")
    start = time.perf_counter()
    at = open_view(CREDIT, timeout=300, **environment)
    times = {"first visit": time.perf_counter() - start}
    print(f"  {'first visit (app and page)':<34} {times['first visit']:6.2f} s")

    def set_to(setting: str, value):
        return lambda: widget(at, CREDIT, setting).set_value(value)

    if name != "open-world":
        times["environment"] = timed(at, "switch to the sidebar's environment", set_to("cr_env", CREDIT_ENVS[1]))
    times["lambda"] = timed(at, "λ 0.9 → 0.8", set_to("cr_lam", 0.8))
    times["seed"] = timed(at, "seed 0 → 1", set_to("cr_seed", 1))
    lo, hi = widget(at, CREDIT, "cr_window").value
    times["window"] = timed(at, f"window → {lo}..{hi + 1}", set_to("cr_window", (lo, hi + 1)))
    times["stride"] = timed(at, "stride → 5", set_to("cr_stride", 5))
    times["episodes view"] = timed(at, "one frame per episode", set_to("cr_view", CREDIT.setting("cr_view").choices[1]))
    times["speed"] = timed(at, "speed 8 → 16 frames/s", set_to("cr_speed", 16))
    n_cells = len(widget(at, CREDIT, "cr_state").options)
    times["state"] = timed(at, "another state's expected trace",
                           lambda: widget(at, CREDIT, "cr_state").select_index(n_cells // 2))
    times["cached"] = timed(at, "back to λ 0.9, seed 0 (cached)",
                            lambda: (set_to("cr_lam", 0.9)(), set_to("cr_seed", 0)()))
    return times


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--env", nargs="*", default=GRIDS, help=f"among {', '.join(GRIDS)}")
    parser.add_argument("--quick", action="store_true", help=f"only {', '.join(QUICK_GRIDS)} (CI)")
    args = parser.parse_args()
    worst = {}
    for name in QUICK_GRIDS if args.quick else args.env:
        times = bench_env(name)
        worst[name] = max(times.values())
    print("slowest interaction per environment: " + ", ".join(f"{k} {v:.2f} s" for k, v in worst.items()))


if __name__ == "__main__":
    main()
