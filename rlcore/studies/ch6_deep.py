"""Fig 6.7 and 6.8 on MinAtar: online deep Q(lambda) against QET(lambda) (§6.4.4-6.5).

fig6.7: both algorithms at several ADAM step sizes on Breakout and Space Invaders, the
mean return per episode over seeds with its standard error against frames.  fig6.8:
the learning curves at the step size with the highest final QET(lambda) score of each
game (the thesis's selection rule for Fig 6.8) on Breakout and Seaquest (the MinAtar
namesakes of the thesis's Fig 6.8 games; Boxing has none) and the remaining MinAtar
games, Asterix and Freeway; a full fig6.8 run also runs the next seeds at the chosen step
sizes (:func:`heldout_verdicts`), since the rule favours QET on the seeds it chose on.
Every seed gives both algorithms the same initial network and game keys (paired).  The
verdict compares the area under the curve (mean return over the whole run) and the
final-window return, paired by seed.

The curves of full runs shipped with rlcore (``rlcore/data/deep/curves.json`` for fig6.7,
``curves-fig6.8.json`` for fig6.8) are read-only data: a full run (``quick=False``) writes its
own, small, to the user's cache (:func:`results_dir`, with its checkpoints; ``reproduce --out``
writes it where the user says), never into the checkout or the package.  The app's Deep traces
page and ``rlcore export`` show the user's run where there is one, the shipped one otherwise,
and say which (:func:`load_stored`).  Needs the deep stack (requirements-deep.txt).
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import _lazy as lazy
from ..deep.config import algo_config, require_jax
from ..errors import InputError
from ..files import cache_dir, cache_root, write_atomic
from . import Study, register_study

go = lazy.module("plotly.graph_objects")
make_subplots = lazy.function("plotly.subplots", "make_subplots")

DATA_DIR = Path(__file__).resolve().parents[1] / "data" / "deep"   # package data (pyproject.toml)
FIG6_7_GAMES = ("breakout", "space_invaders")
FIG6_8_GAMES = ("breakout", "seaquest", "asterix", "freeway")
COLORS = {"Q(0.95)": "#1f77b4", "QET(0.95)": "#ff7f0e"}
# quick: a few minutes on two cores; full: what the stored curves were made with
# (REPRODUCTION.md, deep): fig6.7's in about 15 minutes, fig6.8's in 41 minutes (54 of CPU:
# four games, QET's Theta growing with |A|^2), resumable from checkpoints
SETTINGS = {
    True: {"frames": 4_000, "seeds": 2, "lrs": (1e-3,), "bin": 500, "window": 2},
    False: {"frames": 6_000, "seeds": 2, "lrs": (3e-4, 1e-3), "bin": 500, "window": 3},
}
FIG6_8_FULL = {"frames": 50_000, "seeds": 5, "lrs": (3e-4, 1e-3), "bin": 1_000, "window": 5}
STORED = "curves.json"      # fig6.7's full run, which the page shows (and fig6.8's rule on it, without fig6.8's run)
STORED_FIG6_8 = "curves-fig6.8.json"
#: Largest stored-curves file read (the shipped ones are a few kB).
MAX_STORED_BYTES = 4_000_000
#: Seeds trained together in one task of a deep study (one vmapped scan): fewer tasks, but
#: each a worker's for longer; fig6.8's full run is 4 games x 2 algorithms x 2 step sizes x 1 block.
SEED_BLOCK = 5


def _paired(a: np.ndarray, b: np.ndarray) -> dict:
    """Mean of b - a over seeds and its standard error (NaN seeds dropped)."""
    d = (b - a)[np.isfinite(b - a)]
    se = float(d.std(ddof=1) / np.sqrt(d.size)) if d.size > 1 else float("nan")
    return {"diff": float(d.mean()) if d.size else float("nan"), "stderr": se, "n": int(d.size)}


def checkpoint_dir(study_id: str) -> Path:
    """Where a full run keeps its checkpoints (one per game and algorithm): the user's cache,
    created private and refused if another user could write there (:func:`rlcore.files.cache_dir`)."""
    return cache_dir("deep", study_id)


def results_dir(create: bool = True) -> Path:
    """Where a full run writes its curves for the app (``curves.json``, ...): the user's cache."""
    return cache_dir("deep", "results", create=create)


