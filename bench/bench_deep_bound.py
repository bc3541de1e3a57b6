"""How fast deep Q(lambda) / QET(lambda) could run here, against how fast it runs (issue 12).

Two measurements, each printed beside the JAX runner's own rate:

1. ``deep_update_bound.c``, compiled with the system's C compiler: the update of the
   dense layer's weights, trace and ADAM moments (and Theta with its moments for
   QET(lambda)) as one vectorised loop that reads and writes each element once, on 1
   and 2 threads, 10 seeds.  Nothing can update those arrays in fewer bytes, so its
   rate bounds any implementation's from above, before the forward pass and the game.
2. The JAX step taken apart (rlcore.deep.runner.run_chunk, 10 seeds vmapped): whole;
   with ``agent.update`` replaced by the forward and backward pass only (the weights
   never change); with the forward pass only.  The differences are what the update
   and the backward pass cost inside the scan.

The bound of a whole step is then ``seeds / (t_no_update + t_update_bound)``.

    python bench/bench_deep_bound.py [--frames 2000] [--repeats 2] [--quick]

``--quick``: 20 frames, one run each: the script's check in CI (mostly JAX's compile time).
Without the optional deep stack (requirements-deep.txt) the script says so and exits with status 0.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

try:
    import jax  # noqa: E402
    import jax.numpy as jnp  # noqa: E402
    import optax  # noqa: E402, F401
except ImportError as err:
    print(f"bench_deep_bound.py skipped: the deep stack is not installed ({err}); "
          "pip install -r requirements-deep.txt")
    sys.exit(0)

from rlcore.deep import agent, network, runner  # noqa: E402
from rlcore.deep.config import algo_config  # noqa: E402

SEEDS = 10


def compile_bound(out_dir: str) -> str:
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        sys.exit("bench_deep_bound: no C compiler (cc) on PATH")
    exe = os.path.join(out_dir, "deep_update_bound")
    subprocess.run([cc, "-O3", "-march=native", "-fno-math-errno", "-fopenmp", str(ROOT / "bench" /
                    "deep_update_bound.c"), "-o", exe, "-lm"], check=True)
    return exe


def bound_rate(exe: str, qet: bool, threads: int, steps: int, repeats: int) -> dict:
    runs = [json.loads(subprocess.run([exe, str(SEEDS), str(steps), str(int(qet))], check=True, capture_output=True,
                                      text=True, env={**os.environ, "OMP_NUM_THREADS": str(threads)}).stdout)
            for _ in range(repeats)]
    return max(runs, key=lambda r: r["seed_steps_per_s"])


def _without_update(forward_only: bool):
    """``agent.update`` that leaves the learner as it is: the forward (and backward) pass only."""
    def update(cfg, model, learner, lr, obs, action, reward, discount, obs_next, gamma_prev, v, expected=None):
        if forward_only:
            q = network.features(learner.params["torso"], jnp.stack([obs, obs_next])) @ learner.params["head"].T
            return learner, q[1]
        q, _, grad = model(learner.params, obs, obs_next, action)
        # the gradient must reach the carry, or XLA drops the backward pass as dead code
        touched = sum(jnp.sum(g) for g in jax.tree.leaves(grad))
        return learner._replace(trace={**learner.trace, "head": learner.trace["head"] + 1e-30 * touched}), q[1]
    return update


@contextmanager
def patched_update(replacement):
    original = agent.update
    agent.update = replacement
    jax.clear_caches()                    # run_chunk is jitted: trace it again with the replacement
    try:
        yield
    finally:
        agent.update = original
        jax.clear_caches()


def step_ms(cfg, frames: int, repeats: int) -> float:
    """Milliseconds per vmapped step of ``SEEDS`` seeds (compile excluded, best of ``repeats``)."""
    carry = runner.init_runs(cfg, 1, jnp.arange(SEEDS))
    lrs = jnp.asarray([1e-4], jnp.float32)
    run = lambda: jax.block_until_ready(runner.run_chunk(cfg, frames, 1, lrs, carry))
    run()
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - t)
    return 1e3 * best / frames


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=2000, help="frames per timed run (default 2000)")
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--quick", action="store_true", help="20 frames, one run: seconds (CI)")
    args = p.parse_args(argv)
    if args.quick:
        args.frames, args.repeats = 20, 1
    print(f"jax {jax.__version__}, {SEEDS} seeds, {args.frames} frames, best of {args.repeats}, "
          f"load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} CPUs")
    with tempfile.TemporaryDirectory() as tmp:
        exe = compile_bound(tmp)
        for algo in ("q", "qet"):
            cfg = algo_config(algo, "breakout")
            bounds = {t: bound_rate(exe, algo == "qet", t, args.frames, args.repeats) for t in (1, 2)}
            whole = step_ms(cfg, args.frames, args.repeats)
            with patched_update(_without_update(forward_only=False)):
                no_update = step_ms(cfg, args.frames, args.repeats)
            with patched_update(_without_update(forward_only=True)):
                forward = step_ms(cfg, args.frames, args.repeats)
            b2 = bounds[2]
            update_ms = 1e3 * SEEDS / b2["seed_steps_per_s"]
            print(f"{cfg.label}: update alone, ideal C loop, {b2['bytes_per_seed_step'] / 1e6:.2f} MB per seed-step: "
                  f"{bounds[1]['seed_steps_per_s']:.0f} seed-steps/s on 1 thread, {b2['seed_steps_per_s']:.0f} on 2 "
                  f"({b2['seed_steps_per_s'] * b2['bytes_per_seed_step'] / 1e9:.1f} GB/s)")
            print(f"{'':9s} JAX, ms per 10-seed step: whole {whole:.3f} (= {1e3 * SEEDS / whole:.0f} steps/s summed), "
                  f"without the update {no_update:.3f}, forward pass and game only {forward:.3f}")
            print(f"{'':9s} so the update costs {whole - no_update:.3f} ms in JAX against {update_ms:.3f} ms ideal; "
                  f"bound of a whole step: {1e3 * SEEDS / (no_update + update_ms):.0f} steps/s summed "
                  f"(JAX's own step without the update plus the ideal update)")


if __name__ == "__main__":
    main()
