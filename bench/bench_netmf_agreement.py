"""NetMF against SGNS node2vec: subspace agreement and MSE-vs-d curves (REPRODUCTION.md, NetMF section).

Run: ``/work/.venv/bin/python bench/bench_netmf_agreement.py [--maze four-room] [--seeds 3] [--quick]``
(``--quick``: two-room-small, d = 4 and 8, 2 seeds; CI).

For each d: the principal angles between the column spans of NetMF's features and of
node2vec's (gensim engine, the recorded studies' engine, pinned; and the 'counts' engine), printed
as the mean cosine of the angles (1 = same subspace), beside the same figure for random
features of the same size (the chance level), and the MSE of the least-squares fit of the
random policy's values (thesis §5.1) for each method; node2vec over ``--seeds`` seeds.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from scipy.linalg import subspace_angles

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from rlcore.approximation import least_squares_fit  # noqa: E402
from rlcore.environments import load_env  # noqa: E402
from rlcore.representations import FeatureSpec, compute_features  # noqa: E402
from rlcore.solvers import state_values  # noqa: E402


def mean_cosine(A: np.ndarray, B: np.ndarray) -> float:
    return float(np.mean(np.cos(subspace_angles(A, B))))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maze", default="four-room")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--dims", default="4,8,16,32,52")
    parser.add_argument("--quick", action="store_true", help="two-room-small, d = 4 and 8, 2 seeds (CI)")
    args = parser.parse_args()
    if args.quick:
        args.maze, args.dims, args.seeds = "two-room-small", "4,8", 2
    mdp = load_env(args.maze)
    V = state_values(mdp, "random")
    print(f"{args.maze} ({mdp.n_states} states), defaults p = 1, q = 4, 10 walks x 10, window 3; "
          f"seeds 0..{args.seeds - 1}; cos = mean cosine of the principal angles with NetMF")
    print("   d | cos gensim | cos counts | cos random | MSE netmf | MSE gensim | MSE counts | MSE random")
    for d in map(int, args.dims.split(",")):
        t = time.perf_counter()
        N = compute_features(mdp, FeatureSpec.of("netmf", d, 0))
        t_netmf = time.perf_counter() - t
        rows = {"gensim": [], "counts": [], "random": []}
        mse = {"gensim": [], "counts": [], "random": []}
        for seed in range(args.seeds):
            for name, spec in (("gensim", FeatureSpec.of("node2vec", d, seed, engine="gensim")),
                               ("counts", FeatureSpec.of("node2vec", d, seed, engine="counts")),
                               ("random", FeatureSpec.of("random", d, seed))):
                F = compute_features(mdp, spec)
                rows[name].append(mean_cosine(N, F))
                mse[name].append(least_squares_fit(F, V).mse)
        fmt = lambda xs: f"{np.mean(xs):.3f} ± {np.std(xs) / np.sqrt(len(xs)):.3f}"  # noqa: E731
        print(f"{d:4d} | {fmt(rows['gensim'])} | {fmt(rows['counts'])} | {fmt(rows['random'])} | "
              f"{least_squares_fit(N, V).mse:9.4g} | {np.mean(mse['gensim']):10.4g} | "
              f"{np.mean(mse['counts']):10.4g} | {np.mean(mse['random']):10.4g}   (netmf {t_netmf:.2f} s)",
              flush=True)


if __name__ == "__main__":
    main()