def checkpoint_name(game: str, algo: str, lr: float, seeds) -> str:
    """The checkpoint file of one :func:`deep_run` task in a study's checkpoint folder."""
    return f"{game}-{algo}-lr{lr:g}-seeds{seeds[0]}-{seeds[-1]}.npz"


def deep_run(game: str, algo: str, lr: float, seeds: list[int], frames: int, bin_frames: int,
             checkpoint: str | None = None, progress=None) -> tuple[np.ndarray, np.ndarray]:
    """One task of the deep studies' sweep (:func:`rlcore.run_sweep`): ``algo`` on ``game`` at
    step size ``lr`` for a block of seeds, trained together (rlcore.deep.runner.train, one vmapped
    scan); per seed and bin, the summed returns and the episode counts (``len(seeds) x bins``).
    With ``checkpoint`` (a file) it saves as it goes and resumes where a stopped run left off.  A
    run's numbers do not depend on the other runs trained beside it, so any split into tasks gives
    the curves of one run of all seeds and step sizes."""
    require_jax()
    from ..deep.runner import train

    curves = train(algo_config(algo, game), [lr], seeds, frames, bin_frames=bin_frames, progress=progress,
                   checkpoint=checkpoint)
    return curves.returns[:, 0], curves.episodes[:, 0]


def run_curves(games, lrs, seeds, frames: int, bin_frames: int, window: int, progress=None,
               checkpoints: Path | None = None) -> dict:
    """Both algorithms on every game: per game, algo and lr the mean curve, its s.e. and paired verdicts.

    Every game x algorithm x step size x block of :data:`SEED_BLOCK` seeds is one task of
    :func:`rlcore.run_sweep` (``reproduce --jobs/--dask`` spread them over workers).  With
    ``checkpoints`` (a folder) each task saves its state there as it goes (:func:`checkpoint_name`),
    and a run stopped part way resumes where it stopped.  ``progress(fraction)``: only for a
    sequential run (the app's)."""
    require_jax()
    from ..deep.config import check_lrs
    from ..deep.runner import Curves
    from ..sweep import run_sweep

    lrs, seeds = list(check_lrs(lrs)), [int(s) for s in seeds]
    if not seeds or min(seeds) < 0:
        raise InputError("Give at least one non-negative seed.")
    blocks = [seeds[i:i + SEED_BLOCK] for i in range(0, len(seeds), SEED_BLOCK)]
    keys = [(g, a, k, b) for g in games for a in ("q", "qet") for k in range(len(lrs)) for b in range(len(blocks))]
    configs = [dict(game=g, algo=a, lr=lrs[k], seeds=blocks[b], frames=frames, bin_frames=bin_frames) for g, a, k, b in keys]
    if checkpoints is not None:
        checkpoints.mkdir(parents=True, exist_ok=True)
        for c in configs:
            c["checkpoint"] = str(checkpoints / checkpoint_name(c["game"], c["algo"], c["lr"], c["seeds"]))
    if progress is not None:
        for i, c in enumerate(configs):
            c["progress"] = lambda done, total, i=i: progress((i + done / total) / len(configs))
    runs = dict(zip(keys, run_sweep(deep_run, configs)))

    out = {"frames_per_run": frames, "seeds": seeds, "lrs": lrs, "bin_frames": bin_frames,
           "window": window, "games": {}}
    for game in games:
        for algo in ("q", "qet"):
            cfg = algo_config(algo, game)
            parts = [[runs[game, algo, k, b] for b in range(len(blocks))] for k in range(len(lrs))]
            curves = Curves(*(np.stack([np.concatenate([p[j] for p in row]) for row in parts], axis=1)
                              for j in (0, 1)), bin_frames)                # S x K x bins
            per_seed = curves.mean_return(window)                          # S x K x points
            entry = out["games"].setdefault(game, {"frames": curves.frames(window).tolist(), "algos": {}})
            with np.errstate(invalid="ignore"):
                entry["algos"][cfg.label] = {
                    "mean": np.nanmean(per_seed, axis=0).tolist(),
                    "stderr": (np.nanstd(per_seed, axis=0, ddof=1) / np.sqrt(len(seeds))).tolist()
                    if len(seeds) > 1 else np.zeros(per_seed.shape[1:]).tolist(),
                    "auc": np.nanmean(per_seed, axis=2).tolist(),       # S x K: mean return over the run
                    "final": per_seed[:, :, -1].tolist(),              # S x K: the last window
                }
    for game, entry in out["games"].items():
        q, qet = (np.asarray(entry["algos"][k]["auc"], float) for k in ("Q(0.95)", "QET(0.95)"))
        qf, qetf = (np.asarray(entry["algos"][k]["final"], float) for k in ("Q(0.95)", "QET(0.95)"))
        entry["verdict"] = [{"lr": lr, "auc": _paired(q[:, k], qet[:, k]), "final": _paired(qf[:, k], qetf[:, k])}
                            for k, lr in enumerate(lrs)]
        if not np.isfinite(qetf).any():
            raise InputError(f"No episode of {game} ended in the last window of {window * bin_frames} frames, so "
                             "there is no final score to choose a step size by: run more frames or a wider window.")
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)            # a step size with no finished episode
            best = int(np.nanargmax(np.nanmean(qetf, axis=0)))
        entry["best_lr"] = lrs[best]
    return out


