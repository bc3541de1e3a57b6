"""Benchmark: every study's run at its quick (and, with ``--full``, full) settings, timed.

    /work/.venv/bin/python bench/bench_studies.py [--full] [--timeout 60] [--write] [--quick]

Each run is a fresh ``python -m rlcore reproduce ID [--quick]`` process (nothing cached between
studies, as on a fresh server), its wall and CPU seconds printed with the load average.  A run
past ``--timeout`` seconds is stopped and recorded as longer than that.  ``--write`` stores the
measured seconds in ``rlcore/budgets/studies.json``, the table the Studies page estimates a run's
time from (:func:`rlcore.budgets.studies.study_seconds`); the interpreter's start-up and imports
(the least of three runs, printed) are subtracted, since a server has them loaded.  ``--quick``:
the cheapest study's quick run and one start-up (seconds; the script's check in CI; never written).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from rlcore.files import write_atomic  # noqa: E402
from rlcore.studies import STUDIES  # noqa: E402
from rlcore.budgets.studies import COSTS_FILE  # noqa: E402

#: ``--quick``: a study whose quick run takes a hundredth of a second (rlcore/budgets/studies.json).
QUICK_IDS = ["fig4.9"]


def timed(args: list[str], timeout: float) -> tuple[float, float, bool]:
    """(wall s, CPU s of the child, finished) of ``python args``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    try:
        subprocess.run([sys.executable, *args], cwd=ROOT, timeout=timeout, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env={**os.environ, "OMP_NUM_THREADS": "1"})
        done = True
    except subprocess.TimeoutExpired:
        done = False
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), done


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="also the full settings")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds before a run is stopped")
    parser.add_argument("--write", action="store_true", help=f"store the figures in {COSTS_FILE.name}")
    parser.add_argument("ids", nargs="*", help="studies to time (default all)")
    parser.add_argument("--quick", action="store_true", help=f"only {' and '.join(QUICK_IDS)}, one start-up (CI)")
    args = parser.parse_args()
    if args.quick and (args.write or args.full):
        parser.error("--quick times too little to store or to run full: drop --write and --full")
    ids = QUICK_IDS if args.quick else args.ids or sorted(STUDIES)
    starts = 1 if args.quick else 3
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    # The least of three: the first may also compile the modules' bytecode.
    start_up, start_cpu = min(timed(["-c", "import rlcore.studies, rlcore.commands.reproduce"], args.timeout)[:2]
                              for _ in range(starts))
    print(f"start-up (interpreter + imports, least of {starts}): {start_up:.2f} s wall, {start_cpu:.2f} s CPU")
    costs = json.loads(COSTS_FILE.read_text()) if COSTS_FILE.exists() else {}
    settings = [("quick", ["--quick"])] + ([("full", [])] if args.full else [])
    print(f"{'study':14s} {'setting':8s} {'wall s':>8s} {'CPU s':>8s}")
    with tempfile.TemporaryDirectory() as out:
        for study_id in ids:
            for name, flags in settings:
                wall, cpu, done = timed(["-m", "rlcore", "reproduce", study_id, *flags, "--out", out], args.timeout)
                shown = f"{wall:8.2f} {cpu:8.2f}" if done else f"  >{args.timeout:<5g} {cpu:8.2f}"
                print(f"{study_id:14s} {name:8s} {shown}", flush=True)
                # CPU seconds net of start-up: the work itself, steadier than wall time on a shared machine
                # (runs are single-threaded); a stopped run is recorded as at least its timeout.
                costs.setdefault(study_id, {})[name] = round(max(cpu - start_cpu, 0.01), 2) if done else (
                    f">{args.timeout:g}")
    print(f"load average {os.getloadavg()[0]:.1f}")
    if args.write:
        write_atomic(COSTS_FILE, json.dumps(dict(sorted(costs.items())), indent=1) + "\n")
        print(f"written: {COSTS_FILE}")


if __name__ == "__main__":
    main()
