"""Speed-up of a study on more workers: sequential against ``--jobs 2`` against a two-worker Dask cluster.

1. ``rlcore reproduce fig6.4`` (full: 8 m x 2 step-size readings, 30 seeds x 1024 episodes each)
   run as a user runs it (a subprocess, start-up included): sequential, sequential with one BLAS
   thread (as each worker runs: joblib gives each of N workers 1/N of the cores' threads),
   ``--jobs 2`` and ``--dask`` on a ``dask scheduler`` with two ``dask worker`` processes (one
   thread each) started here on 127.0.0.1; wall and CPU seconds (all the processes'), and the
   speed-up against sequential (at most 2 on two cores).  The JSON files must be identical
   (checked; a difference is printed as such).
2. fig6.8 on a reduced grid (``--deep``): the deep study's tasks (game x algorithm x step size x
   seed block) through :func:`rlcore.studies.ch6_deep.run_curves` in this process, sequential,
   on 2 local processes and on the two-worker cluster.  Each process compiles each game's
   programs once (JAX), which the workers pay again: the figure says what that costs.

Usage: python bench/bench_cluster.py [--quick] [--deep] [--frames N]

``--quick``: part 1 on ``fig6.4 --quick`` and part 2 (with ``--deep``) on one game, a few seconds
of work; the check of this script in CI.  The machine is shared: load is printed beside the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextmanager
def dask_cluster(n_workers: int = 2):
    """A real scheduler and ``n_workers`` single-threaded worker processes; yields the address."""
    from distributed import Client
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "dask"]
    quiet = dict(env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    procs = [subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], **quiet)]
    procs += [subprocess.Popen([*dask, "worker", address, "--host", "127.0.0.1", "--nthreads", "1", "--no-dashboard",
                                "--no-nanny"], **quiet) for _ in range(n_workers)]
    try:
        with Client(address, timeout=60) as client:
            client.wait_for_workers(n_workers, timeout=120)
        yield address, [p.pid for p in procs]
    finally:
        for p in procs:
            p.send_signal(signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


def cpu_seconds(pids) -> float:
    """User + system CPU seconds of running processes (/proc/PID/stat)."""
    total = 0
    for pid in pids:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        total += int(fields[11]) + int(fields[12])
    return total / os.sysconf("SC_CLK_TCK")


def load() -> str:
    return "load %.1f" % os.getloadavg()[0]


ONE_BLAS_THREAD = {name: "1" for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}


def reproduce(study: str, quick: bool, extra: list[str], out: Path, cluster=(), env=None) -> tuple[float, float, str]:
    """Wall and CPU seconds of one ``rlcore reproduce`` run (the CLI's and its loky workers', which it
    waits for, and those of the ``cluster`` processes meanwhile), and the JSON it wrote."""
    before, cluster_before = os.times(), cpu_seconds(cluster)
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "rlcore", "reproduce", study, *(["--quick"] if quick else []),
                           "--out", str(out), *extra], env={**ENV, **(env or {})}, cwd=out.parent, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = os.times()
    if proc.returncode != 0:
        raise SystemExit(f"reproduce {study} {' '.join(extra)} failed: {proc.stderr.strip()}")
    cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
    return wall, cpu + cpu_seconds(cluster) - cluster_before, (out / f"{study}.json").read_text()


def bench_fig64(quick: bool) -> None:
    label = "fig6.4 --quick" if quick else "fig6.4 (full)"
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        rows = [("sequential", *reproduce("fig6.4", quick, [], tmp / "seq"))]
        # what one process does with the machine's BLAS threads left at one, as each worker's are
        rows.append(("sequential, 1 BLAS", *reproduce("fig6.4", quick, [], tmp / "seq1", env=ONE_BLAS_THREAD)))
        rows.append(("--jobs 2", *reproduce("fig6.4", quick, ["--jobs", "2"], tmp / "jobs")))
        with dask_cluster(2) as (address, pids):
            rows.append(("--dask, 2 workers", *reproduce("fig6.4", quick, ["--dask", address], tmp / "dask", pids)))
    base = rows[0][1]
    print(f"{label}, as the CLI runs it (start-up included), {load()}:")
    for name, wall, cpu, data in rows:
        same = "same JSON" if data == rows[0][3] else "JSON DIFFERS from sequential"
        print(f"  {name:<19} {wall:7.1f} s wall  speed-up {base / wall:4.2f}x  {cpu:7.1f} s CPU  ({same})")


def deep_grid(quick: bool, frames: int | None) -> dict:
    from rlcore.studies.ch6_deep import FIG6_8_GAMES
    if quick:
        return dict(games=FIG6_8_GAMES[:1], lrs=[1e-3], seeds=[0, 1], frames=frames or 500, bin_frames=100, window=1)
    # a final window of 3,000 frames: Freeway's episodes last 2,500
    return dict(games=FIG6_8_GAMES, lrs=[3e-4, 1e-3], seeds=[0, 1], frames=frames or 6_000, bin_frames=1_000, window=3)


def bench_fig68(quick: bool, frames: int | None) -> None:
    from rlcore.deep.config import INSTALL_HINT, require_jax
    from rlcore.errors import InputError
    try:
        require_jax()
    except InputError:
        print(f"fig6.8 reduced grid: skipped, the deep stack is not installed ({INSTALL_HINT})")
        return
    from rlcore.studies.ch6_deep import run_curves
    from rlcore.sweep import Workers, workers
    g = deep_grid(quick, frames)
    tasks = len(g["games"]) * 2 * len(g["lrs"])
    args = (g["games"], g["lrs"], g["seeds"], g["frames"], g["bin_frames"], g["window"])
    rows = []
    for name, settings in (("sequential", Workers()), ("2 processes", Workers(jobs=2)), ("dask, 2 workers", None)):
        start = time.perf_counter()
        if settings is None:
            with dask_cluster(2) as (address, _), workers(Workers(dask=address)):
                start = time.perf_counter()       # the cluster's start-up is not the study's
                data = run_curves(*args)
        else:
            with workers(settings):
                data = run_curves(*args)
        rows.append((name, time.perf_counter() - start, json.dumps(data)))
    print(f"fig6.8 reduced grid: {len(g['games'])} games x 2 algorithms x {len(g['lrs'])} step sizes x "
          f"{len(g['seeds'])} seeds, {g['frames']} frames ({tasks} tasks; sequential compiles in this process "
          f"once, each worker again), {load()}:")
    for name, wall, data in rows:
        same = "same numbers" if data == rows[0][2] else "NUMBERS DIFFER from sequential"
        print(f"  {name:<16} {wall:7.1f} s wall  speed-up {rows[0][1] / wall:4.2f}x  ({same})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="tiny settings, a few seconds of work")
    parser.add_argument("--deep", action="store_true", help="also the fig6.8 reduced grid (JAX)")
    parser.add_argument("--frames", type=int, default=None, help="frames per deep run (default 6000; quick 500)")
    args = parser.parse_args()
    bench_fig64(args.quick)
    if args.deep:
        bench_fig68(args.quick, args.frames)


if __name__ == "__main__":
    main()