def heldout_verdicts(data: dict, seeds, checkpoints: Path | None = None) -> dict:
    """Fig 6.8's rule checked on other seeds: every game of ``data`` (:func:`run_curves`) at the
    step size chosen on ``data``'s seeds (``best_lr``: QET's best final score), run again on
    ``seeds`` with the same frames and windows, paired QET - Q.  The rule picks the step size
    where QET's last window is highest, so on the seeds it was picked on it favours QET; on
    others it cannot."""
    games = {}
    for game, entry in data["games"].items():
        lr = entry["best_lr"]
        run = run_curves([game], [lr], seeds, data["frames_per_run"], data["bin_frames"], data["window"],
                         checkpoints=checkpoints)["games"][game]
        games[game] = {**run["verdict"][0], "final_mean": {label: float(np.nanmean(np.asarray(a["final"], float)))
                                                           for label, a in run["algos"].items()}}
    return {"seeds": list(seeds), "games": games}


def _run(quick: bool, seed: int, games=None, stored: str = STORED, progress=None, full=None,
         study_id: str = "fig6.7", heldout: bool = False) -> dict:
    s = SETTINGS[True] if quick else full or SETTINGS[False]
    games = FIG6_7_GAMES if games is None else games
    data = run_curves(games, s["lrs"], range(seed, seed + s["seeds"]), s["frames"], s["bin"], s["window"], progress,
                      checkpoints=None if quick else checkpoint_dir(f"{study_id}-seed{seed}"))
    if heldout and not quick:            # the next seeds, at the step sizes these chose
        data["heldout"] = heldout_verdicts(data, range(seed + s["seeds"], seed + 2 * s["seeds"]),
                                           checkpoint_dir(f"{study_id}-seed{seed}-heldout"))
    data["quick"] = quick
    if not quick:
        write_atomic(results_dir() / stored, json.dumps(_rounded(data)))
    return data


