"""Benchmark of the credit-assignment learners (rlcore.credit), printed as plain text.

1. The full Fig 6.4 sweep: 8 m x 4 d x 6 lambda x 10 seeds x 2 learners x 1024 episodes
   on the multi-chain (n = 4), vectorised (one batched TraceLearner per m and learner,
   the study's float32 and float64), against a plain per-step loop of the same learners
   (one TraceLearner of one run per configuration, stepping one transition at a time
   and computing its own step sizes), and against a lean hand-written loop of the same
   equations (1-D numpy arrays per run, Python scalars; the strongest plain baseline).
   The plain loops time a measured subset - for every m, one TD and one ET
   configuration on one seed, all 1024 episodes - and extrapolate linearly to the 480
   runs per m; the output says so.  The reference path (``path="reference"``: the pure
   functions of rlcore.credit.reference, one run at a time) is timed on the same two runs
   for m <= 16, what checking a result with it costs.  All use the same pre-sampled episodes
   (sampling is timed separately).  Wall and CPU seconds are printed, and the speed-ups in both:
   on a shared machine the CPU-second ratio is the steadier one.
2. The credit page's runs on the open world, every maze preset and a drawn 12x12 maze
   (``--animation`` runs only these, ``--sweep`` only part 1).

Usage: python bench/bench_credit.py [--jobs 2] [--animation | --sweep] [--quick]

``--quick``: the same runs at tiny sizes (m = 1, 2; 2 seeds; 16 episodes; the open world, the
two-room-small and the drawn maze for 5 episodes), a few seconds: the script's check in CI.
"""

from __future__ import annotations

import argparse
import os
from dataclasses import fields
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from rlcore.credit import (EpisodeStreams, TraceLearner, animation_frames, et, per_visit, run_prediction,  # noqa: E402
                           sample_streams, td)
from rlcore.credit.engine import seed_generators  # noqa: E402
from rlcore import PRESETS, GridDynamics, load_env, maze_to_mdp, parse_maze  # noqa: E402
from rlcore.environments import multichain_mdp, open_world_mdp  # noqa: E402
from rlcore.studies.credit import EXPONENTS, LAMBDAS, multichain_sweep, multichain_sweep_cost  # noqa: E402
from rlcore.sweep import run_sweep  # noqa: E402
from _lean_credit import lean_loop  # noqa: E402

MS = (1, 2, 4, 8, 16, 32, 64, 128)
SEEDS = list(range(10))
EPISODES = 1024
QUICK_MS, QUICK_SEEDS, QUICK_EPISODES = (1, 2), [0, 1], 16
QUICK_ENVS, QUICK_ANIMATION_EPISODES = ("open-world", "two-room-small", "drawn 12x12"), 5


def configs():
    return [make(lam, per_visit(d)) for make in (td, et) for lam in LAMBDAS for d in EXPONENTS]


def plain_loop(mdp, config, streams, seed_index: int) -> float:
    """Seconds for one run, one transition per call, step sizes from the learner's own counts."""
    learner = TraceLearner([config], mdp.n_states)
    cols = [streams.s[seed_index], streams.r[seed_index], streams.discount[seed_index], streams.s_next[seed_index]]
    first, active = streams.first[seed_index], streams.active[seed_index]
    start = time.perf_counter()
    for t in range(streams.n_steps):
        if not active[t]:
            break
        if first[t]:
            learner.begin_episode()
        learner.step(*(np.array([c[t]]) for c in cols))
    return time.perf_counter() - start


def reference_runs(mdp, streams, seed_index: int) -> float:
    """Seconds of TD(0.9) and ET(0.9) (alpha = n(s)^-0.8) on stream ``seed_index`` through
    ``run_prediction(..., path="reference")``."""
    one = EpisodeStreams(*(getattr(streams, f.name)[seed_index:seed_index + 1] for f in fields(EpisodeStreams)))
    start = time.perf_counter()
    run_prediction(mdp, [td(0.9, per_visit(0.8)), et(0.9, per_visit(0.8))], [0], EPISODES, streams=one,
                   path="reference")
    return time.perf_counter() - start


