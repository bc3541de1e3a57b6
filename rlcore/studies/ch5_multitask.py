"""Fig 5.6, 5.7, 5.8 (thesis §5.4): state2vec + LSPI on the four-room tasks of Fig 5.4.

Setting (:mod:`rlcore.control.multitask`): the ``four-room`` layout (13 x 13 = 169 cells,
104 accessible, 4 doorways) and the task set :data:`~rlcore.control.multitask.FOUR_ROOM_TASKS`
(designed from §5.4's text: the figure is not in it), goals +100 and terminal, danger
cells -10, gamma 0.9.  One run: the representation is learned once from ``n_walks``
random-policy walks of 100 steps on the goal-free exploration MDP (state2vec with
gamma 0.8, the registry's defaults otherwise), then, per task, LSPI on 50 episodes of
at most 200 steps of the random policy ending at the goal; the figure is the exact
expected cumulative reward over at most 100 steps from a uniformly random start.
Mean ± sd over 10 runs (as the thesis' captions) and the s.e.

Pairing: run ``k`` uses one seed for every method, ``d`` and number of walks, so the
per-task LSPI samples are the same for all of them, and state2vec and node2vec learn
from the same exploratory walks (node2vec from the graph they trace, with its own
``p = 1``, ``q = 4`` walks on it).

* Fig 5.6: reward vs the number of exploratory walks for state2vec (``d = 100``, the
  dimension at which §5.4 reports the maximum reward), every task.
* Fig 5.7: reward vs ``d`` (up to 100), every task (the caption names task (a), the
  text "all tasks").
* Fig 5.8: state2vec vs node2vec on task (a) vs ``d``, with the paired difference.
  node2vec's state features get one block of ``d`` weights per action (``4 d``
  weights), state2vec's state-action embeddings ``d``: the reading
  ``"node2vec, d / 4 per action"`` gives node2vec the same number of weights.

Readings (named parameters of :func:`multitask_returns`): LSPI's ``epsilon`` (0.01 or
the thesis group's 0.1) and ``max_iterations`` (20 or 100), run both ways in Fig 5.7 on
the same representation and samples of each run.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..control.multitask import FOUR_ROOM_TASKS, four_room, run_tasks, section54_config
from ..plots import PALETTE
from ..sweep import grid, run_sweep
from . import Study, register_study
from ._common import RECORDED_NODE2VEC_ENGINE, one_blas_thread, run_seeds

go = lazy.module("plotly.graph_objects")
make_subplots = lazy.function("plotly.subplots", "make_subplots")

TASKS = tuple(t.name for t in FOUR_ROOM_TASKS)
N_RUNS, QUICK_RUNS = 10, 2
WALKS = (10, 25, 50, 100, 200, 300)
QUICK_WALKS = (10, 50)
DIMS = (10, 25, 50, 75, 100)
QUICK_DIMS = (10, 25)
COMPARE_DIMS = (25, 50, 100)
#: "Maximum reward" in the verdicts: the mean within this of the optimal policy's return.
GOOD_GAP = 5.0
QUICK_EPOCHS = {"state2vec": {"epochs": 1}, "node2vec": {"epochs": 1}}
LSPI_READINGS = {"default (eps 0.01, cap 20)": {}, "eps 0.1": {"epsilon": 0.1}, "cap 100": {"max_iterations": 100}}


def multitask_returns(method: str, dim: int, seed: int, n_walks: int = 300, params: dict | None = None,
                      tasks: tuple = TASKS, epsilon: float = 0.01, max_iterations: int = 20,
                      lspi_readings: dict | None = None) -> dict:
    """One run: the representation from ``n_walks`` exploratory walks, LSPI per task;
    ``{task: {"return", "optimal", "iterations", "converged"}}``.

    With ``lspi_readings`` (``{name: {"epsilon": ..., "max_iterations": ...}}``) every
    reading reuses the one representation and the same per-task samples:
    ``{name: {task: ...}}``.
    """
    maze, all_tasks = four_room()
    chosen = tuple(t for t in all_tasks if t.name in tasks)
    graph = {"graph": "estimated"} if method == "node2vec" else {}
    if method == "node2vec":   # fig5.8 as recorded: node2vec's own walks on the traced graph (§5.4 says no more)
        params = {**RECORDED_NODE2VEC_ENGINE, "corpus": "graph", **(params or {})}
    readings = lspi_readings or {"": {"epsilon": epsilon, "max_iterations": max_iterations}}
    out, features = {}, None
    for name, reading in readings.items():
        config = section54_config(method, dim, params, **{"epsilon": epsilon, "max_iterations": max_iterations,
                                                          **reading, **graph})
        result = run_tasks(maze, chosen, config, np.random.default_rng(seed), n_walks=n_walks, features=features)
        features = result.features
        out[name] = {o.task.name: {"return": o.average_return, "optimal": o.optimal_return,
                                   "iterations": o.result.iterations, "converged": o.result.converged}
                     for o in result.outcomes}
    return out if lspi_readings else out[""]


def _stats(values) -> dict:
    v = np.asarray(values, dtype=float)
    sd = float(v.std(ddof=1)) if v.size > 1 else 0.0
    return {"mean": float(v.mean()), "sd": sd, "se": sd / np.sqrt(v.size), "n": int(v.size)}


def _curve(runs_at: list[list[dict]], task: str) -> list[dict]:
    """Per x value: the task's return stats, the optimal return and how often LSPI hit its cap."""
    return [dict(_stats([r[task]["return"] for r in runs]), optimal=runs[0][task]["optimal"],
                 capped=float(np.mean([not r[task]["converged"] for r in runs]))) for runs in runs_at]


