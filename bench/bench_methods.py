"""Time GraphWave, VGAE, state2vec, SR, Krylov and BEBF on four-room at default settings.

Target (issue 3): every method under 5 s on four-room.  Prints one line per method:
wall time (best of ``--repeat`` runs) with OpenBLAS's default thread pool and with one
BLAS thread (on a loaded 2-core machine the default pool makes 100x100 dense algebra
up to 100x slower), and the MSE of the least-squares fit of the random policy's values
(a sanity check that the features mean something).

    /work/venv/bin/python bench/bench_methods.py [--maze four-room] [--dim 20] [--repeat 3] [--quick]

``--quick``: two-room-small, d = 4, one run each (CI).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from threadpoolctl import threadpool_limits  # noqa: E402

import rlcore  # noqa: E402
from rlcore import FeatureSpec, InputError, compute_features, least_squares_fit  # noqa: E402

METHODS = ("graphwave", "vgae", "state2vec", "sr", "krylov", "bebf", "random")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--maze", default="four-room")
    p.add_argument("--dim", type=int, default=20)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--quick", action="store_true", help="two-room-small, d = 4, one run (CI)")
    args = p.parse_args()
    if args.quick:
        args.maze, args.dim, args.repeat = "two-room-small", 4, 1
    mdp = rlcore.load_env(args.maze)
    V = rlcore.state_values(mdp, "random")
    print(f"{args.maze}: {mdp.n_states} states, d = {args.dim}, best of {args.repeat}")
    for name in METHODS:
        spec = FeatureSpec.of(name, args.dim)
        try:
            pooled = best_time(mdp, spec, args.repeat)
            with threadpool_limits(limits=1, user_api="blas"):
                single = best_time(mdp, spec, args.repeat)
        except InputError as err:
            print(f"{name:10s} {err}")
            continue
        mse = least_squares_fit(compute_features(mdp, spec), V).mse
        print(f"{name:10s} {pooled:7.3f} s (default BLAS threads) {single:7.3f} s (1 thread)   "
              f"MSE(V_random) {mse:10.4g}")


def best_time(mdp, spec, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        compute_features(mdp, spec)
        times.append(time.perf_counter() - start)
    return min(times)

if __name__ == "__main__":
    main()
