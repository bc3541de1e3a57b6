"""``reproduce``: run a thesis study, write DIR/ID.json (numbers) and DIR/ID.html (figure).

Each file is written whole (:func:`rlcore.files.atomic_file`): a run stopped while writing
leaves the previous file, never half of one.  ``--jobs N`` / ``--dask ADDRESS`` run the
study's sweeps (:func:`rlcore.sweep.run_sweep`) on N local processes or a Dask cluster: the
same numbers, bit for bit, in the same order (every task takes its seeds as arguments)."""

import json
import sys
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..files import atomic_file, write_atomic
from ..sweep import Workers, workers

NAME = "reproduce"
HELP = "reproduce a figure or table of the thesis as data (JSON) and a plotly figure (HTML)"


def add_arguments(p):
    p.add_argument("id", nargs="?", help="study id, e.g. fig4.6 (see --list)")
    p.add_argument("--list", action="store_true", help="list the study ids and exit")
    p.add_argument("--quick", action="store_true", help="small settings that finish in under a minute")
    p.add_argument("--seed", type=int, default=0, help="root seed of the study")
    p.add_argument("--out", default="out", help="output folder (default ./out)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--jobs", type=int, default=None, metavar="N",
                       help="run the study's sweeps on N local processes (same numbers as one)")
    where.add_argument("--dask", default=None, metavar="ADDRESS",
                       help="run them on the workers of a dask.distributed scheduler, e.g. tcp://host:8786 "
                            "(workers need rlcore installed: pip install 'rlcore[cluster]')")
    p.add_argument("--quiet", action="store_true", help="no progress bar (there is none when stderr is not a terminal)")


def _plain(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(type(obj).__name__)


def run(args):
    if not args.list:
        if not args.id:
            raise InputError("Give a study id or --list.")
        if args.seed < 0:
            raise InputError("The seed must be non-negative.")
        if Path(args.out).exists() and not Path(args.out).is_dir():
            raise InputError(f"--out {args.out} is a file, not a folder.")
    settings = Workers(jobs=args.jobs, dask=args.dask, progress=not args.quiet and sys.stderr.isatty())
    # Imported here: the studies pull in scipy.stats and scikit-learn, which every other
    # command would otherwise pay for at start-up.
    from ..studies import STUDIES, get_study

    if args.list:
        return {"studies": [{"id": s.id, "title": s.title} for s in STUDIES.values()]}
    study = get_study(args.id)
    with workers(settings):
        data = study.run(quick=args.quick, seed=args.seed)
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        write_atomic(out / f"{study.id}.json", json.dumps(data, default=_plain))
        with atomic_file(out / f"{study.id}.html", "w") as f:
            study.figure(data).write_html(f, include_plotlyjs=True)
    except OSError as err:
        raise InputError(f"Cannot write to {out}: {err}.") from err
    return {"id": study.id, "json": str(out / f"{study.id}.json"), "html": str(out / f"{study.id}.html"),
            "summary": study.summary(data)}