def _sweep(xs_name: str, xs, base: dict, seeds: list[int], n_jobs: int) -> list[list[dict]]:
    configs = grid(**{xs_name: xs}, seed=seeds)
    results = run_sweep(multitask_returns, [dict(base, **c) for c in configs], n_jobs=n_jobs)
    return [[r for c, r in zip(configs, results) if c[xs_name] == x] for x in xs]


def _first_good(xs, curve) -> int | None:
    good = None
    for x, point in reversed(list(zip(xs, curve))):
        if point["optimal"] - point["mean"] > GOOD_GAP:
            break
        good = x
    return good


def _quick_params(method: str, quick: bool) -> dict:
    return dict(QUICK_EPOCHS[method]) if quick else {}


def run_fig56(quick: bool = False, seed: int = 0, n_runs: int | None = None, n_jobs: int | None = None) -> dict:
    n_runs = n_runs or (QUICK_RUNS if quick else N_RUNS)
    n_jobs = n_jobs or (1 if quick else -1)   # quick: no worker start-up
    walks = list(QUICK_WALKS if quick else WALKS)
    seeds = run_seeds(seed, n_runs)
    dim = 25 if quick else 100
    runs = _sweep("n_walks", walks, dict(method="state2vec", dim=dim, params=_quick_params("state2vec", quick)),
                  seeds, n_jobs)
    curves = {t: _curve(runs, t) for t in TASKS}
    return {"walks": walks, "dim": dim, "curves": curves, "seeds": seeds,
            "max_reward_from": {t: _first_good(walks, c) for t, c in curves.items()},
            "settings": {"n_runs": n_runs, "seed": seed, "walk_length": 100, "state2vec_discount": 0.8,
                         "lspi_samples": "50 episodes <= 200 steps", "horizon": 100, "good_gap": GOOD_GAP}}


