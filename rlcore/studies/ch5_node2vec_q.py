"""Fig 5.1 (thesis §5.1): node2vec's value-approximation error against the in-out parameter q.

Environments of §5.1 (:func:`rlcore.studies._common.section51_env`): the four-room,
the 64-node low-stretch tree and the 80-node torus, reward +1 at the rewarding node,
gamma 0.9, values ``V`` of the uniform random policy.  For each ``q`` and each run,
node2vec on the ground-truth graph with ``p = 1``, walk length 10, window 3,
``d = |S| / 2`` (the method's defaults for walks per node, epochs and negative
samples), then least squares (eq. 5.2) against ``V``.  The thesis averages 10 runs;
each run has its own seed (walks and skip-gram initialisation).

Two choices decide the four-room's trend, and the study runs each (:data:`READINGS`):
the skip-gram epochs (the thesis does not say; the method's default 10, the node2vec
reference code's 1) and the four-room's ``d`` (``|S|/2`` = 52 of our 104 free cells,
or 84 = 169/2, the thesis counting the walls as cells).  Tree and torus have ``d``
= ``|S|/2`` under both, so only the epochs vary there.

The claim "MSE falls as q grows" is measured per environment by the Spearman
correlation between ``q`` and the mean MSE, and by a Welch t statistic of the MSE at
the largest ``q`` against the smallest.  PVFs of the same dimension on the same graph
are reported for reference.  ``overrides`` changes other node2vec hyperparameters for a
sensitivity check (the notes report ``{"epochs": 1}``, the node2vec reference code's
single pass, next to the method's default of 10).
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..approximation import least_squares_fit
from ..representations import REGISTRY, FeatureSpec, compute_features
from ..plots import PALETTE, curves
from ..solvers import random_policy_values
from ..sweep import run_sweep
from . import Study, register_study
from ._common import SECTION51_NODE2VEC, one_blas_thread, run_seeds, section51_env, spread

go = lazy.module("plotly.graph_objects")
make_subplots = lazy.function("plotly.subplots", "make_subplots")
spearmanr = lazy.function("scipy.stats", "spearmanr")
ttest_ind = lazy.function("scipy.stats", "ttest_ind")

ENVS = ("four-room", "tree", "torus")
Q_VALUES = (0.25, 0.5, 1.0, 2.0, 4.0)
QUICK_Q_VALUES = (0.25, 1.0, 4.0)
#: The thesis's four-room has 13 x 13 = 169 cells with the walls; d = 169 // 2.
THESIS_FOUR_ROOM_DIM = 84
#: Readings of the unstated settings: label -> (node2vec overrides, four-room d or None for |S|/2).
READINGS = {
    "10 epochs, d = |S|/2": ({}, None),
    "1 epoch, d = |S|/2": ({"epochs": 1}, None),
    "10 epochs, four-room d = 84": ({}, THESIS_FOUR_ROOM_DIM),
    "1 epoch, four-room d = 84": ({"epochs": 1}, THESIS_FOUR_ROOM_DIM),
}


def node2vec_mse(env: str, q: float, seed: int, overrides: dict | None = None, dim: int | None = None) -> float:
    """MSE (eq. 5.2) of the random-policy values on one node2vec embedding of §5.1 (``d = |S|/2``
    unless ``dim`` is given)."""
    mdp = section51_env(env)
    params = dict(SECTION51_NODE2VEC, q=q, **(overrides or {}))
    F = compute_features(mdp, FeatureSpec.of("node2vec", dim or mdp.n_states // 2, seed, **params))
    return least_squares_fit(F, random_policy_values(mdp)).mse


def _env_stats(env: str, dim: int, q_values: tuple, per_q: list) -> dict:
    mdp = section51_env(env)
    V = random_policy_values(mdp)
    means = [float(np.mean(m)) for m in per_q]
    pvf = compute_features(mdp, FeatureSpec.of("pvf", dim))
    t = ttest_ind(per_q[-1], per_q[0], equal_var=False) if len(per_q[0]) > 1 else None
    return {
            "n_states": mdp.n_states, "dim": dim,
            "mse": per_q, "mean": means, "std": [float(np.std(m)) for m in per_q],
            "spread": [spread(m) for m in per_q],
            "spearman_q_vs_mean_mse": float(spearmanr(q_values, means).statistic),
            "ratio_largest_to_smallest_q": means[-1] / means[0],
            "welch_t_largest_vs_smallest_q": None if t is None else float(t.statistic),
            "welch_p_largest_vs_smallest_q": None if t is None else float(t.pvalue),
            "pvf_mse_same_dim": least_squares_fit(pvf, V).mse,
            "value_variance": float(np.var(V)),
        }


def run_q_sweep(quick: bool = False, seed: int = 0, n_runs: int | None = None,
                q_values: tuple | None = None, n_jobs: int = 1, overrides: dict | None = None,
                readings: dict | None = None) -> dict:
    """``overrides``: other node2vec hyperparameters (e.g. ``{"epochs": 1}``), by registry name,
    for the main result (``envs``); ``readings`` (default :data:`READINGS`, the one-epoch ones
    when ``quick``; ``{}`` for none) are run on the same seeds and reported under ``readings``."""
    n_runs = n_runs or (2 if quick else 10)
    q_values = tuple(q_values or (QUICK_Q_VALUES if quick else Q_VALUES))
    seeds = run_seeds(seed, n_runs)
    if readings is None:     # quick runs: the cheap one-epoch readings only
        readings = {k: v for k, v in READINGS.items() if not quick or v[0].get("epochs") == 1}
    half = {env: section51_env(env).n_states // 2 for env in ENVS}

    def setting(extra: dict, four_room_dim: int | None, env: str) -> tuple:
        """(env, d, overrides) of one environment under one reading; shared runs are run once."""
        dim = four_room_dim if env == "four-room" and four_room_dim else half[env]
        return env, dim, tuple(sorted(extra.items()))

    wanted = {"main": (overrides or {}, None), **readings}
    settings = list(dict.fromkeys(setting(*wanted[label], env) for label in wanted for env in ENVS))
    configs = [dict(env=env, q=q, seed=sd, overrides=dict(extra), dim=dim)
               for env, dim, extra in settings for q in q_values for sd in seeds]
    results = np.array(run_sweep(node2vec_mse, configs, n_jobs=n_jobs)).reshape(len(settings), len(q_values), n_runs)
    stats = {key: _env_stats(key[0], key[1], q_values, results[i].tolist()) for i, key in enumerate(settings)}
    out = {env: stats[setting(*wanted["main"], env)] for env in ENVS}
    by_reading = {label: {"overrides": extra, "four_room_dim": four_room_dim or half["four-room"],
                          "envs": {env: stats[setting(extra, four_room_dim, env)] for env in ENVS}}
                  for label, (extra, four_room_dim) in readings.items()}
    return {"q_values": list(q_values), "envs": out, "readings": by_reading,
            "settings": dict(SECTION51_NODE2VEC, q="varied", dim="|S|/2", n_runs=n_runs, seed=seed,
                             values="random policy, gamma 0.9, reward +1",
                             node2vec={k: v for k, v in REGISTRY["node2vec"].defaults().items()
                                       if k not in SECTION51_NODE2VEC and k != "q"} | (overrides or {}))}


def q_sweep_figure(data: dict) -> go.Figure:
    fig = make_subplots(rows=1, cols=len(data["envs"]), subplot_titles=[
        f"{env} (|S| = {d['n_states']}, d = {d['dim']})" for env, d in data["envs"].items()])
    for k, (env, d) in enumerate(data["envs"].items(), start=1):
        series = {"node2vec": d["mean"], "PVFs, same d": [d["pvf_mse_same_dim"]] * len(data["q_values"])}
        for trace in curves(data["q_values"], series, "", "q", "MSE", errors={"node2vec": d["std"]},
                            palette=PALETTE).data:
            trace.update(showlegend=k == 1, legendgroup=trace.name)
            fig.add_trace(trace, row=1, col=k)
        fig.update_xaxes(type="log", title_text="q", row=1, col=k)
    fig.update_traces(mode="lines", line_dash="dash", selector=dict(name="PVFs, same d"))
    styles = ("dot", "dashdot", "longdash", "longdashdot")
    for r, (label, reading) in enumerate(data.get("readings", {}).items()):
        for k, (env, d) in enumerate(reading["envs"].items(), start=1):
            fig.add_trace(go.Scatter(x=data["q_values"], y=d["mean"], name=f"node2vec, {label}", mode="lines+markers",
                                     line=dict(dash=styles[r % len(styles)], color="#555555"), legendgroup=label,
                                     showlegend=k == 1), row=1, col=k)
    fig.update_yaxes(title_text="MSE (eq. 5.2)", row=1, col=1)
    fig.update_layout(title=f"Fig 5.1: node2vec MSE vs q (p = 1, walk length 10, window 3; "
                            f"{data['settings']['n_runs']} runs)", height=420)
    return fig


def q_sweep_summary(data: dict) -> str:
    main = "; ".join(
        f"{env}: MSE {d['mean'][0]:.2e} (q={data['q_values'][0]}) -> {d['mean'][-1]:.2e} "
        f"(q={data['q_values'][-1]}), Spearman {d['spearman_q_vs_mean_mse']:+.2f}"
        for env, d in data["envs"].items())
    readings = "; ".join(
        f"{label}: four-room (d = {r['envs']['four-room']['dim']}) {r['envs']['four-room']['mean'][0]:.2e} -> "
        f"{r['envs']['four-room']['mean'][-1]:.2e}, Welch p {_p(r['envs']['four-room'])}; tree ratio "
        f"{r['envs']['tree']['ratio_largest_to_smallest_q']:.2f}, torus {r['envs']['torus']['ratio_largest_to_smallest_q']:.2f}"
        for label, r in data.get("readings", {}).items())
    return main + (f" | readings: {readings}" if readings else "")


def _p(stats: dict) -> str:
    p = stats["welch_p_largest_vs_smallest_q"]
    return "n/a" if p is None else f"{p:.2g}"


register_study(Study(
    id="fig5.1", title="node2vec MSE vs the in-out parameter q (four-room, tree, torus)",
    claim="A BFS-like walk (large q) approximates values better: the MSE falls as q grows, clearly on the "
          "four-room, hardly on the tree and the torus (no significant change from q = 0.5 to q = 4).",
    run=one_blas_thread(run_q_sweep), figure=q_sweep_figure, summary=q_sweep_summary,
))