def main():
    global MS, SEEDS, EPISODES
    parser = argparse.ArgumentParser()
    parser.add_argument("--jobs", type=int, default=2, help="workers for the run_sweep variant (default 2)")
    parser.add_argument("--animation", action="store_true", help="only the credit page's runs")
    parser.add_argument("--sweep", action="store_true", help="only the Fig 6.4 sweep")
    parser.add_argument("--quick", action="store_true", help="tiny sizes, a few seconds (CI)")
    args = parser.parse_args()
    if args.quick:
        MS, SEEDS, EPISODES = QUICK_MS, QUICK_SEEDS, QUICK_EPISODES
    if args.animation:
        animation_bench(args.quick)
        return
    cfgs = configs()
    runs_per_m = len(cfgs) * len(SEEDS)
    print(f"Fig 6.4 sweep: {len(MS)} m x {len(EXPONENTS)} d x {len(LAMBDAS)} lambda x {len(SEEDS)} seeds "
          f"x 2 learners x {EPISODES} episodes = {len(MS) * runs_per_m} runs "
          f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")

    start = time.perf_counter()
    streams = {m: sample_streams(multichain_mdp(m, 4), EPISODES, seed_generators(SEEDS)) for m in MS}
    sampling = time.perf_counter() - start
    print(f"  sampling the episodes (10 seeds x 8 m): {sampling:.2f} s")

    vectorised, vectorised_cpu = {}, {}
    for dtype in (np.float32, np.float64):
        start, cpu = time.perf_counter(), time.process_time()
        for m in MS:
            run_prediction(multichain_mdp(m, 4), cfgs, SEEDS, EPISODES, streams=streams[m], dtype=dtype)
        vectorised[dtype.__name__] = time.perf_counter() - start
        vectorised_cpu[dtype.__name__] = time.process_time() - cpu
        print(f"  vectorised ({dtype.__name__}, one process): {vectorised[dtype.__name__]:.2f} s wall, "
              f"{vectorised_cpu[dtype.__name__]:.2f} s CPU")

    start = time.perf_counter()
    run_sweep(multichain_sweep, [dict(m=m, n=4, seeds=SEEDS, n_episodes=EPISODES) for m in MS], n_jobs=args.jobs,
              cost=multichain_sweep_cost)
    swept = time.perf_counter() - start
    if args.jobs != 1:
        from joblib.externals.loky import get_reusable_executor
        get_reusable_executor().shutdown(wait=True)      # the workers exit, so their CPU time is counted
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    print(f"  vectorised (float32, the fig6.4 study through run_sweep, {args.jobs} jobs, sampling included): "
          f"{swept:.2f} s wall ({usage.ru_utime + usage.ru_stime:.2f} s CPU in the workers, their imports included)")

    plain_total, measured, lean_total, lean_measured, lean_cpu_total, lean_cpu = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    for m in MS:
        mdp = multichain_mdp(m, 4)
        per_run = [plain_loop(mdp, config, streams[m], 0) for config in (td(0.9, per_visit(0.8)), et(0.9, per_visit(0.8)))]
        measured += sum(per_run)
        plain_total += (per_run[0] + per_run[1]) * runs_per_m / 2
        lean, cpu, _ = zip(*(lean_loop(mdp.n_states, streams[m], 0, 0.9, 0.8, expected) for expected in (False, True)))
        lean_measured += sum(lean)
        lean_total += sum(lean) * runs_per_m / 2
        lean_cpu += sum(cpu)
        lean_cpu_total += sum(cpu) * runs_per_m / 2
    print(f"  plain per-step loop of TraceLearner: measured {2 * len(MS)} runs in {measured:.2f} s; "
          f"extrapolated linearly to all {len(MS) * runs_per_m} runs: {plain_total:.1f} s")
    checked = [m for m in MS if m <= 16]
    seconds = {m: reference_runs(multichain_mdp(m, 4), streams[m], 0) for m in checked}
    print("  reference path, the same two runs (TD and ET, one seed): "
          + ", ".join(f"m = {m} {s:.2f} s" for m, s in seconds.items()))
    print(f"  lean hand-written loop: measured {2 * len(MS)} runs in {lean_measured:.2f} s; "
          f"extrapolated linearly: {lean_total:.1f} s wall ({lean_cpu:.2f} s CPU measured, {lean_cpu_total:.1f} s "
          "CPU extrapolated)")
    for name, seconds in vectorised.items():
        print(f"  speed-up, vectorised {name}: {plain_total / seconds:.0f}x vs the TraceLearner loop, "
              f"{lean_total / seconds:.1f}x vs the lean loop (wall), {lean_cpu_total / vectorised_cpu[name]:.1f}x "
              "(CPU seconds)")
    print(f"  speed-up, run_sweep variant: {plain_total / swept:.0f}x vs the TraceLearner loop, "
          f"{lean_total / swept:.1f}x vs the lean loop (wall; load average now {os.getloadavg()[0]:.1f})")
    if not args.sweep:
        animation_bench(args.quick)


def animation_bench(quick: bool = False):
    """The credit page's computations (rlcore side): per environment, the summary run (values at
    episode ends, learning every episode) and the window run (every step of the episodes around
    the first reward), with the frames' bytes and the budget's estimate beside the measured time."""
    from rlcore.credit import animation

    maze_12 = "\n".join(["############"] + ["#..........#"] * 9 + ["#.........G#", "############"])
    envs = {"open-world": (open_world_mdp(), 100)}
    envs.update({name: (load_env(name), 20 if load_env(name).n_states <= 1000 else 10)
                 for name, preset in PRESETS.items() if preset.maze is not None})
    envs["drawn 12x12"] = (maze_to_mdp(parse_maze(maze_12), GridDynamics()), 20)
    if quick:
        envs = {name: (envs[name][0], QUICK_ANIMATION_EPISODES) for name in QUICK_ENVS}
    animation_frames(open_world_mdp(), 5, 0)                             # warm-up (imports, caches)
    print("Credit page runs (TD(0) | TD(0.9) | ET(0.9), page defaults):")
    for name, (mdp, n) in envs.items():
        start = time.perf_counter()
        summary = animation_frames(mdp, n, 0)
        summary_s = time.perf_counter() - start
        first = int(summary.reward_episodes[0]) if summary.n_rewards else 0
        start = time.perf_counter()
        window = animation_frames(mdp, n, 0, view="steps", window=(max(0, first - 1), min(n - 1, first + 1)))
        window_s = time.perf_counter() - start
        estimate = animation.learning_seconds(mdp.n_states, summary.n_transitions)
        print(f"  {name:<16} {mdp.n_states:>5} states, {n:>3} episodes, {summary.n_transitions:>6} transitions: "
              f"summary {summary_s:5.2f} s (estimated {estimate:4.2f} s, {summary.nbytes / 2**20:5.1f} MB), "
              f"window {window_s:5.2f} s ({len(window.t)} frames, stride {window.stride}, "
              f"{window.nbytes / 2**20:4.1f} MB)", flush=True)

if __name__ == "__main__":
    main()
