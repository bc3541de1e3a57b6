"""How long the maze parser and the link decoder take on the largest and the most hostile inputs.

The robustness issue found two huge-line inputs that took over 5 s to refuse; here every input
of the fuzz tests' kinds at its largest, timed (best of 5 runs), refused or accepted.

    python bench/bench_parse.py [--quick]

``--quick``: the same inputs (each takes milliseconds), one run each instead of the best of 5 (CI).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import rlcore  # noqa: E402
from rlcore import MAX_CELLS, InputError, parse_maze  # noqa: E402
from rlcore.maze_edit import MAX_PACKED_CHARS, pack_maze  # noqa: E402


def best_of(fn, repeats: int = 5) -> tuple[float, str]:
    times, outcome = [], ""
    for _ in range(repeats):
        start = time.perf_counter()
        try:
            fn()
            outcome = "accepted"
        except InputError as err:
            outcome = f"refused: {str(err)[:60]}"
        times.append(time.perf_counter() - start)
    return min(times), outcome


def main() -> None:
    from appkit import ui

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one run of each input (CI)")
    repeats = 1 if parser.parse_args().quick else 5

    three_room = rlcore.PRESETS["three-room"].maze().text
    mazes = {
        "10 MB on one line": "." * 10_000_000,
        "5 M newlines": "\n" * 5_000_000,
        "1 M rows of 'G.'": "G.\n" * 1_000_000,
        "64,000 chars of NUL": "\x00" * 64_000,
        "64,000 chars, one long row": "G" + "." * 63_999,
        "three-room (5,000 cells), CRLF + BOM": "\ufeff" + three_room.replace("\n", "\r\n"),
        f"1 x {MAX_CELLS} (largest, one row)": "G" + "." * (MAX_CELLS - 1),
        f"{MAX_CELLS} x 1, CRLF (30,000 chars)": "\r\n".join(["G"] + ["."] * (MAX_CELLS - 1)),
        "100 x 100 + one row (too many cells)": "\n".join(["G" + "." * 99] * 101),
    }
    print(f"{'maze text':44s} {'chars':>11s} {'time':>10s}  outcome")
    for name, text in mazes.items():
        t, outcome = best_of(lambda: parse_maze(text), repeats)
        print(f"{name:44s} {len(text):>11,d} {t * 1e3:>8.2f} ms  {outcome}")

    bomb = pack_maze("#" * 400_000)
    links = {
        "80 settings of 200 chars": {f"cr_x{i}": "9" * 200 for i in range(80)},
        "the largest maze token": {"maze": pack_maze(three_room)},
        f"a zip bomb token ({len(bomb):,} chars)": {"maze": bomb},
        f"{MAX_PACKED_CHARS + 1:,} chars of base64": {"maze": "A" * (MAX_PACKED_CHARS + 1)},
        "a 5,000-digit dim": {"dim": "1" + "0" * 5000},
        "every hyperparameter of every method": {
            f"repr_0_{m}_{p.name}": str(p.default) for m in rlcore.REGISTRY for p in rlcore.REGISTRY[m].params
            if p.choices is None}
    }
    print(f"\n{'link':44s} {'settings':>11s} {'time':>10s}  problems")
    for name, params in links.items():
        start = time.perf_counter()
        for _ in range(repeats):
            link = ui.read_link(params)
        t = (time.perf_counter() - start) / repeats
        print(f"{name:44s} {len(params):>11,d} {t * 1e3:>8.2f} ms  {'; '.join(link.problems)[:60] or 'none'}")


if __name__ == "__main__":
    main()
