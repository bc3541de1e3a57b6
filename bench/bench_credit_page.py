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
    at = AppTest.from_file(str(ROOT / "app.py"), default_timeout=300)
    at.run()
    if name == "drawn 12x12":
        at.sidebar.radio(key="env_source").set_value("Draw / edit")
        at.run()
        at.sidebar.text_area(key="maze_text_four-room").set_value(MAZE_12)
        at.run()
    elif name != "open-world":
        at.sidebar.selectbox(key="env_preset").set_value(name)
        at.run()
    at.switch_page("pages/credit.py")
    print(f"{name}:")
    times = {"first visit": timed(at, "first visit (open world)" if name == "open-world" else "first visit")}
    if name != "open-world":
        times["environment"] = timed(at, "switch to the sidebar's environment",
                                     lambda: at.radio(key="cr_env").set_value("the sidebar's environment"))
    times["lambda"] = timed(at, "λ 0.9 → 0.8", lambda: at.slider(key="cr_lam").set_value(0.8))
    times["seed"] = timed(at, "seed 0 → 1", lambda: at.number_input(key="cr_seed").set_value(1))
    lo, hi = at.slider(key="cr_window").value
    times["window"] = timed(at, f"window → {lo}..{hi + 1}", lambda: at.slider(key="cr_window").set_value((lo, hi + 1)))
    times["stride"] = timed(at, "stride → 5", lambda: at.select_slider(key="cr_stride").set_value(5))
    times["episodes view"] = timed(at, "one frame per episode",
                                   lambda: at.radio(key="cr_view").set_value("one frame per episode (its end)"))
    times["speed"] = timed(at, "speed 8 → 16 frames/s", lambda: at.select_slider(key="cr_speed").set_value(16))
    n_cells = len(at.selectbox(key="cr_state").options)
    times["state"] = timed(at, "another state's expected trace",
                           lambda: at.selectbox(key="cr_state").select_index(n_cells // 2))
    times["cached"] = timed(at, "back to λ 0.9, seed 0 (cached)", lambda: (at.slider(key="cr_lam").set_value(0.9),
                                                                          at.number_input(key="cr_seed").set_value(0)))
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
