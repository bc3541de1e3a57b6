"""Speed of deep Q(lambda) / QET(lambda) on MinAtar Breakout (issue 12's Speed section).

Prints, for both algorithms: environment steps per second of the jitted, vmapped
``lax.scan`` (rlcore.deep.runner.run_chunk) for 1 seed and for 10 seeds (summed over
seeds); the same update driven by a plain Python loop, one jitted call per step (the
ratio); the bytes of parameters, traces and ADAM moments that one step must read and
write; and the machine's measured copy bandwidth (numpy, arrays well beyond the caches
and arrays the size of the learner's state).  Compile time is excluded (each program
runs once before it is timed).  The machine is shared, so figures are noisy: each is
the best of ``--repeats`` runs.

    python bench/bench_deep.py [--frames 5000] [--repeats 3]
"""

from __future__ import annotations

import argparse
import time

import jax
import jax.numpy as jnp
import numpy as np

from rlcore.deep import agent, network, runner
from rlcore.deep.config import algo_config


def best_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def scan_rate(cfg, n_seeds: int, frames: int, repeats: int) -> float:
    carry = runner.init_runs(cfg, 1, jnp.arange(n_seeds))
    lrs = jnp.asarray([1e-4], jnp.float32)
    run = lambda: jax.block_until_ready(runner.run_chunk(cfg, frames, 1, lrs, carry))
    run()
    return n_seeds * frames / best_time(run, repeats)


def loop_rate(cfg, frames: int, repeats: int) -> float:
    carry = jax.tree.map(lambda x: x[0, 0], runner.init_runs(cfg, 1, jnp.arange(1)))
    one = jax.jit(lambda c: runner.step(cfg, 1e-4, c)[0])

    def run():
        c = carry
        for _ in range(frames):
            c = one(c)
        jax.block_until_ready(c)
    one(carry)
    return frames / best_time(run, repeats)


def state_bytes(cfg) -> dict:
    """Bytes of one learner's float32 state and the traffic of one step (read + write)."""
    carry = jax.tree.map(lambda x: x[0, 0], runner.init_runs(cfg, 1, jnp.arange(1)))
    learner = carry.learner
    size = lambda tree: sum(int(x.size) * x.dtype.itemsize for x in jax.tree.leaves(tree))
    params, traces = size(learner.params), size(learner.trace)
    moments = size(learner.opt)
    theta = size(learner.theta) + size(learner.theta_opt)
    # forward + backward read the weights twice; the update reads and writes weights,
    # traces, ADAM moments (and Theta with its moments for QET)
    traffic = 2 * params + 2 * (params + traces + moments + theta)
    return {"params": params, "state": params + traces + moments + theta, "traffic": traffic}


def copy_bandwidth(n_bytes: int, repeats: int = 5) -> float:
    """GB/s of ``dst[:] = src`` (one read plus one write per byte) on float32 arrays of ``n_bytes``."""
    src = np.ones(n_bytes // 4, np.float32)
    dst = np.empty_like(src)
    loops = max(1, int(2e8 // n_bytes))
    def run():
        for _ in range(loops):
            np.copyto(dst, src)
    run()
    return 2 * n_bytes * loops / best_time(run, repeats) / 1e9


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=5000, help="frames per timed run (default 5000)")
    p.add_argument("--loop-frames", type=int, default=1000, help="frames of the Python-loop run (default 1000)")
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args(argv)
    print(f"jax {jax.__version__} on {jax.devices()[0].platform}, {args.frames} frames per run, best of {args.repeats}")
    for algo in ("q", "qet"):
        cfg = algo_config(algo, "breakout")
        b = state_bytes(cfg)
        one = scan_rate(cfg, 1, args.frames, args.repeats)
        ten = scan_rate(cfg, 10, args.frames, args.repeats)
        loop = loop_rate(cfg, args.loop_frames, args.repeats)
        print(f"{cfg.label:9s} scan 1 seed {one:8.0f} steps/s | scan 10 seeds {ten:8.0f} steps/s summed | "
              f"python loop {loop:6.0f} steps/s (scan/loop {one / loop:4.1f}x)")
        print(f"{'':9s} state {b['state'] / 1e6:.2f} MB, traffic {b['traffic'] / 1e6:.2f} MB/step -> "
              f"{one * b['traffic'] / 1e9:.1f} GB/s at 1 seed, {ten * b['traffic'] / 1e9:.1f} GB/s at 10 seeds")
    for label, n in (("2 MB (one learner, in L2)", 2 << 20), ("20 MB (ten learners, L3)", 20 << 20),
                     ("1 GB (memory)", 1 << 30)):
        print(f"copy bandwidth {label}: {copy_bandwidth(n):.1f} GB/s")


if __name__ == "__main__":
    main()
