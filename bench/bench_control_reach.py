"""Control's sample diagnosis (issue 23): the time of the "Learn a policy" tab's data before a run
(rlcore.views.control.compute: V*, the run's goal entries replayed and, when there are none, the
search for the smallest N x T that reaches the goal), per maze, and the search's worst case (a goal
no walk from S can reach: the whole ladder within its sample budget).
Run from the repository root: python bench/bench_control_reach.py [--quick]

``--quick``: two mazes and the worst case once (CI)."""

import argparse
import os
import sys
import time
from pathlib import Path
from statistics import median

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

#: S's room has no door to G's: no walk ever enters the goal, so the search runs to its budget.
WALLED = "\n".join(["############", "#S...#.....#", "#....#.....#", "#....#....G#", "############"])


def timed(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return median(times)


def main() -> None:
    import rlcore
    from golden_views import TWELVE
    from rlcore.control import GRPIConfig
    from rlcore.control.reach import MAX_SEARCH_SAMPLES, searched_samples, smallest_reaching
    from rlcore.views import control

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="two mazes, the worst case once (CI)")
    args = parser.parse_args()
    repeats = 1 if args.quick else 5
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    mazes = {"two-room-small": None, "drawn 12x12": TWELVE}
    if not args.quick:
        mazes |= {"two-room": None, "four-room": None, "difficult-rooms": None}
    for name, text in mazes.items():
        maze = rlcore.PRESETS[name].maze() if text is None else rlcore.parse_maze(text)
        env = (rlcore.maze_to_mdp(maze), maze)
        data = control.compute(env, {})
        found = data["smallest"]
        seconds = timed(lambda: control.compute(env, {}), repeats)
        print(f"{name:16s} goal entries {data['goal_entries']:5d}"
              + (f", smallest reaching {found.num_walks} x {found.walk_length}" if found else "")
              + f"  compute {seconds:.3f} s")
    walled = rlcore.maze_to_mdp(rlcore.parse_maze(WALLED))
    seconds = timed(lambda: smallest_reaching(walled, GRPIConfig(), 0), repeats)
    print(f"worst case (goal out of reach, {searched_samples():,} samples tried, budget "
          f"{MAX_SEARCH_SAMPLES:,}): {seconds:.3f} s")


if __name__ == "__main__":
    main()
