"""Does the count engine's SGNS objective converge in its steps? (REPRODUCTION.md, node2vec section)

Run: ``/work/.venv/bin/python bench/bench_sgns_convergence.py [--mazes four-room,two-room]
[--dims 4,10,32] [--steps 50,100,200,400] [--seeds 0] [--quick]``; ``--quick``: two-room-small,
d = 4, 10 and 20 steps (CI).

For each maze, d and seed: node2vec's default walks (p = 1, q = 4, 10 walks x 10, window 3,
5 negatives) reduced to their pair counts, then :func:`rlcore.skipgram.sgns_from_counts` for
each number of steps (Adam, rate decaying linearly to zero over the run).  Prints the exact
objective (:func:`rlcore.skipgram.sgns_objective`, per node, no sampled negatives) every
``--every`` steps of the first run, and the final objective of every run beside its relative
change from the previous run: the steps at which more steps stop lowering the objective.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from rlcore.environments import load_env  # noqa: E402
from rlcore.representations import REGISTRY  # noqa: E402
from rlcore.representations.common import state_graph  # noqa: E402
from rlcore.skipgram import cooccurrence_counts, sgns_from_counts  # noqa: E402
from rlcore.walks import node2vec_walks  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mazes", default="four-room,two-room")
    parser.add_argument("--dims", default="4,10,32")
    parser.add_argument("--steps", default="50,100,200,400")
    parser.add_argument("--seeds", default="0")
    parser.add_argument("--lrs", default="0.05", help="Adam's initial rates (comma-separated), each run over --steps")
    parser.add_argument("--every", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="two-room-small, d = 4, 10 and 20 steps (CI)")
    args = parser.parse_args()
    if args.quick:
        args.mazes, args.dims, args.steps = "two-room-small", "4", "10,20"
    p = REGISTRY["node2vec"].defaults()
    for maze in args.mazes.split(","):
        mdp = load_env(maze)
        for seed in map(int, args.seeds.split(",")):
            rng = np.random.default_rng(seed)
            W = state_graph(mdp, p, rng, None)
            walks = node2vec_walks(W, p["num_walks"], p["walk_length"], p["p"], p["q"], rng)
            counts, tokens = cooccurrence_counts(walks, mdp.n_states, p["window"])
            for d in map(int, args.dims.split(",")):
                for lr in map(float, args.lrs.split(",")):
                    previous = None
                    for k, steps in enumerate(map(int, args.steps.split(","))):
                        trace: list[float] = []
                        t = time.process_time()
                        sgns_from_counts(counts, tokens, d, p["negative"], steps, np.random.default_rng(seed + 1),
                                         lr=lr, trace=trace)
                        cpu = time.process_time() - t
                        if k == 0:
                            shown = " ".join(f"{trace[i]:.4f}" for i in range(0, steps + 1, args.every))
                            print(f"{maze} seed {seed} d = {d} lr = {lr}, objective every {args.every} of {steps} "
                                  f"steps: {shown}")
                        change = "" if previous is None else f", {(trace[-1] - previous) / abs(previous):+.2%} vs previous"
                        print(f"    {steps:4d} steps: final {trace[-1]:.5f}, last-step change "
                              f"{(trace[-1] - trace[-2]) / abs(trace[-2]):+.1e}{change} (CPU {cpu:.2f} s with the trace)",
                              flush=True)
                        previous = trace[-1]


if __name__ == "__main__":
    main()
