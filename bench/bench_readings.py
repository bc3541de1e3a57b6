"""Benchmark of the Fig 6.4 sweep under both step-size readings (per-step, per-weight), printed.

The full sweep (8 m x 4 d x 6 lambda x 10 seeds x 2 learners x 1024 episodes = 3840 runs
per reading) on pre-sampled episodes, vectorised in one process (float32, as the study),
once per reading; then a lean hand-written per-weight loop (1-D arrays, Python scalars,
``alpha_i = n(i)^-d`` per weight) timed on one TD and one ET run per m and extrapolated
linearly to 3840 runs.  Wall and CPU seconds are printed: the machine is shared.

Usage: python bench/bench_readings.py [--quick]

``--quick``: m = 1, 2; 2 seeds; 16 episodes: seconds, the script's check in CI.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from rlcore.credit import et, per_visit, run_prediction, sample_streams, td  # noqa: E402
from rlcore.credit.engine import seed_generators  # noqa: E402
from rlcore.credit.learners import STEP_SIZES  # noqa: E402
from rlcore.environments import multichain_mdp  # noqa: E402
from rlcore.studies.credit import EXPONENTS, LAMBDAS  # noqa: E402
from _lean_credit import lean_loop  # noqa: E402

MS = (1, 2, 4, 8, 16, 32, 64, 128)
SEEDS = list(range(10))
EPISODES = 1024
QUICK_MS, QUICK_SEEDS, QUICK_EPISODES = (1, 2), [0, 1], 16


def main():
    global MS, SEEDS, EPISODES
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="m = 1, 2; 2 seeds; 16 episodes (CI)")
    if parser.parse_args().quick:
        MS, SEEDS, EPISODES = QUICK_MS, QUICK_SEEDS, QUICK_EPISODES
    streams = {m: sample_streams(multichain_mdp(m, 4), EPISODES, seed_generators(SEEDS)) for m in MS}
    n_runs = 2 * len(LAMBDAS) * len(EXPONENTS) * len(SEEDS)
    print(f"Fig 6.4 sweep per reading: {len(MS) * n_runs} runs x {EPISODES} episodes (float32, one process)")
    wall, cpu_s = {}, {}
    for reading in STEP_SIZES:
        cfgs = [make(lam, per_visit(d), step_size=reading) for make in (td, et) for lam in LAMBDAS for d in EXPONENTS]
        start, cpu = time.perf_counter(), time.process_time()
        for m in MS:
            run_prediction(multichain_mdp(m, 4), cfgs, SEEDS, EPISODES, streams=streams[m], dtype=np.float32)
        wall[reading], cpu_s[reading] = time.perf_counter() - start, time.process_time() - cpu
        print(f"  {reading}: {wall[reading]:.2f} s wall, {cpu_s[reading]:.2f} s CPU")
    print(f"  both readings: {sum(wall.values()):.2f} s wall, {sum(cpu_s.values()):.2f} s CPU; per-weight / "
          f"per-step: {wall['per-weight'] / wall['per-step']:.2f} wall, {cpu_s['per-weight'] / cpu_s['per-step']:.2f} CPU")
    measured = np.zeros(2)
    for m in MS:
        mdp = multichain_mdp(m, 4)
        for expected in (False, True):
            measured += lean_loop(mdp.n_states, streams[m], 0, 0.9, 0.8, expected, per_weight=True)[:2]
    total = measured * n_runs / 2
    print(f"  lean hand-written per-weight loop: measured {2 * len(MS)} runs in {measured[0]:.2f} s wall, "
          f"{measured[1]:.2f} s CPU; extrapolated to {len(MS) * n_runs} runs: {total[0]:.1f} s wall, "
          f"{total[1]:.1f} s CPU; vectorised per-weight is {total[0] / wall['per-weight']:.1f}x faster (wall), "
          f"{total[1] / cpu_s['per-weight']:.1f}x (CPU)")


if __name__ == "__main__":
    main()
