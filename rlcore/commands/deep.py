"""``deep``: online deep Q(lambda) or QET(lambda) on a MinAtar game (§6.4.4-6.5, Fig 6.7-6.8).

Trains ``--seeds`` seeds for each ``--lr`` in one vmapped JAX program and prints the
learning curves: the mean undiscounted return of the episodes that ended in each window
of ``--bin`` frames, per learning rate as the mean over seeds and its standard error
(and per seed).  Needs the deep stack (``pip install -r requirements-deep.txt``);
without it the command says so and exits with status 2.
"""

import math
import warnings
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ..deep import checkpoint as checkpoint_file
from ..deep.config import GAME_NAMES, TRANSFORMS, algo_config, check_lrs, require_jax
from ..errors import InputError

NAME = "deep"
HELP = "deep Q(lambda) / QET(lambda) on a MinAtar game (JAX): learning curves as JSON"
MAX_RUN_FRAMES = 50_000_000        # frames x seeds x learning rates


def add_arguments(p):
    p.add_argument("--game", choices=GAME_NAMES, default="breakout", help="MinAtar game (default breakout)")
    p.add_argument("--algo", choices=("q", "qet"), required=True, help="Q(lambda) (eta = 1) or QET(lambda) (eta = 0)")
    p.add_argument("--lr", type=float, nargs="+", default=[1e-4], help="ADAM step size(s) (default 1e-4)")
    p.add_argument("--frames", type=int, default=100_000, help="frames per run (default 100000)")
    p.add_argument("--seeds", type=int, default=3, help="number of seeds (default 3)")
    p.add_argument("--seed", type=int, default=0, help="first seed (default 0)")
    p.add_argument("--lam", type=float, default=0.95, help="trace parameter lambda (default 0.95)")
    p.add_argument("--beta", type=float, default=0.1, help="expected-trace step size (default 0.1)")
    p.add_argument("--expected-transform", choices=TRANSFORMS, default="adam",
                   help="transform of the expected-trace update: adam (Alg. 4 line 18) or sgd")
    p.add_argument("--bin", type=int, default=None, help="frames per curve point (default frames / 50)")
    p.add_argument("--checkpoint", default=None, help="file to save progress to and resume from")


def curves_json(curves, lrs) -> dict:
    """Mean over seeds and standard error per learning rate; NaN (no episode ended) as None."""
    per_seed = curves.mean_return()                       # S x K x bins
    n = per_seed.shape[0]
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)    # a bin where no episode ended: None below
        mean = np.nanmean(per_seed, axis=0) if n else per_seed
        err = np.nanstd(per_seed, axis=0, ddof=1) / np.sqrt(n) if n > 1 else np.zeros_like(mean)
    clean = lambda a: [[None if not np.isfinite(v) else round(float(v), 4) for v in row] for row in a]
    return {"frames": curves.frames().tolist(), "lrs": list(lrs), "mean": clean(mean), "stderr": clean(err),
            "per_seed": [clean(s) for s in per_seed],
            "episodes": curves.episodes.sum(axis=-1).astype(int).tolist()}


def _check_checkpoint(path: str | None, settings: dict) -> None:
    """A checkpoint that exists must be one of this run (:func:`rlcore.deep.checkpoint.read`: data
    only, its settings and arrays checked), before JAX is loaded; the runner checks its state's
    every array again against what the settings make."""
    if path is not None and (Path(path).exists() or Path(path).is_symlink()):
        checkpoint_file.read(path, settings)


def run(args):
    # Every flag is checked before JAX is imported (seconds) or a run compiled.
    for name, low in (("frames", 1), ("seeds", 1)):
        if getattr(args, name) < low:
            raise InputError(f"--{name} must be at least {low}, got {getattr(args, name)}.")
    if args.seed < 0:
        raise InputError("The seed must be non-negative.")
    lrs = check_lrs(args.lr)
    if not (math.isfinite(args.beta) and 0.0 < args.beta <= 1.0):
        raise InputError(f"--beta, the expected-trace step size, must be in (0, 1]; got {args.beta}.")
    if args.frames * args.seeds * len(lrs) > MAX_RUN_FRAMES:
        raise InputError(f"frames x seeds x learning rates is limited to {MAX_RUN_FRAMES:,} here.")
    if args.bin is not None and not 1 <= args.bin <= args.frames:
        raise InputError(f"--bin must be between 1 and --frames ({args.frames}), got {args.bin}.")
    bin_frames = args.bin or max(1, args.frames // 50)
    if args.frames % bin_frames:
        raise InputError(f"--frames ({args.frames}) must be a multiple of --bin ({bin_frames}).")
    cfg = algo_config(args.algo, args.game, lam=args.lam, beta=args.beta, expected_transform=args.expected_transform)
    seeds = range(args.seed, args.seed + args.seeds)
    _check_checkpoint(args.checkpoint, checkpoint_file.run_settings(asdict(cfg), lrs, seeds, bin_frames))
    require_jax()
    from ..deep.runner import train

    curves = train(cfg, lrs, seeds, args.frames, bin_frames=bin_frames, checkpoint=args.checkpoint)
    return {"game": args.game, "algo": cfg.label, "eta": cfg.eta, "lam": cfg.lam, "seeds": list(seeds),
            "bin_frames": bin_frames, **curves_json(curves, lrs)}
