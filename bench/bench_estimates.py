"""Work estimates against measured runs: estimated / measured seconds and bytes.

For the credit command's run (sampling + learning, :func:`rlcore.commands.credit.credit_cost`),
the sampler alone (:func:`rlcore.credit.trajectories.sample_streams_cost`), state2vec's training
(:func:`rlcore.representations.state2vec.state2vec_cost`) and the multi-chain's construction
(:func:`rlcore.environments.multichain_mdp_cost`), at sizes a few times larger than the tests'.
Bytes are tracemalloc's peak (every numpy allocation); seconds are wall time without
tracemalloc.  A ratio above 1 is an over-estimate (the safe side for a refusal).

Then node2vec's work estimate (:func:`rlcore.budgets.feature_seconds`) for each skip-gram engine
against the CPU seconds of ``compute_features`` (one BLAS thread, as the app runs, after a
warm-up; best of two below 2 s), from four-room to the three-room; ``--large`` adds the
three-room at bench_walks.py's end-to-end settings.

Usage: python bench/bench_estimates.py [--only node2vec] [--large] [--quick]

``--quick``: every kind of case once at tiny sizes (two-room-small, a few episodes), for CI.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from threadpoolctl import threadpool_limits  # noqa: E402

from rlcore.budgets import feature_seconds  # noqa: E402
from rlcore.commands.credit import credit_cost  # noqa: E402
from rlcore.credit import et, run_prediction, td  # noqa: E402
from rlcore.credit.engine import seed_generators  # noqa: E402
from rlcore.credit.schedules import Schedule  # noqa: E402
from rlcore.credit.trajectories import expected_episode_length, sample_streams, sample_streams_cost  # noqa: E402
from rlcore.environments import load_env, multichain_mdp, multichain_mdp_cost  # noqa: E402
from rlcore.representations import FeatureSpec, compute_features  # noqa: E402
from rlcore.representations.state2vec import corpus_from_walks, state2vec_cost, train_state2vec  # noqa: E402

#: (maze, d, settings) of node2vec per engine; the gensim engine at its 10 epochs is slow past ~1,000 states.
NODE2VEC_CASES = {
    "counts": [("four-room", 10, {}), ("four-room", 52, {}), ("two-room", 32, {}), ("four-room", 20, {"window": 10}),
               ("four-room", 20, {"num_walks": 40, "walk_length": 40}), ("three-room", 10, {}),
               ("three-room", 64, {}), ("three-room", 10, {"steps": 50})],
    "gensim": [("four-room", 10, {}), ("four-room", 52, {}), ("two-room", 32, {}), ("four-room", 20, {"window": 10}),
               ("three-room", 10, {"epochs": 1})],
}
#: ``--quick``: one case per engine on the smallest preset.
QUICK_NODE2VEC_CASES = {"counts": [("two-room-small", 4, {})], "gensim": [("two-room-small", 4, {"epochs": 1})]}
#: ``--quick``: (env, algorithm, episodes, seeds) of the credit runs; (walks, length, d, samples, epochs) of
#: state2vec on two-room-small; (m, n) of the multi-chain.
QUICK_CREDIT = [("multichain", "td", 20, 2), ("two-room-small", "et", 10, 2)]
QUICK_STATE2VEC, QUICK_MULTICHAIN = [(20, 20, 4, 2, 1)], [(4, 4)]
#: bench_walks.py's end-to-end spec (issue 10).
END_TO_END = dict(num_walks=10, walk_length=80, window=10, epochs=1)


def measure(fn):
    start = time.perf_counter()
    fn()
    seconds = time.perf_counter() - start
    tracemalloc.start()
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return seconds, peak


def report(name, estimate, measured):
    (es, eb), (ms, mb) = estimate, measured
    print(f"{name:55s} time {es:8.2f} s est / {ms:8.2f} s = {es / ms:5.2f}   "
          f"memory {eb / 2**20:8.1f} MB est / {mb / 2**20:8.1f} MB = {eb / mb:5.2f}", flush=True)


def cpu_seconds(mdp, spec) -> float:
    """CPU seconds of one ``compute_features`` call; best of two when it is short."""
    runs = []
    for _ in range(2):
        start = time.process_time()
        compute_features(mdp, spec)
        runs.append(time.process_time() - start)
        if runs[-1] > 2.0:
            break
    return min(runs)


def bench_node2vec(large: bool, quick: bool = False) -> None:
    print(f"node2vec work estimate (CPU s, one BLAS thread); load average {os.getloadavg()[0]:.1f}")
    with threadpool_limits(limits=1, user_api="blas"):
        warm = load_env("two-room-small")
        for engine in NODE2VEC_CASES:
            compute_features(warm, FeatureSpec.of("node2vec", 4, engine=engine))
        cases = [(e, *c) for e, cs in (QUICK_NODE2VEC_CASES if quick else NODE2VEC_CASES).items() for c in cs]
        if large:
            cases += [("counts", "three-room", 64, END_TO_END), ("gensim", "three-room", 64, END_TO_END)]
        for engine, maze, dim, settings in cases:
            mdp = load_env(maze)
            spec = FeatureSpec.of("node2vec", dim, 0, engine=engine, **settings)
            measured = cpu_seconds(mdp, spec)
            estimate = feature_seconds("node2vec", mdp.n_states, dim, spec.kwargs)
            print(f"  {engine:6s} {maze:10s} ({mdp.n_states:4d} states) d = {dim:2d} {settings or ''}: estimate "
                  f"{estimate:7.2f} s / measured {measured:7.2f} s = {estimate / measured:5.2f}", flush=True)
    print(f"load average {os.getloadavg()[0]:.1f}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", choices=("node2vec",), help="only node2vec's estimates")
    parser.add_argument("--large", action="store_true", help="also node2vec at the end-to-end settings")
    parser.add_argument("--quick", action="store_true", help="tiny sizes, seconds (CI)")
    args = parser.parse_args()
    if args.only != "node2vec":
        bench_credit_and_state2vec(args.quick)
    bench_node2vec(args.large, args.quick)


def bench_credit_and_state2vec(quick: bool = False):
    alpha = Schedule("visits", 1.0, 0.5)
    credit = QUICK_CREDIT if quick else [("multichain", "td", 2000, 10), ("multichain", "et", 2000, 10),
                                         ("two-room", "et", 100, 4), ("open-world", "td", 200, 10),
                                         ("four-room", "td", 50, 4)]
    for env, algo, episodes, seeds in credit:
        mdp = load_env(env)
        config = td(0.9, alpha) if algo == "td" else et(0.9, alpha, 0.0)
        mean = expected_episode_length(mdp, None, 1000)
        report(f"credit {env} {algo} {episodes} episodes x {seeds} seeds",
               credit_cost(algo, mdp.n_states, mdp.n_states, seeds, episodes, 1000, mean),
               measure(lambda: run_prediction(mdp, [config], list(range(seeds)), episodes, max_steps=1000)))
        report(f"  sampler alone",
               sample_streams_cost(episodes, seeds, 1000, mean),
               measure(lambda: sample_streams(mdp, episodes, seed_generators(range(seeds)), None, 1000)))
    maze = "two-room-small" if quick else "four-room"
    mdp = load_env(maze)
    state2vec = QUICK_STATE2VEC if quick else [(300, 100, 100, 5, 5), (300, 100, 10, 5, 5), (100, 100, 50, 10, 2)]
    for walks, length, dim, samples, epochs in state2vec:
        corpus = corpus_from_walks(mdp, walks, length, np.random.default_rng(0))
        report(f"state2vec {maze} {walks}x{length} d={dim} samples={samples} epochs={epochs}",
               state2vec_cost(corpus.tokens.size, corpus.vocabulary, dim, 5, samples, epochs),
               measure(lambda: train_state2vec(corpus, dim, np.random.default_rng(1), samples=samples,
                                               epochs=epochs)))
    for m, n in QUICK_MULTICHAIN if quick else [(64, 64), (256, 64)]:
        _, seconds, memory = multichain_mdp_cost(m, n)
        report(f"multichain_mdp({m}, {n})", (seconds, memory), measure(lambda: multichain_mdp(m, n)))


if __name__ == "__main__":
    main()