def _rounded(obj):
    if isinstance(obj, float):
        return None if not np.isfinite(obj) else round(obj, 4)
    if isinstance(obj, dict):
        return {k: _rounded(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_rounded(v) for v in obj]
    return obj


@dataclass(frozen=True)
class StoredRun:
    """The curves of a full run, and where they come from: the user's own run (in their cache)
    or the one shipped with rlcore."""

    data: dict
    path: Path
    yours: bool

    @property
    def source(self) -> str:
        return (f"your full run ({self.path})" if self.yours else
                f"the run shipped with rlcore (rlcore/data/deep/{self.path.name})")


def load_stored(name: str = STORED) -> StoredRun | None:
    """The last full run of fig6.7 (or ``STORED_FIG6_8``): the user's own if their cache holds
    one, else the shipped one, else None.  A file that is not a run's curves (truncated, damaged,
    too large) raises :class:`InputError` naming it."""
    mine = results_dir(create=False) / name            # its folders checked before a file in them is read
    if mine.exists() or mine.is_symlink():
        return StoredRun(_read_run(mine), mine, True)
    shipped = DATA_DIR / name
    return StoredRun(_read_run(shipped), shipped, False) if shipped.exists() else None


def _read_run(path: Path) -> dict:
    def damaged(why: str) -> InputError:
        return InputError(f"The stored deep run {path} cannot be shown: {why}. "
                          + ("Remove it, or run python -m rlcore reproduce again." if path.is_relative_to(cache_root())
                             else "Reinstall rlcore or restore the file."))

    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_STORED_BYTES + 1)
    except OSError as err:
        raise damaged(err.strerror or "it cannot be read") from None
    if len(raw) > MAX_STORED_BYTES:
        raise damaged(f"it is larger than {MAX_STORED_BYTES // 1_000_000} MB")
    try:
        data = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError):
        raise damaged("it is not JSON (cut short?)") from None
    problem = _run_problem(data)
    if problem:
        raise damaged(problem)
    return data


def _run_problem(data) -> str | None:
    """What keeps ``data`` from being drawn and summarised (:func:`curves_figure`, :func:`summary`), or None."""
    if not isinstance(data, dict) or not isinstance(data.get("games"), dict) or not data["games"]:
        return "it has no games"
    lrs = data.get("lrs")
    if not (isinstance(lrs, list) and lrs and all(isinstance(x, (int, float)) for x in lrs)):
        return "its step sizes are missing"
    for key in ("frames_per_run", "bin_frames", "window"):
        if not isinstance(data.get(key), int):
            return f"its {key} is missing"
    if not (isinstance(data.get("seeds"), list) and data["seeds"]):
        return "its seeds are missing"
    for game, entry in data["games"].items():
        if not isinstance(entry, dict) or not isinstance(entry.get("frames"), list):
            return f"{str(game)[:30]} has no frames"
        n = len(entry["frames"])
        if entry.get("best_lr") not in lrs:
            return f"{str(game)[:30]}'s best step size is not one of its step sizes"
        algos = entry.get("algos")
        if not isinstance(algos, dict) or set(COLORS) - set(algos):
            return f"{str(game)[:30]} lacks an algorithm"
        for label in COLORS:
            for key in ("mean", "stderr"):
                rows = algos[label].get(key) if isinstance(algos[label], dict) else None
                if not (isinstance(rows, list) and len(rows) == len(lrs) and all(
                        isinstance(r, list) and len(r) == n and all(v is None or isinstance(v, (int, float))
                                                                    for v in r) for r in rows)):
                    return f"{str(game)[:30]}'s {label} {key} is not one curve per step size"
        verdict = entry.get("verdict")
        if not isinstance(verdict, list) or not all(_verdict_ok(v) for v in verdict):
            return f"{str(game)[:30]}'s verdict is damaged"
    held = data.get("heldout")
    if held is not None and not (isinstance(held, dict) and isinstance(held.get("seeds"), list) and held["seeds"]
                                 and isinstance(held.get("games"), dict)
                                 and all(_verdict_ok(v) for v in held["games"].values())):
        return "its held-out verdicts are damaged"
    return None


def _verdict_ok(v) -> bool:
    """A verdict :func:`summary` can write: numbers where it prints them."""
    number = lambda x: isinstance(x, (int, float)) and not isinstance(x, bool)
    return isinstance(v, dict) and number(v.get("lr")) and all(
        isinstance(v.get(k), dict) and all(number(v[k].get(f)) for f in ("diff", "stderr"))
        and isinstance(v[k].get("n"), int) for k in ("auc", "final"))


def stored_figures() -> dict:
    """The stored runs as the Deep traces page and ``rlcore export`` show them:
    ``{"deep_curves": (fig6.7's data, every game and step size, where it comes from),
    "deep_curves_best": (the data, each game at its best step size, where from)}``; the
    best-step-size curves come from fig6.8's full run (four games) when there is one, else from
    fig6.7's (:func:`load_stored`: the user's run first).  Missing runs are left out; a damaged
    file raises :class:`InputError`."""
    fig6_7 = load_stored()
    best = load_stored(STORED_FIG6_8) or fig6_7
    out = {}
    if fig6_7 is not None:
        out["deep_curves"] = (fig6_7.data, curves_figure(fig6_7.data), fig6_7.source)
    if best is not None:
        out["deep_curves_best"] = (best.data, curves_figure(best.data, best_only=True), best.source)
    return out