def run_fig57(quick: bool = False, seed: int = 0, n_runs: int | None = None, n_jobs: int | None = None) -> dict:
    n_runs = n_runs or (QUICK_RUNS if quick else N_RUNS)
    n_jobs = n_jobs or (1 if quick else -1)   # quick: no worker start-up
    dims = list(QUICK_DIMS if quick else DIMS)
    seeds = run_seeds(seed, n_runs)
    chosen = dict(list(LSPI_READINGS.items())[:1] if quick else LSPI_READINGS)
    runs = _sweep("dim", dims, dict(method="state2vec", params=_quick_params("state2vec", quick),
                                    lspi_readings=chosen), seeds, n_jobs)
    readings = {}
    for name, reading in chosen.items():
        at = [[r[name] for r in runs_at] for runs_at in runs]
        curves = {t: _curve(at, t) for t in TASKS}
        readings[name] = {"reading": reading, "curves": curves,
                          "max_reward_from": {t: _first_good(dims, c) for t, c in curves.items()}}
    return {"dims": dims, "readings": readings, "seeds": seeds,
            "settings": {"n_runs": n_runs, "seed": seed, "n_walks": 300, "walk_length": 100,
                         "state2vec_discount": 0.8, "horizon": 100, "good_gap": GOOD_GAP}}


