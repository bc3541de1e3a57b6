"""node2vec's two skip-gram engines against each other: MSE against V and subspace angles.

Run: ``/work/.venv/bin/python bench/bench_engine_agreement.py [--mazes four-room,two-room]
[--dims 4,10,32,64] [--seeds 5] [--quick]``; ``--quick``: two-room-small, d = 4 and 64 (more than its
states: the line that says so), 2 seeds (CI).

For each maze, d and seed 0..seeds-1: node2vec at its defaults (p = 1, q = 4, 10 walks x 10,
window 3, 5 negatives; ground-truth graph) with the default count engine and with the gensim
engine (10 epochs), the MSE of the least-squares fit of the random policy's values (thesis
§5.1, as ``bench_netmf_agreement.py``), mean ± standard error over the seeds, and the
principal angles between the two engines' feature spans for the same seed (mean cosine, 1 =
same subspace; the smallest cosine too), beside the mean cosine of random features of the same
size with gensim's span (the chance level).  The same seed draws the same walks in both engines.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np
from scipy.linalg import subspace_angles

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from rlcore.approximation import least_squares_fit  # noqa: E402
from rlcore.environments import load_env  # noqa: E402
from rlcore.representations import FeatureSpec, compute_features  # noqa: E402
from rlcore.solvers import state_values  # noqa: E402


def mean_se(xs) -> str:
    xs = np.asarray(xs, dtype=float)
    return f"{xs.mean():.4g} ± {xs.std(ddof=1) / np.sqrt(xs.size) if xs.size > 1 else 0:.2g}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mazes", default="four-room,two-room")
    parser.add_argument("--dims", default="4,10,32,64")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="two-room-small, d = 4 and 64, 2 seeds (CI)")
    args = parser.parse_args()
    if args.quick:
        args.mazes, args.dims, args.seeds = "two-room-small", "4,64", 2
    print(f"load average {os.getloadavg()[0]:.1f}; seeds 0..{args.seeds - 1}; cos: principal angles counts vs gensim")
    print("| maze | d | MSE counts | MSE gensim | MSE random | mean cos | min cos | mean cos random |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for maze in args.mazes.split(","):
        mdp = load_env(maze)
        V = state_values(mdp, "random")
        for d in map(int, args.dims.split(",")):
            if d > mdp.n_states:
                print(f"| {maze} ({mdp.n_states}) | {d} | - (more dimensions than states) | | | | | |")
                continue
            mse = {"counts": [], "gensim": [], "random": []}
            cos, low, chance = [], [], []
            for seed in range(args.seeds):
                F = {e: compute_features(mdp, FeatureSpec.of("node2vec", d, seed, engine=e)) for e in ("counts", "gensim")}
                F["random"] = compute_features(mdp, FeatureSpec.of("random", d, seed))
                for name, X in F.items():
                    mse[name].append(least_squares_fit(X, V).mse)
                angles = np.cos(subspace_angles(F["counts"], F["gensim"]))
                cos.append(angles.mean())
                low.append(angles.min())
                chance.append(np.cos(subspace_angles(F["random"], F["gensim"])).mean())
            print(f"| {maze} ({mdp.n_states}) | {d} | {mean_se(mse['counts'])} | {mean_se(mse['gensim'])} | "
                  f"{mean_se(mse['random'])} | {mean_se(cos)} | {mean_se(low)} | {mean_se(chance)} |", flush=True)
    print(f"load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
