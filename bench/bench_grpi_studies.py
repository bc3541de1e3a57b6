"""Time the Fig 4.8 study (GRPI steps to goal vs d) through run_sweep, quick and full.

Targets (issue 7): ``reproduce fig4.8 --quick`` under 60 s and the full study (6 methods x
7 d x 2 mazes x 20 runs) under 10 minutes on the 2-core machine.  Prints the wall time of
the study's ``run`` (as the CLI calls it: joblib workers, one BLAS thread) and of its
figure, the load average before and after (other engineers share the machine), the CPU
time of this process and its workers, and, with ``--per-method``, the median wall time of
one GRPI run per method (one process, one BLAS thread) so the full figure can be
predicted from the quick one.

    /work/.venv/bin/python bench/bench_grpi_studies.py [--full] [--per-method] [--quick]

``--quick``: the quick study cut down further (two-room, PVF and random at d = 10, one run) and
the per-method times on two-room at d = 10, one run each: seconds, the script's check in CI.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from threadpoolctl import threadpool_limits  # noqa: E402

from rlcore.studies import get_study  # noqa: E402
from rlcore.studies import ch4_grpi  # noqa: E402


def cpu_seconds() -> float:
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


#: ``--quick``: the study's run cut down to this (``run_fig48``'s keywords).
CUT_DOWN = dict(envs=("two-room",), methods=("pvf", "random"), dims=(10,), n_runs=1)


def time_study(quick: bool, **cut_down) -> None:
    study = get_study("fig4.8")
    load, cpu, start = os.getloadavg(), cpu_seconds(), time.perf_counter()
    data = study.run(quick=quick, seed=0, **cut_down)
    run_time = time.perf_counter() - start
    start = time.perf_counter()
    study.figure(data)
    figure_time = time.perf_counter() - start
    target = 60 if quick else 600
    label = ("quick" if quick else "full") + (f" cut down to {cut_down}" if cut_down else "")
    verdict = "no target" if cut_down else f"target {target} s: {'OK' if run_time + figure_time < target else 'SLOW'}"
    print(f"fig4.8 {label}: run {run_time:.1f} s + figure {figure_time:.2f} s ({verdict}); "
          f"CPU {cpu_seconds() - cpu:.0f} s "
          f"(this process; workers are counted when they exit); load {load[0]:.1f} before, "
          f"{os.getloadavg()[0]:.1f} after, {os.cpu_count()} cores")
    print(f"  {study.summary(data)}")


def time_methods(repeat: int = 3, cases=(("two-room", 30), ("obstacle-room", 50))) -> None:
    with threadpool_limits(limits=1, user_api="blas"):
        ch4_grpi.grpi_steps("two-room", "node2vec", 10, 0)  # imports gensim outside the timings
        for method in ch4_grpi.METHODS:
            times = []
            for seed in range(repeat):
                for env, dim in cases:
                    start = time.perf_counter()
                    ch4_grpi.grpi_steps(env, method, dim, seed)
                    times.append(time.perf_counter() - start)
            print(f"  {method:10s} median {statistics.median(times):.2f} s per GRPI run (+ evaluation)")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--full", action="store_true", help="also time the full study (minutes)")
    p.add_argument("--per-method", action="store_true", help="median time of one run per method")
    p.add_argument("--quick", action="store_true", help="cut down to seconds (CI)")
    args = p.parse_args()
    if args.quick:
        time_methods(1, (("two-room", 10),))
        time_study(quick=True, **CUT_DOWN)
        return
    if args.per_method:
        time_methods()
    time_study(quick=True)
    if args.full:
        time_study(quick=False)


if __name__ == "__main__":
    main()
