"""Speed of deep Q(lambda) / QET(lambda) on MinAtar Breakout (issue 12's Speed section).

Prints, for both algorithms: environment steps per second of the jitted, vmapped
``lax.scan`` (rlcore.deep.runner.run_chunk) for 1 seed and for 10 seeds (summed over
seeds); the same update driven by a plain Python loop, one jitted call per step (the
ratio); the bytes of parameters, traces and ADAM moments that one step must read and
write; and the machine's measured copy bandwidth (numpy, arrays well beyond the caches
and arrays the size of the learner's state).  Compile time is excluded (each program
runs once before it is timed).  The machine is shared, so figures are noisy: each is
the best of ``--repeats`` runs.

``--against REV`` times the rlcore of git revision ``REV`` (e.g. the commit before the
fused update) on the same settings, each old figure measured right after the new one in
a subprocess (same machine load), and prints the speed-ups.

    python bench/bench_deep.py [--frames 2000] [--repeats 2] [--against b0c0ab5] [--quick]

``--quick``: 20 frames (5 in the Python loop), one run each, a 256 MB copy for memory: the
script's check in CI (mostly JAX's compile time).  Without the optional deep stack
(requirements-deep.txt) the script says so and exits with status 0.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# the --against subprocess imports the old rlcore from the tree given after --tree
sys.path.insert(0, sys.argv[sys.argv.index("--tree") + 1] if "--tree" in sys.argv else str(ROOT))

try:
    import jax  # noqa: E402
    import jax.numpy as jnp  # noqa: E402
    import optax  # noqa: E402, F401
except ImportError as err:
    print(f"bench_deep.py skipped: the deep stack is not installed ({err}); pip install -r requirements-deep.txt")
    sys.exit(0)
import numpy as np  # noqa: E402

from rlcore.deep import runner  # noqa: E402
from rlcore.deep.config import algo_config  # noqa: E402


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
    jax.block_until_ready(one(one(carry)))      # twice: the carry it returns may trace once more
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


def old_tree(rev: str) -> str:
    """rlcore of git revision ``rev`` extracted into a temporary directory (for PYTHONPATH)."""
    out = tempfile.mkdtemp(prefix="rlcore-old-")
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "rlcore"], check=True, capture_output=True)
    subprocess.run(["tar", "-x", "-C", out], input=archive.stdout, check=True)
    return out


def old_rate(tree: str, algo: str, n_seeds: int, frames: int, repeats: int) -> float:
    """:func:`scan_rate` of the old rlcore, in a subprocess whose ``rlcore`` is ``tree``'s."""
    proc = subprocess.run([sys.executable, __file__, "--tree", tree, "--one", algo, str(n_seeds), "--frames",
                           str(frames), "--repeats", str(repeats)], capture_output=True, text=True, check=True)
    return json.loads(proc.stdout.splitlines()[-1])["rate"]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=2000, help="frames per timed run (default 2000)")
    p.add_argument("--loop-frames", type=int, default=500, help="frames of the Python-loop run (default 500)")
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--against", metavar="REV", default=None, help="also time the rlcore of this git revision")
    p.add_argument("--one", nargs=2, metavar=("ALGO", "SEEDS"), help=argparse.SUPPRESS)
    p.add_argument("--tree", help=argparse.SUPPRESS)
    p.add_argument("--quick", action="store_true", help="20 frames, one run: seconds (CI)")
    args = p.parse_args(argv)
    if args.quick:
        args.frames, args.loop_frames, args.repeats = 20, 5, 1
    if args.one:                                  # the subprocess of --against
        rate = scan_rate(algo_config(args.one[0], "breakout"), int(args.one[1]), args.frames, args.repeats)
        print(json.dumps({"rate": rate}))
        return
    tree = old_tree(args.against) if args.against else None
    print(f"jax {jax.__version__} on {jax.devices()[0].platform}, {args.frames} frames per run, best of {args.repeats}"
          f", load average {os.getloadavg()[0]:.1f}")
    for algo in ("q", "qet"):
        cfg = algo_config(algo, "breakout")
        b = state_bytes(cfg)
        one = scan_rate(cfg, 1, args.frames, args.repeats)
        if tree:
            old = old_rate(tree, algo, 1, args.frames, args.repeats)
            print(f"{cfg.label:9s} 1 seed: {args.against} {old:8.0f} steps/s, now {one:8.0f} ({one / old:4.1f}x)")
        ten = scan_rate(cfg, 10, args.frames, args.repeats)
        if tree:
            old = old_rate(tree, algo, 10, max(100, args.frames // 10), 1)
            print(f"{cfg.label:9s} 10 seeds: {args.against} {old:8.0f} steps/s, now {ten:8.0f} ({ten / old:4.1f}x)")
        loop = loop_rate(cfg, args.loop_frames, args.repeats)
        print(f"{cfg.label:9s} scan 1 seed {one:8.0f} steps/s | scan 10 seeds {ten:8.0f} steps/s summed | "
              f"python loop {loop:6.0f} steps/s (scan/loop {one / loop:4.1f}x)")
        print(f"{'':9s} state {b['state'] / 1e6:.2f} MB, traffic {b['traffic'] / 1e6:.2f} MB/step -> "
              f"{one * b['traffic'] / 1e9:.1f} GB/s at 1 seed, {ten * b['traffic'] / 1e9:.1f} GB/s at 10 seeds")
    memory = ("256 MB (memory)", 256 << 20) if args.quick else ("1 GB (memory)", 1 << 30)
    for label, n in (("2 MB (one learner, in L2)", 2 << 20), ("20 MB (ten learners, L3)", 20 << 20), memory):
        print(f"copy bandwidth {label}: {copy_bandwidth(n):.1f} GB/s")


if __name__ == "__main__":
    main()