def _band(fig, x, mean, err, name, color, row, col, show):
    mean, err = np.asarray(mean, float), np.asarray(err, float)
    ok = np.isfinite(mean)
    x, mean, err = np.asarray(x)[ok], mean[ok], np.nan_to_num(err[ok])
    fig.add_trace(go.Scatter(x=np.concatenate([x, x[::-1]]), y=np.concatenate([mean + err, (mean - err)[::-1]]),
                             fill="toself", fillcolor=color, opacity=0.2, line=dict(width=0), hoverinfo="skip",
                             showlegend=False), row=row, col=col)
    fig.add_trace(go.Scatter(x=x, y=mean, name=name, line=dict(color=color), legendgroup=name, showlegend=show),
                  row=row, col=col)


def curves_figure(data: dict, best_only: bool = False):
    """One panel per game and step size (or per game at its best step size): mean +- s.e."""
    games = list(data["games"])
    lrs = data["lrs"]
    panels = [(g, data["games"][g]["best_lr"]) for g in games] if best_only else [(g, lr) for g in games for lr in lrs]
    cols = len(panels) if best_only else len(lrs)
    rows = 1 if best_only else len(games)
    fig = make_subplots(rows=rows, cols=cols, subplot_titles=[f"{g.replace('_', ' ')}, lr = {lr:g}" for g, lr in panels])
    for i, (game, lr) in enumerate(panels):
        row, col = (1, i + 1) if best_only else (i // len(lrs) + 1, i % len(lrs) + 1)
        entry = data["games"][game]
        k = lrs.index(lr)
        for label, color in COLORS.items():
            a = entry["algos"][label]
            _band(fig, entry["frames"], np.asarray(a["mean"], float)[k], np.asarray(a["stderr"], float)[k],
                  label, color, row, col, i == 0)
        fig.update_xaxes(title_text="frames", row=row, col=col)
        if col == 1:          # beside the other panels' axes, a title would run into their curves
            fig.update_yaxes(title_text="return per episode", row=row, col=col)
    fig.update_layout(height=320 * rows, margin=dict(t=40, b=40))
    return fig


def _verdict_text(game: str, v: dict) -> str:
    a, f = v["auc"], v["final"]
    return (f"{game} lr={v['lr']:g}: QET - Q mean return {a['diff']:+.2f} +- {a['stderr']:.2f}, "
            f"final {f['diff']:+.2f} +- {f['stderr']:.2f} (n={a['n']})")


def summary(data: dict) -> str:
    parts = [_verdict_text(game, v) for game, entry in data["games"].items() for v in entry["verdict"]]
    text = "; ".join(parts)
    if "heldout" in data:
        held = data["heldout"]
        text += (f". Held out, seeds {held['seeds'][0]}-{held['seeds'][-1]} at the chosen step sizes: "
                 + "; ".join(_verdict_text(game, v) for game, v in held["games"].items()))
    return text


register_study(Study(
    "fig6.7", "Deep Q(lambda) vs QET(lambda) on MinAtar, several step sizes",
    "Expected traces on the head of a deep network speed up online Q(lambda) for various step sizes (Fig 6.7).",
    lambda quick=False, seed=0: _run(quick, seed), curves_figure, summary))

register_study(Study(
    "fig6.8", "Deep Q(lambda) vs QET(lambda) on MinAtar at the best step size per game",
    "At the step size with the best final QET(lambda) score, QET(lambda) learns faster or more stably (Fig 6.8).",
    lambda quick=False, seed=0: _run(quick, seed, FIG6_8_GAMES, STORED_FIG6_8, full=FIG6_8_FULL, study_id="fig6.8",
                                     heldout=True),
    lambda d: curves_figure(d, best_only=True),
    summary))
