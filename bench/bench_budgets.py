"""The work estimates of rlcore.budgets beside measured times: each method on open rooms
of growing size, CPU seconds of one ``compute_features`` call (one BLAS thread, as the
app runs, after a warm-up call), the estimate, and their ratio.

    python bench/bench_budgets.py            # rooms up to 24 x 24 (576 states)
    python bench/bench_budgets.py --large    # and 40 x 40, 70 x 70 where a method allows
    python bench/bench_budgets.py --quick    # a 6 x 6 room only, d = 4 (checks the script runs)

Ends with the Representations page's worst case of issue 11 (a 100 x 100 maze, node2vec,
state2vec and GraphWave at ten dimensions each, 531 s of server CPU when it was
computed): its estimate, which the page refuses over the 10 s budget.
"""

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from threadpoolctl import threadpool_limits  # noqa: E402

import rlcore  # noqa: E402
from rlcore import budgets  # noqa: E402

LIMITS = {"struc2vec": 600, "vgae": 600}   # all-pairs methods: seconds grow as S^2, kept small here


def room(side: int) -> rlcore.FiniteMDP:
    rows = (["#" * (side + 2)] + ["#" + "." * side + "#"] * (side - 1) + ["#" + "." * (side - 1) + "G#"]
            + ["#" * (side + 2)])
    return rlcore.maze_to_mdp(rlcore.parse_maze("\n".join(rows)), rlcore.GridDynamics())


def measure(mdp, spec) -> float:
    start = time.process_time()
    rlcore.compute_features(mdp, spec)
    return time.process_time() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--large", action="store_true", help="also 40 x 40 and 70 x 70 rooms")
    parser.add_argument("--methods", default=",".join(sorted(budgets.COSTS)))
    parser.add_argument("--quick", action="store_true", help="a 6 x 6 room only, d = 4: a few seconds (CI)")
    args = parser.parse_args()
    threadpool_limits(limits=1, user_api="blas")
    sides = [6] if args.quick else [8, 16, 24] + ([40, 70] if args.large else [])
    dims = (4,) if args.quick else (4, 40)          # even: GraphWave's come in pairs
    print(f"{'method':<10} {'S':>5} {'d':>4} {'measured s':>11} {'estimate s':>11} {'ratio':>7}")
    worst = 1.0
    for method in args.methods.split(","):
        warm = room(4)                                                          # imports, JIT, first call
        rlcore.compute_features(warm, rlcore.FeatureSpec.of(method, warm.n_states if method == "onehot" else 2))
        for side in sides:
            mdp = room(side)
            if mdp.n_states > LIMITS.get(method, 5000):
                continue
            for dim in (mdp.n_states,) if method == "onehot" else dims:
                spec = rlcore.FeatureSpec.of(method, min(dim, mdp.n_states))
                try:
                    seconds = measure(mdp, spec)
                except rlcore.InputError as err:
                    print(f"{method:<10} {mdp.n_states:>5} {spec.dim:>4}  refused: {str(err)[:60]}")
                    continue
                estimate = budgets.feature_seconds(method, mdp.n_states, spec.dim, spec.kwargs)
                ratio = max(estimate, budgets.INSTANT) / max(seconds, budgets.INSTANT)
                worst = max(worst, ratio, 1 / ratio)
                print(f"{method:<10} {mdp.n_states:>5} {spec.dim:>4} {seconds:>11.3f} {estimate:>11.3f} "
                      f"{ratio:>7.2f}", flush=True)
    print(f"worst factor between estimate and measurement (both floored at {budgets.INSTANT} s): {worst:.2f} "
          f"(stated accuracy {budgets.ACCURACY})")
    big = room(98)                                      # 100 x 100 cells, walls included
    dims = range(10, 101, 10)
    estimate = budgets.work_seconds(big.n_states, [(m, d, rlcore.REGISTRY[m].defaults())
                                                   for m in ("node2vec", "state2vec", "graphwave") for d in dims])
    print(f"100 x 100 maze ({big.n_states} states), node2vec + state2vec + GraphWave at d = 10..100: "
          f"estimate {estimate.seconds:.0f} s ({estimate.describe()}); issue 11 measured 531 s")


if __name__ == "__main__":
    main()
