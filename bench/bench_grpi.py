"""Time GRPI (Alg. 1) on four-room: collection -> embed(D, d) -> LSPI, then the evaluation.

Targets (issue 7): GRPI with PVFs on four-room (d = 30, 100 walks of 100 steps) under 1 s,
with node2vec under 3 s.  Prints, per method, the wall time of one ``grpi`` call (best and
median of ``--repeat`` seeds) with OpenBLAS's default thread pool and with one BLAS thread
(on a loaded 2-core machine the default pool makes the small dense solves of LSTDQ many
times slower), the LSPI iterations, the time of ``steps_to_goal`` (sampled rollouts from
every state + the exact 100-step expectation + the optimal policy's), and the exact
average steps to goal of the learned policy next to the optimal policy's (a sanity check).

    /work/.venv/bin/python bench/bench_grpi.py [--maze four-room] [--dim 30] [--repeat 5] [--quick]

A method whose samples visit fewer states than d is skipped with rlcore's reason.  ``--quick``:
two-room-small, d = 4, 10 walks of 20 steps, one seed (CI).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402
from threadpoolctl import threadpool_limits  # noqa: E402

import rlcore  # noqa: E402
from rlcore.control import GRPIConfig, grpi, steps_to_goal  # noqa: E402

TARGETS = {"pvf": 1.0, "node2vec": 3.0}


def time_runs(mdp, config, seeds):
    times, results = [], []
    for seed in seeds:
        start = time.perf_counter()
        results.append(grpi(mdp, config, np.random.default_rng(seed)))
        times.append(time.perf_counter() - start)
    return times, results


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--maze", default="four-room")
    p.add_argument("--dim", type=int, default=30)
    p.add_argument("--num-walks", type=int, default=100)
    p.add_argument("--walk-length", type=int, default=100)
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--quick", action="store_true", help="two-room-small, d = 4, 10 walks of 20 steps, one seed (CI)")
    args = p.parse_args()
    if args.quick:
        args.maze, args.dim, args.num_walks, args.walk_length, args.repeat = "two-room-small", 4, 10, 20, 1
    mdp = rlcore.load_env(args.maze)
    seeds = list(range(args.repeat))
    # Warm up imports (gensim) and caches outside the timings; d = 2: its 100 samples visit few states.
    grpi(mdp, GRPIConfig.of("node2vec", 2, num_walks=5, walk_length=20), np.random.default_rng(99))
    print(f"{args.maze}: {mdp.n_states} states, d = {args.dim}, {args.num_walks} walks of {args.walk_length} "
          f"steps, seeds {seeds[0]}..{seeds[-1]}")
    for method, target in TARGETS.items():
        config = GRPIConfig.of(method, args.dim, num_walks=args.num_walks, walk_length=args.walk_length)
        try:
            pooled, _ = time_runs(mdp, config, seeds)
        except rlcore.InputError as err:
            print(f"{method:9s} skipped: {err}")
            continue
        with threadpool_limits(1):
            single, results = time_runs(mdp, config, seeds)
            start = time.perf_counter()
            reports = [steps_to_goal(mdp, r.policy, np.random.default_rng(s)) for s, r in zip(seeds, results)]
            evaluation = (time.perf_counter() - start) / len(seeds)
        exact = [r.exact_avg_steps for r in reports]
        verdict = "OK" if min(single) < target else "SLOW"
        print(f"{method:9s} grpi: best {min(pooled):.3f} s / median {statistics.median(pooled):.3f} s (default BLAS), "
              f"best {min(single):.3f} s / median {statistics.median(single):.3f} s (1 BLAS thread); "
              f"target {target:.0f} s: {verdict}")
        print(f"{'':9s} LSPI iterations {[r.iterations for r in results]}, evaluation {evaluation:.3f} s; exact avg "
              f"steps {np.round(exact, 1).tolist()} (optimal {reports[0].optimal_avg_steps:.1f})")


if __name__ == "__main__":
    main()
