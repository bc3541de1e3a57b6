"""How fast deep Q(lambda) / QET(lambda) could run here, against how fast it runs (issues 12, 27).

Measured in alternating rounds (``--rounds``), each round taking every measurement once, so a
change of the machine's load reaches all of them alike; each figure is the best of the rounds,
printed with its spread (worst / best - 1) and the range of the per-round ratios.  Threads are
pinned: the process (hence JAX's CPU thread pool, created on its first computation) and the C
loop run on the same ``--threads`` cores (``os.sched_setaffinity``; OpenMP with
``OMP_NUM_THREADS``, ``OMP_PROC_BIND=true``, ``OMP_PLACES=cores``).

1. ``deep_update_bound.c``, compiled with the system's C compiler: the update of the dense
   layer's weights, trace and ADAM moments (and Theta with its moments for QET(lambda)) as one
   vectorised loop that reads and writes each element once, 10 seeds.  Nothing can update those
   arrays in fewer bytes, so its rate bounds any implementation's from above.
2. The JAX step taken apart (rlcore.deep.runner.run_chunk, 10 seeds vmapped, compiled once per
   variant ahead of time): whole; with ``agent.update`` replaced by the forward and backward pass
   only (the weights never change); with the forward pass only.

The bound of a whole step is ``seeds / (t_no_update + t_update_bound)``; the JAX step's share of
it is the figure (issue 27's target: 0.8).  Where it falls short, the reason in numbers: the
bytes the update must move per step, the time JAX's update takes, and how many passes over those
bytes that time would allow at the machine's copy bandwidth (numpy, 256 MB, as
``bench/bench_deep.py`` measures it).

    python bench/bench_deep_bound.py [--frames 2000] [--rounds 5] [--threads 2] [--quick]

``--quick``: 20 frames, two rounds: the script's check in CI (mostly JAX's compile time).
Without the optional deep stack (requirements-deep.txt) the script says so and exits with status 0.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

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


def bound_run(exe: str, qet: bool, threads: int, steps: int) -> dict:
    """One run of the C loop on ``threads`` pinned OpenMP threads."""
    env = {**os.environ, "OMP_NUM_THREADS": str(threads), "OMP_PROC_BIND": "true", "OMP_PLACES": "cores"}
    return json.loads(subprocess.run([exe, str(SEEDS), str(steps), str(int(qet))], check=True, capture_output=True,
                                     text=True, env=env).stdout)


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
    if replacement is not None:
        agent.update = replacement
        jax.clear_caches()                # run_chunk is jitted: trace it again with the replacement
    try:
        yield
    finally:
        if replacement is not None:
            agent.update = original
            jax.clear_caches()


def compiled_step(cfg, frames: int, replacement=None):
    """A timer of one ``frames``-frame chunk of ``SEEDS`` vmapped seeds: ``run_chunk`` compiled ahead of
    time (with ``agent.update`` replaced by ``replacement`` if given), so the variants alternate freely;
    the timer's ``hlo`` is the compiled program's text."""
    carry = runner.init_runs(cfg, 1, jnp.arange(SEEDS))
    lrs = jnp.asarray([1e-4], jnp.float32)
    with patched_update(replacement):
        program = runner.run_chunk.lower(cfg, frames, 1, lrs, carry).compile()
    jax.block_until_ready(program(lrs, carry))

    def seconds() -> float:
        t = time.perf_counter()
        jax.block_until_ready(program(lrs, carry))
        return time.perf_counter() - t
    seconds.hlo = program.as_text()
    return seconds


#: Bytes per element of XLA's array types, the arrays in an HLO type string, one instruction line, and the
#: ops that move no array data themselves.
_DTYPE_BYTES = {"f32": 4, "s32": 4, "u32": 4, "f64": 8, "s64": 8, "u64": 8, "f16": 2, "bf16": 2, "pred": 1, "s8": 1, "u8": 1}
_ARRAY = re.compile(r"\b(f32|s32|u32|f64|s64|u64|f16|bf16|pred|s8|u8)\[([\d,]*)\]")
_INSTR = re.compile(r"^\s*(?:ROOT )?%([\w.\-]+) = (.+?) ([\w\-]+)\((.*?)\)(, .*)?$")
FREE = {"get-tuple-element", "bitcast", "tuple", "parameter", "constant", "while", "conditional", "call"}


def _bytes(types: str) -> list[int]:
    out = []
    for dtype, dims in _ARRAY.findall(types):
        n = 1
        for d in filter(None, dims.split(",")):
            n *= int(d)
        out.append(n * _DTYPE_BYTES[dtype])
    return out


def loop_traffic(hlo: str, min_bytes: int = 1 << 20) -> list[tuple[str, str, int]]:
    """``(instruction, op, bytes)`` of each instruction of the compiled program's main loop body (the
    ``while`` with the largest state: one frame of every seed) that reads or writes arrays of at least
    ``min_bytes``: the bytes of those operands and results, each counted once (a fused loop reads each
    operand once).  What the compiler makes the step move, as against what it must move."""
    computations, name = {}, None
    for line in hlo.splitlines():
        head = re.match(r"^(?:ENTRY )?%([\w.\-]+) .*\{$", line)
        if head:
            name, computations[head.group(1)] = head.group(1), []
        elif line.startswith("}"):
            name = None
        elif name is not None:
            computations[name].append(line)
    whiles = []
    for lines in computations.values():
        for line in lines:
            m = _INSTR.match(line)
            if m and m.group(3) == "while":
                body = re.search(r"body=%([\w.\-]+)", line).group(1)
                whiles.append((sum(_bytes(m.group(2))), body))
    body = max(whiles)[1]
    shapes, rows = {}, []
    for line in computations[body]:
        m = _INSTR.match(line)
        if not m:
            continue
        out, op, args = m.group(1), m.group(3), m.group(4)
        result = [b for b in _bytes(m.group(2)) if b >= min_bytes]
        shapes[out] = sum(_bytes(m.group(2)))
        if op in FREE:
            continue
        reads = [shapes.get(a, 0) for a in re.findall(r"%([\w.\-]+)", args)]
        moved = sum(result) + sum(r for r in reads if r >= min_bytes)
        if moved:
            rows.append((out, op, moved))
    return rows


def copy_bandwidth(n_bytes: int = 256 * 2 ** 20) -> float:
    """GB/s of ``dst[:] = src`` (a read and a write per byte) on float32 arrays of ``n_bytes``, best of 3
    (256 MB: beyond the caches, as bench/bench_deep.py measures it; the update's own state size: the
    bandwidth its arrays can have)."""
    src = np.ones(n_bytes // 4, np.float32)
    dst = np.empty_like(src)
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        np.copyto(dst, src)
        best = min(best, time.perf_counter() - t)
    return 2 * n_bytes / best / 1e9


def spread(values: list[float]) -> str:
    return f"spread {max(values) / min(values) - 1:.0%}"


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=2000, help="frames per timed run (default 2000)")
    p.add_argument("--rounds", type=int, default=5, help="alternating rounds; each figure is the best (default 5)")
    p.add_argument("--threads", type=int, default=os.cpu_count(), help="cores for JAX and the C loop (default all)")
    p.add_argument("--quick", action="store_true", help="20 frames, two rounds: seconds (CI)")
    args = p.parse_args(argv)
    if args.quick:
        args.frames, args.rounds = 20, 2
    cores = sorted(os.sched_getaffinity(0))[: args.threads]
    os.sched_setaffinity(0, cores)        # before JAX's first computation: its thread pool inherits it
    print(f"jax {jax.__version__}, {SEEDS} seeds, {args.frames} frames, best of {args.rounds} alternating rounds, "
          f"pinned to cores {cores}, load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} CPUs")
    bandwidth = copy_bandwidth()
    print(f"copy bandwidth 256 MB (numpy): {bandwidth:.1f} GB/s")
    with tempfile.TemporaryDirectory() as tmp:
        exe = compile_bound(tmp)
        for algo in ("q", "qet"):
            cfg = algo_config(algo, "breakout")
            timers = {"whole": compiled_step(cfg, args.frames),
                      "no_update": compiled_step(cfg, args.frames, _without_update(forward_only=False)),
                      "forward": compiled_step(cfg, args.frames, _without_update(forward_only=True))}
            ms: dict[str, list[float]] = {k: [] for k in (*timers, "update_bound")}
            ratios, bytes_per_seed_step = [], 0.0
            for _ in range(args.rounds):
                bound = bound_run(exe, algo == "qet", len(cores), args.frames)
                bytes_per_seed_step = bound["bytes_per_seed_step"]
                ms["update_bound"].append(1e3 * SEEDS / bound["seed_steps_per_s"])
                for name, timer in timers.items():
                    ms[name].append(1e3 * timer() / args.frames)
                ratios.append((ms["no_update"][-1] + ms["update_bound"][-1]) / ms["whole"][-1])
            best = {k: min(v) for k, v in ms.items()}
            bound_rate = 1e3 * SEEDS / (best["no_update"] + best["update_bound"])
            whole_rate = 1e3 * SEEDS / best["whole"]
            update_jax = best["whole"] - best["no_update"]
            state_bytes = SEEDS * bytes_per_seed_step / 2          # each element is read once and written once
            bandwidth_here = copy_bandwidth(int(state_bytes) // 4 * 4)
            ideal_ms = 1e3 * 2 * state_bytes / (bandwidth_here * 1e9)
            print(f"{cfg.label}: update alone, ideal C loop, {bytes_per_seed_step / 1e6:.2f} MB per seed-step: "
                  f"{best['update_bound']:.3f} ms per 10-seed step on {len(cores)} pinned threads "
                  f"({SEEDS * bytes_per_seed_step / best['update_bound'] / 1e6:.1f} GB/s; {spread(ms['update_bound'])})")
            print(f"{'':9s} JAX, ms per 10-seed step: whole {best['whole']:.3f} ({spread(ms['whole'])}), "
                  f"without the update {best['no_update']:.3f} ({spread(ms['no_update'])}), "
                  f"forward pass and game only {best['forward']:.3f} ({spread(ms['forward'])})")
            print(f"{'':9s} bound of a whole step: {bound_rate:.0f} steps/s summed (JAX's step without the update "
                  f"plus the ideal update); JAX {whole_rate:.0f} steps/s: {whole_rate / bound_rate:.2f} of the bound "
                  f"(per round {min(ratios):.2f}-{max(ratios):.2f}; target 0.8)")
            print(f"{'':9s} the update: {update_jax:.3f} ms in JAX against {best['update_bound']:.3f} ms ideal; a copy of "
                  f"its {state_bytes / 1e6:.1f} MB of state (10 seeds) runs at {bandwidth_here:.1f} GB/s, one read and "
                  f"one write of it in {ideal_ms:.3f} ms, so JAX's update takes {update_jax / ideal_ms:.1f} such passes")
            rows = loop_traffic(timers["whole"].hlo)
            moved = sum(b for *_, b in rows)
            print(f"{'':9s} the compiled step (XLA's loop body, arrays of 1 MB or more) moves {moved / 1e6:.1f} MB per "
                  f"10-seed step, {moved / (2 * state_bytes):.2f}x the ideal update's {2 * state_bytes / 1e6:.1f} MB: "
                  + ", ".join(f"{op} {b / 1e6:.1f}" for _, op, b in rows))


if __name__ == "__main__":
    main()