def run_fig58(quick: bool = False, seed: int = 0, n_runs: int | None = None, n_jobs: int | None = None) -> dict:
    n_runs = n_runs or (QUICK_RUNS if quick else N_RUNS)
    n_jobs = n_jobs or (1 if quick else -1)   # quick: no worker start-up
    dims = list(QUICK_DIMS if quick else COMPARE_DIMS)
    seeds = run_seeds(seed, n_runs)
    arms = {"state2vec": ("state2vec", dims), "node2vec": ("node2vec", dims),
            "node2vec, d / 4 per action": ("node2vec", [max(1, d // 4) for d in dims])}
    configs = [dict(method=m, dim=d, seed=s, params=_quick_params(m, quick), tasks=("a",), arm=arm, x=x)
               for arm, (m, ds) in arms.items() for x, d in zip(dims, ds) for s in seeds]
    results = run_sweep(multitask_returns, [{k: v for k, v in c.items() if k not in ("arm", "x")} for c in configs],
                        n_jobs=n_jobs)
    by = {(c["arm"], c["x"], c["seed"]): r["a"] for c, r in zip(configs, results)}
    curves = {arm: [dict(_stats([by[arm, x, s]["return"] for s in seeds]), optimal=by[arm, x, seeds[0]]["optimal"],
                         capped=float(np.mean([not by[arm, x, s]["converged"] for s in seeds]))) for x in dims]
              for arm in arms}
    paired = {arm: [_stats([by["state2vec", x, s]["return"] - by[arm, x, s]["return"] for s in seeds]) for x in dims]
              for arm in arms if arm != "state2vec"}
    return {"dims": dims, "curves": curves, "paired_difference": paired, "seeds": seeds,
            "weights": {"state2vec": dims, "node2vec": [4 * d for d in dims],
                        "node2vec, d / 4 per action": [4 * max(1, d // 4) for d in dims]},
            "settings": {"n_runs": n_runs, "seed": seed, "task": "a", "n_walks": 300, "node2vec_graph": "estimated",
                         "node2vec": {"p": 1.0, "q": 4.0}, "horizon": 100}}


# ----------------------------------------------------------------------------- figures

def _line(fig, x, curve, name, colour, row=1, col=1, show=True, dash=None):
    fig.add_trace(go.Scatter(x=list(x), y=[p["mean"] for p in curve], name=name, legendgroup=name, showlegend=show,
                             mode="lines+markers", line=dict(color=colour, dash=dash),
                             error_y=dict(type="data", array=[p["sd"] for p in curve])), row=row, col=col)


def _optimal(fig, x, curve, row, col, show):
    fig.add_trace(go.Scatter(x=list(x), y=[p["optimal"] for p in curve], name="optimal policy", legendgroup="opt",
                             showlegend=show, mode="lines", line=dict(color="black", dash="dot")), row=row, col=col)


def _task_panels(x, curves_by_name: dict, xlabel: str, title: str) -> go.Figure:
    fig = make_subplots(rows=1, cols=len(TASKS), shared_yaxes=True, subplot_titles=[
        f"task ({t.name}): goal {t.goals[0]}, {len(t.dangers)} danger" for t in FOUR_ROOM_TASKS])
    for j, task in enumerate(TASKS, start=1):
        for k, (name, curves) in enumerate(curves_by_name.items()):
            _line(fig, x, curves[task], name, PALETTE[k % len(PALETTE)], 1, j, show=j == 1, dash=None if k == 0 else "dash")
        _optimal(fig, x, next(iter(curves_by_name.values()))[task], 1, j, show=j == 1)
        fig.update_xaxes(title_text=xlabel, row=1, col=j)
    fig.update_yaxes(title_text="average cumulative reward (exact)", row=1, col=1)
    fig.update_layout(title=title, height=420)
    return fig


def fig56_figure(data: dict) -> go.Figure:
    return _task_panels(data["walks"], {"state2vec": data["curves"]}, "exploratory walks (length 100)",
                        f"Fig 5.6: state2vec (d = {data['dim']}) + LSPI vs exploration data "
                        f"(mean ± sd, {data['settings']['n_runs']} runs)")


def fig57_figure(data: dict) -> go.Figure:
    return _task_panels(data["dims"], {name: r["curves"] for name, r in data["readings"].items()}, "dimension d",
                        f"Fig 5.7: state2vec + LSPI vs d, LSPI readings (mean ± sd, {data['settings']['n_runs']} runs)")


def fig58_figure(data: dict) -> go.Figure:
    fig = make_subplots(rows=1, cols=2, subplot_titles=["task (a): average cumulative reward",
                                                        "paired difference state2vec - node2vec"])
    for k, (arm, curve) in enumerate(data["curves"].items()):
        _line(fig, data["dims"], curve, arm, PALETTE[k % len(PALETTE)], 1, 1)
    _optimal(fig, data["dims"], data["curves"]["state2vec"], 1, 1, True)
    for k, (arm, diff) in enumerate(data["paired_difference"].items(), start=1):
        fig.add_trace(go.Scatter(x=data["dims"], y=[p["mean"] for p in diff], name=f"vs {arm} (± s.e.)",
                                 mode="lines+markers", line=dict(color=PALETTE[k % len(PALETTE)]),
                                 error_y=dict(type="data", array=[p["se"] for p in diff])), row=1, col=2)
    fig.update_xaxes(title_text="dimension d")
    fig.update_layout(title=f"Fig 5.8: state2vec vs node2vec on task (a) ({data['settings']['n_runs']} runs)",
                      height=420)
    return fig


def fig56_summary(data: dict) -> str:
    return ", ".join(f"task {t}: max reward from {g if g is not None else 'never'} walks"
                     for t, g in data["max_reward_from"].items())


def fig57_summary(data: dict) -> str:
    return "; ".join(f"{name}: at d = {data['dims'][-1]} " + ", ".join(
        f"{t} {r['curves'][t][-1]['mean']:.1f}/{r['curves'][t][-1]['optimal']:.1f}" for t in TASKS)
        for name, r in data["readings"].items())


def fig58_summary(data: dict) -> str:
    return "; ".join(f"state2vec - {arm}: " + ", ".join(f"d={d} {p['mean']:+.1f}±{p['se']:.1f}"
                                                        for d, p in zip(data["dims"], diff))
                     for arm, diff in data["paired_difference"].items())


register_study(Study(
    id="fig5.6", title="state2vec + LSPI on the four-room tasks: reward vs exploratory episodes",
    claim="Optimal policies on every task are learned with state2vec trained on only 50 exploratory episodes.",
    run=one_blas_thread(run_fig56), figure=fig56_figure, summary=fig56_summary,
))
register_study(Study(
    id="fig5.7", title="state2vec + LSPI on the four-room tasks: reward vs d",
    claim="With pre-computed state2vec features of dimension 100, LSPI reaches the maximum reward on all tasks.",
    run=one_blas_thread(run_fig57), figure=fig57_figure, summary=fig57_summary,
))
register_study(Study(
    id="fig5.8", title="state2vec vs node2vec features for LSPI on four-room task (a)",
    claim="state2vec gives a higher average cumulative reward than node2vec.",
    run=one_blas_thread(run_fig58), figure=fig58_figure, summary=fig58_summary,
))
