"""The Credit page's error panel on every grid preset and a drawn two-room, at the page's defaults.

For each environment: the panel's learning time (measured, beside its estimate,
``rlcore.credit.error_curves.error_seconds``), the seeds it averaged over, the mean RMSE of TD(0),
TD(lambda), ET(lambda) after the last episode, and the paired differences ET - TD(lambda) and
ET - TD(0) (mean +- s.e. over the seeds, same episodes per seed) with the page's verdict.  These are
the effect sizes REPRODUCTION.md reports beside Fig 6.1-6.2.  Then the opening animation's GIF and MP4
(rlcore.credit.movie) at the page's defaults: frames, bytes and seconds to make.

Usage: python bench/bench_credit_errors.py [--env NAME ...] [--quick] [--seeds N]

``--quick``: the open world and the drawn two-room, 4 seeds (seconds; CI).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import rlcore  # noqa: E402
from rlcore.credit import error_curves as ec  # noqa: E402
from rlcore.views import credit as credit_view  # noqa: E402

#: A two-room drawn as a lecturer would (12 x 12, one door, start top-left, goal bottom-right).
DRAWN = "\n".join(["############", "#S.........#", *["#..........#"] * 3, "#####.######",
                   *["#..........#"] * 4, "#.........G#", "############"])
GRIDS = ["open-world"] + [n for n, p in rlcore.PRESETS.items() if p.maze is not None] + ["drawn two-room"]


def environment(name: str):
    if name == "drawn two-room":
        return rlcore.maze_to_mdp(rlcore.parse_maze(DRAWN, "drawn"), rlcore.GridDynamics())
    return rlcore.load_env(name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", nargs="*", default=None)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--seeds", type=int, default=ec.ERROR_SEEDS)
    args = parser.parse_args()
    names = args.env or (["open-world", "drawn two-room"] if args.quick else GRIDS)
    n_seeds = 4 if args.quick else args.seeds
    print(f"{'environment':<16} {'S':>5} {'K':>4} {'alpha':<22} {'seeds':>5} {'wall':>7} {'cpu':>7} {'est':>7}  "
          f"{'TD(0)':>7} {'TD(l)':>7} {'ET(l)':>7}  {'ET-TD(l) mean+-se':>22} verdict   {'ET-TD(0)':>20} verdict")
    for name in names:
        mdp = environment(name)
        run = credit_view.run_settings({}, mdp.n_states, name == "open-world")
        start, cpu = time.perf_counter(), time.process_time()
        try:
            curves = ec.paired_error_curves(mdp, **run, n_seeds=n_seeds)
        except rlcore.InputError as err:
            print(f"{name:<16} {mdp.n_states:>5} refused: {err}")
            continue
        seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
        streams = rlcore.credit.sample_streams(mdp, run["n_episodes"],
                                               rlcore.credit.engine.seed_generators(curves.seeds),
                                               mdp.uniform_policy(), 1000)
        estimate = ec.error_seconds(mdp.n_states, int(streams.active.sum(axis=1).max()), 3 * len(curves.seeds))
        final = curves.mean()[:, -1]
        cells = []
        for other in (1, 0):
            mean, se = (x[-1] for x in curves.difference(2, other))
            cells.append(f"{mean:+10.4g} ± {se:<8.2g} {ec.verdict(mean, se):<9}")
        kind = run["alpha"]
        alpha = f"{kind.kind} {kind.scale:g}·n^-{kind.exponent:g}"
        print(f"{name:<16} {mdp.n_states:>5} {run['n_episodes']:>4} {alpha:<22} {len(curves.seeds):>5} "
              f"{seconds:6.2f}s {cpu:6.2f}s {estimate:6.2f}s  " + " ".join(f"{v:7.4g}" for v in final) + "  "
              + " ".join(cells),
              flush=True)
    print(f"seeds {0}..{n_seeds - 1} (paired: seed s gives the three learners the same episodes); "
          f"verdict from ± {ec.Z_BAND:g} s.e. of the paired difference after the last episode")
    movies(["open-world"] if args.quick else ["open-world", "four-room", "drawn two-room"])


def movies(names: list[str]) -> None:
    from rlcore.credit import movie

    for name in names:
        mdp = environment(name)
        maze = rlcore.parse_maze(DRAWN, "drawn") if name == "drawn two-room" else (
            rlcore.PRESETS[name].maze() if rlcore.PRESETS[name].maze is not None else None)
        settings = {} if name == "open-world" else {"cr_env": "the sidebar's environment"}
        data = credit_view.compute((mdp, maze), credit_view.inputs(settings, "learn"))
        frames = credit_view.shown_frames(settings, data)
        for fmt in movie.FORMATS:
            start = time.perf_counter()
            size = len(movie.animation_movie(mdp, frames, maze, fmt, fps=8))
            print(f"movie {name:<16} {fmt}: {len(frames.t)} frames, {size / 2**20:.2f} MB, "
                  f"{time.perf_counter() - start:.1f} s", flush=True)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
