"""Fig 4.8 and 4.10 (thesis §4.3.1-4.3.2): GRPI's steps to the goal against the dimension d.

Setting (§4.3.1): the 10x10 ``two-room`` (57 accessible cells) and ``obstacle-room`` (64
accessible cells, 14 of them entered w.p. 0.2); GRPI (:func:`rlcore.control.grpi`) with
``D`` = 100 episodes of at most 100 steps ending at the goal (Alg. 1), the random policy
(node2vec's eq.-4.5 walk for node2vec, ``p = 1``, ``q = 4``), the graph estimated from
``D``, PVFs on its normalised Laplacian (Alg. 1), node2vec trained on ``D``'s own
trajectories (§4.3.1 step 2), LSPI (eps 0.01, at most 20 iterations, from the uniform
random policy) on block features ``e_a (x) phi(s)``.
The figure is the average over the accessible cells of the steps to the goal of the
greedy policy, at most 100: the exact expectation (:func:`expected_steps`) as the main
curve, one sampled rollout per cell (§4.3.1 step 4) beside it, and the optimal policy's
exact figure and one-hot features' (tabular LSPI on the same ``D``) as reference lines.

Runs and pairing: run ``k`` of every method and ``d`` uses the same seed, so the methods
that sample with the random policy see the same ``D`` (``grpi`` spawns the collection's
Generator from the seed alone); node2vec collects its own ``D`` with its biased walk, as
§4.3.1 says.  A ``d`` larger than the number of states is not defined (PVFs, one-hot,
random give at most ``|S|``; for embeddings of ``D`` the features of the states LSPI
sees span at most ``|S|`` directions): such points are reported as undefined, not
clipped.  On the two-room that is ``d = 60, 70``; on the obstacle-room ``d = 70``.

**Readings** (named parameters of :func:`grpi_steps`, :func:`run_readings` runs them; the
defaults are Alg. 1's text, :data:`TODAYS_READING` the defaults before it):

* ``laplacian``: ``"normalized"`` (Alg. 1 in §4.2 writes the normalised Laplacian) or
  ``"combinatorial"``;
* ``on_goal``: ``"stop"`` (Alg. 1: "terminating earlier if it results in an absorbing goal
  state") or ``"reset"`` (§4.3.1: "is randomly reset to an accessible interior state");
* ``corpus`` (node2vec only): ``"samples"`` (§4.3.1: "we reuse the samples set to derive
  the node neighbourhoods") or ``"graph"`` (fresh eq.-4.5 walks on the estimated graph);
* ``ties`` (PVFs only): ``"keep"`` the solver's eigenvectors at a tie ``lambda_d =
  lambda_(d+1)``, or take the whole tied ``"eigenspace"``; every run records whether it
  had a tie, and the summaries count them;
* ``lspi_start``: ``"uniform"`` (the random policy) or ``"zero"`` (weights 0);
* ``graph``: ``"estimated"`` from ``D`` (Alg. 1) or the ``"true"`` transition graph;
* ``sampling``: ``"auto"`` (node2vec's biased walk for node2vec) or ``"random"``;
* ``epsilon`` and ``max_iterations`` of LSPI (0.01 / 20 by default; the LSTDQ code of
  the thesis group, LASP-UCL/Graph-RL, preconditions with 0.1);
* ``graph_nodes`` (PVFs only): ``"accessible"`` (the graph's nodes are the accessible
  cells) or ``"all cells"``: the graph over all 100 cells of the 10x10 grid with the
  walls as isolated nodes, as in the thesis group's code (``pygsp.graphs.Grid2d`` on
  ``height x width`` with the wall rows and columns of ``W`` zeroed).  Its Laplacian has
  eigenvalue 0 once per wall plus once per connected component, so the first ``walls +
  1`` PVFs carry at most the constant on the accessible cells: this reading is the only
  one under which ``d = 70`` PVFs exist on a 57-cell maze.

Every run records how LSPI ended (converged, a cycle of policies, the cap); the summaries
give the share of runs at the cap and the share of those that cycled.

Fig 4.10 (:func:`run_pq`): node2vec with several ``(p, q)`` on the two-room, the same
runs; both collection readings (the method's own biased walk, or the random policy's
``D`` shared by all ``(p, q)``), under the text's readings and today's, paired.  With
node2vec trained on the samples (the text's ``corpus``), ``p`` and ``q`` act only through
the biased collection: on the random policy's ``D`` every pair is the same run, done once.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..control import GRPIConfig, accessible_states, collect, expected_steps, grpi, optimal_actions, rollout_steps
from ..control.features import block_features
from ..control.grpi import TODAYS_READINGS
from ..errors import InputError
from ..graphs import estimated_graph, ground_truth_graph, laplacian
from ..plots import PALETTE
from ..representations.pvf import fix_signs
from ..sweep import grid, run_sweep
from . import Study, register_study
from ._common import RECORDED_NODE2VEC_ENGINE, cached_env, one_blas_thread, run_seeds

go = lazy.module("plotly.graph_objects")
sp = lazy.module("scipy.sparse")
make_subplots = lazy.function("plotly.subplots", "make_subplots")

ENVS = ("two-room", "obstacle-room")
METHODS = ("pvf", "node2vec", "struc2vec", "vgae", "graphwave", "random")
DIMS = (10, 20, 30, 40, 50, 60, 70)
QUICK_DIMS = (10, 30)
N_RUNS, QUICK_RUNS = 20, 2
#: Fig 4.10's (p, q): the thesis' best (1, 4), node2vec's unbiased (1, 1) and BFS/DFS-leaning pairs.
PQ_PAIRS = ((1.0, 4.0), (1.0, 1.0), (4.0, 1.0), (1.0, 0.25), (0.25, 4.0))
QUICK_PQ = ((1.0, 4.0), (1.0, 0.25))
PQ_DIMS = (10, 20, 30, 40, 50)
#: ``quick``: struc2vec with 2 walks per state instead of 10 (its skip-gram dominates a run).
QUICK_PARAMS = {"struc2vec": {"num_walks": 2}}
#: The reference row's method (at ``d = |S|``: tabular LSPI on the same ``D``).
ONEHOT = "onehot"


def _evaluation_rng(seed: int) -> np.random.Generator:
    """The rollouts' Generator: independent of the run's (collection, embedding) stream."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(7,)))


def all_cells_pvf(mdp, data, dim: int, normalized: bool) -> np.ndarray:
    """PVFs of the graph over every cell of the grid (walls as isolated nodes), restricted
    to the accessible cells: the ``"all cells"`` reading (module docstring)."""
    h, w = mdp.grid_shape
    cell = mdp.coords[:, 0] * w + mdp.coords[:, 1]
    W = estimated_graph(mdp.n_states, data) if data is not None else ground_truth_graph(mdp)
    W = W.tocoo()
    full = np.zeros((h * w, h * w))
    full[cell[W.row], cell[W.col]] = W.data
    L = laplacian(sp.csr_matrix(full), normalized).toarray()
    return fix_signs(np.linalg.eigh(L)[1][:, :dim])[cell]


def grpi_steps(env: str, method: str, dim: int, seed: int, params: dict | None = None,
               laplacian: str = "normalized", graph: str = "estimated", sampling: str = "auto",
               epsilon: float = 0.01, max_iterations: int = 20, graph_nodes: str = "accessible",
               on_goal: str = "stop", corpus: str = "samples", ties: str = "keep",
               lspi_start: str = "uniform") -> dict:
    """One GRPI run (module docstring): exact and sampled average steps to the goal, how LSPI
    ended and whether the PVFs had a tie at the cut.

    Returns ``{"defined": False, "reason": ...}`` where ``d`` cannot be had.
    """
    mdp = cached_env(env)
    params = dict(params or {})
    if method == "pvf":
        params["laplacian"] = laplacian
    if method == "node2vec":
        params = {**RECORDED_NODE2VEC_ENGINE, "corpus": corpus, **params}
    if graph_nodes == "all cells" and method != "pvf":
        raise InputError("graph_nodes = 'all cells' is a reading of the PVFs only.")
    top = mdp.grid_shape[0] * mdp.grid_shape[1] if graph_nodes == "all cells" else mdp.n_states
    if dim > top:
        return {"defined": False, "reason": f"d = {dim} > {top} states"}
    config = GRPIConfig.of(method, dim, params, graph=graph, sampling=sampling, epsilon=epsilon,
                           max_iterations=max_iterations, on_goal=on_goal, lspi_start=lspi_start,
                           ties=ties if method == "pvf" else "keep")
    features = None
    if graph_nodes == "all cells":
        p, q = config.walk_bias
        data = collect(mdp, config.num_walks, config.walk_length, np.random.default_rng(seed).spawn(3)[0],
                       config.walk_sampling, config.on_goal, p, q)       # grpi's D for this seed
        phi = all_cells_pvf(mdp, data if graph == "estimated" else None, dim, laplacian == "normalized")
        features = block_features(phi, mdp.n_actions)
    try:
        result = grpi(mdp, config, np.random.default_rng(seed), features=features)
    except InputError as err:
        return {"defined": False, "reason": str(err)}
    starts = accessible_states(mdp)
    exact = float(expected_steps(mdp, result.policy)[starts].mean())
    sampled = rollout_steps(mdp, result.policy, _evaluation_rng(seed))
    return {"defined": True, "exact": exact, "sampled": float(sampled.mean()),
            "success": float((sampled < 100).mean()), "iterations": result.iterations,
            "converged": result.converged, "ending": result.ending, "cycle_length": result.cycle_length,
            "tie": result.tie is not None, "reward_samples": result.reward_samples}


def _stats(runs: list[dict], key: str) -> dict:
    values = np.array([r[key] for r in runs if r["defined"]], dtype=float)
    if values.size == 0:
        return {"mean": None, "se": None, "std": None, "n": 0}
    std = float(values.std(ddof=1)) if values.size > 1 else 0.0
    return {"mean": float(values.mean()), "se": std / np.sqrt(values.size), "std": std, "n": int(values.size)}


def summarise(runs: list[dict]) -> dict:
    """Mean, s.e. (and sd) of the exact and sampled steps, LSPI's iterations, the share of
    runs it stopped at the cap (``capped``) and of runs whose policies cycled (``cycled``,
    part of ``capped``), and the number of runs with a tie at the PVFs' cut (``ties``), over
    the runs where ``d`` is defined."""
    defined = [r for r in runs if r["defined"]]
    return {"exact": _stats(runs, "exact"), "sampled": _stats(runs, "sampled"),
            "iterations": _stats(runs, "iterations"),
            "capped": float(np.mean([not r["converged"] for r in defined])) if defined else None,
            "cycled": float(np.mean([r["ending"] == "cycle" for r in defined])) if defined else None,
            "ties": int(sum(r["tie"] for r in defined)),
            "undefined": sorted({r["reason"] for r in runs if not r["defined"]})}


def _references(env: str, seeds: list[int], n_jobs: int, **reading) -> dict:
    mdp = cached_env(env)
    starts = accessible_states(mdp)
    onehot = run_sweep(grpi_steps, [dict(env=env, method=ONEHOT, dim=mdp.n_states, seed=s,
                                         **{k: v for k, v in reading.items() if k in ONEHOT_READINGS})
                                    for s in seeds], n_jobs=n_jobs)
    return {"optimal": float(expected_steps(mdp, optimal_actions(mdp))[starts].mean()),
            "onehot": summarise(onehot), "n_states": mdp.n_states, "grid_cells": int(np.prod(mdp.grid_shape))}


def good_from(dims: list[int], curve: list[dict], optimal: float, tolerance: float) -> int | None:
    """The smallest ``d`` from which every defined mean is within ``tolerance`` steps of the optimum."""
    good = None
    for d, point in reversed(list(zip(dims, curve))):
        mean = point["exact"]["mean"]
        if mean is None:
            continue
        if mean - optimal > tolerance:
            break
        good = d
    return good


#: The default of every reading (the keyword defaults of :func:`grpi_steps`): Alg. 1's text.
DEFAULT_READING = {"laplacian": "normalized", "graph": "estimated", "sampling": "auto", "epsilon": 0.01,
                   "max_iterations": 20, "graph_nodes": "accessible", "on_goal": "stop", "corpus": "samples",
                   "ties": "keep", "lspi_start": "uniform"}
#: The readings GRPI defaulted to before Alg. 1's text (rlcore.control.grpi.TODAYS_READINGS).
TODAYS_READING = {"on_goal": TODAYS_READINGS["on_goal"],
                  "laplacian": TODAYS_READINGS["params"]["pvf"]["laplacian"],
                  "corpus": TODAYS_READINGS["params"]["node2vec"]["corpus"]}
#: The readings that also change the one-hot reference (its samples and its LSPI).
ONEHOT_READINGS = ("epsilon", "max_iterations", "on_goal", "lspi_start")
#: "Good" in the verdicts: within this many steps of the optimal policy's average.
GOOD_TOLERANCE = 2.0


def run_fig48(quick: bool = False, seed: int = 0, n_runs: int | None = None, methods: tuple | None = None,
              dims: tuple | None = None, envs: tuple = ENVS, n_jobs: int | None = None, **reading) -> dict:
    """Fig 4.8: every method x d x environment x run through ``run_sweep`` (``reading``: the
    named readings of :func:`grpi_steps`)."""
    n_runs = n_runs or (QUICK_RUNS if quick else N_RUNS)
    n_jobs = n_jobs or (1 if quick else -1)   # quick: no worker start-up
    methods = tuple(methods or METHODS)
    dims = list(dims or (QUICK_DIMS if quick else DIMS))
    seeds = run_seeds(seed, n_runs)
    configs = grid(env=envs, method=methods, dim=dims, seed=seeds)
    quick_params = QUICK_PARAMS if quick else {}
    results = run_sweep(grpi_steps, [dict(c, params=quick_params.get(c["method"]), **reading) for c in configs],
                        n_jobs=n_jobs)
    out = {}
    for env in envs:
        refs = _references(env, seeds, n_jobs, **reading)
        curves = {}
        for method in methods:
            curves[method] = [summarise([r for c, r in zip(configs, results)
                                         if c["env"] == env and c["method"] == method and c["dim"] == d])
                              for d in dims]
        out[env] = {"curves": curves, **refs,
                    "good_from": {m: good_from(dims, curves[m], refs["optimal"], GOOD_TOLERANCE) for m in methods}}
    return {"dims": dims, "methods": list(methods), "envs": out, "seeds": seeds,
            "settings": {"n_runs": n_runs, "seed": seed, "num_walks": 100, "walk_length": 100,
                         "node2vec": {"p": 1.0, "q": 4.0}, "horizon": 100, "quick_params": quick_params, "good_tolerance": GOOD_TOLERANCE,
                         "reading": {**DEFAULT_READING, **reading}}}


#: The readings run both ways, as (name, methods it affects, {parameter: non-default value}).
#: The first is today's defaults all at once; the next three flip one of them each.
READINGS = (
    ("today's defaults (combinatorial, reset, node2vec on graph walks)", ("pvf", "node2vec"), TODAYS_READING),
    ("combinatorial Laplacian", ("pvf",), {"laplacian": "combinatorial"}),
    ("reset at the goal", ("pvf", "node2vec"), {"on_goal": "reset"}),
    ("node2vec on fresh graph walks", ("node2vec",), {"corpus": "graph"}),
    ("random-policy samples for node2vec", ("node2vec",), {"sampling": "random"}),
    ("tied eigenspace taken whole", ("pvf",), {"ties": "eigenspace"}),
    ("LSPI from zero weights", ("pvf", "node2vec"), {"lspi_start": "zero"}),
    ("all cells (walls as isolated nodes)", ("pvf",), {"graph_nodes": "all cells"}),
    ("all cells, combinatorial Laplacian", ("pvf",), {"graph_nodes": "all cells", "laplacian": "combinatorial"}),
    ("true graph", ("pvf", "node2vec"), {"graph": "true"}),
    ("LSPI eps = 0.1", ("pvf", "node2vec"), {"epsilon": 0.1}),
    ("LSPI cap 100 iterations", ("pvf", "node2vec"), {"max_iterations": 100}),
)


#: Runs per reading (the first 10 of Fig 4.8's 20: ``run_seeds`` makes them a prefix).
READING_RUNS = 10


def run_readings(quick: bool = False, seed: int = 0, n_runs: int | None = None, n_jobs: int | None = None) -> dict:
    """Each reading of :data:`READINGS` on the methods it affects, next to the default."""
    n_runs = n_runs or (QUICK_RUNS if quick else READING_RUNS)
    n_jobs = n_jobs or (1 if quick else -1)
    dims = QUICK_DIMS if quick else DIMS
    base = run_fig48(quick, seed, n_runs, methods=("pvf", "node2vec"), dims=dims, n_jobs=n_jobs)
    variants = {}
    for name, methods, reading in READINGS[:2] if quick else READINGS:
        variants[name] = {"reading": reading,
                          "data": run_fig48(quick, seed, n_runs, methods=methods, dims=dims, n_jobs=n_jobs, **reading)}
    return {"dims": list(dims), "default": base, "variants": variants,
            "settings": {"n_runs": n_runs, "seed": seed}}


#: Fig 4.10's readings, paired on the same seeds: Alg. 1's text (the defaults) and today's.
PQ_READINGS = {"text": {}, "today": TODAYS_READING}
#: The random-policy arm's one curve when ``p`` and ``q`` play no part (node2vec trained on the samples).
PQ_UNUSED = "p, q unused"


def _pq_arm(reading: dict, sampling: str, pairs: tuple) -> tuple:
    """The ``(p, q)`` pairs that are distinct runs: all, unless neither the collection (random
    policy) nor the embedding (the samples' own trajectories) uses them."""
    corpus = {**DEFAULT_READING, **reading}["corpus"]
    return pairs[:1] if sampling == "random" and corpus == "samples" else pairs


def run_pq(quick: bool = False, seed: int = 0, n_runs: int | None = None, env: str = "two-room",
           pairs: tuple | None = None, n_jobs: int | None = None, readings: dict | None = None) -> dict:
    """Fig 4.10: node2vec with several ``(p, q)``, collection by the biased walk and by the random
    policy, under each of ``readings`` (default :data:`PQ_READINGS`), paired on the same seeds."""
    n_runs = n_runs or (QUICK_RUNS if quick else N_RUNS)
    n_jobs = n_jobs or (1 if quick else -1)   # quick: no worker start-up
    pairs = tuple(pairs or (QUICK_PQ if quick else PQ_PAIRS))
    readings = PQ_READINGS if readings is None else readings
    dims = list(QUICK_DIMS if quick else PQ_DIMS)
    seeds = run_seeds(seed, n_runs)
    configs = [dict(reading=name, sampling=sampling, pq=pq, dim=d, seed=s)
               for name, reading in readings.items() for sampling in ("auto", "random")
               for pq in _pq_arm(reading, sampling, pairs) for d in dims for s in seeds]
    results = run_sweep(grpi_steps, [dict(env=env, method="node2vec", dim=c["dim"], seed=c["seed"],
                                          params={"p": c["pq"][0], "q": c["pq"][1]}, sampling=c["sampling"],
                                          **readings[c["reading"]]) for c in configs], n_jobs=n_jobs)
    out = {}
    for name, reading in readings.items():
        out[name] = {}
        for sampling in ("auto", "random"):
            arm = _pq_arm(reading, sampling, pairs)
            out[name][sampling] = {}
            for pq in arm:
                label = PQ_UNUSED if len(arm) < len(pairs) else f"p={pq[0]:g}, q={pq[1]:g}"
                out[name][sampling][label] = [
                    summarise([r for c, r in zip(configs, results) if c["reading"] == name and
                               c["sampling"] == sampling and c["pq"] == pq and c["dim"] == d]) for d in dims]
            # Which pair has the lowest mean exact steps, averaged over d.
            means = {k: float(np.mean([p["exact"]["mean"] for p in v])) for k, v in out[name][sampling].items()}
            out[name][sampling + "_best"] = min(means, key=means.get)
            out[name][sampling + "_mean_over_d"] = means
    refs = {name: _references(env, seeds, n_jobs, **reading) for name, reading in readings.items()}
    return {"env": env, "dims": dims, "pairs": [list(p) for p in pairs], "results": out, "references": refs,
            "seeds": seeds,
            "settings": {"n_runs": n_runs, "seed": seed, "readings": {k: {**DEFAULT_READING, **v}
                                                                      for k, v in readings.items()},
                         "collection": {"auto": "node2vec's biased walk (eq. 4.5)", "random": "random policy"}}}


# ----------------------------------------------------------------------------- figures

def _band(fig, x, stats, name, colour, row, col, dash=None, show=True, key="exact"):
    mean = [None if s[key]["mean"] is None else s[key]["mean"] for s in stats]
    se = [0.0 if s[key]["se"] is None else s[key]["se"] for s in stats]
    fig.add_trace(go.Scatter(x=list(x), y=mean, name=name, legendgroup=name, showlegend=show, mode="lines+markers",
                             line=dict(color=colour, dash=dash), error_y=dict(type="data", array=se)),
                  row=row, col=col)


def _reference_lines(fig, x, data, row, col, show):
    fig.add_trace(go.Scatter(x=list(x), y=[data["optimal"]] * len(x), name="optimal policy", legendgroup="opt",
                             showlegend=show, mode="lines", line=dict(color="black", dash="dot")), row=row, col=col)
    fig.add_trace(go.Scatter(x=list(x), y=[data["onehot"]["exact"]["mean"]] * len(x), name="one-hot (d = |S|)",
                             legendgroup="onehot", showlegend=show, mode="lines",
                             line=dict(color="grey", dash="dash")), row=row, col=col)


def fig48_figure(data: dict) -> go.Figure:
    envs = list(data["envs"])
    titles = [f"{e} ({data['envs'][e]['n_states']} states; larger d undefined): {k}" for e in envs
              for k in ("exact expected steps", "sampled rollouts")]
    fig = make_subplots(rows=len(envs), cols=2, subplot_titles=titles, shared_yaxes=True)
    for i, env in enumerate(envs, start=1):
        d = data["envs"][env]
        for col, key in ((1, "exact"), (2, "sampled")):
            for k, (method, stats) in enumerate(d["curves"].items()):
                _band(fig, data["dims"], stats, method, PALETTE[k % len(PALETTE)], i, col,
                      show=(i == 1 and col == 1), key=key)
            _reference_lines(fig, data["dims"], d, i, col, show=(i == 1 and col == 1))
        fig.update_yaxes(title_text="steps to goal (cap 100)", row=i, col=1)
    fig.update_xaxes(title_text="dimension d")
    fig.update_layout(title=f"Fig 4.8: GRPI steps to goal vs d (mean ± s.e., {data['settings']['n_runs']} runs)",
                      height=380 * len(envs))
    return fig


def lspi_endings(curves: dict) -> dict:
    """Per method, over every ``d``: runs at the cap, runs whose policies cycled, runs with a
    tie at the PVFs' cut (counts)."""
    out = {}
    for method, points in curves.items():
        n = [p["exact"]["n"] for p in points]
        out[method] = {"runs": int(sum(n)),
                       "capped": int(round(sum(k * (p["capped"] or 0) for k, p in zip(n, points)))),
                       "cycled": int(round(sum(k * (p.get("cycled") or 0) for k, p in zip(n, points)))),
                       "ties": int(sum(p.get("ties", 0) for p in points))}
    return out


def fig48_summary(data: dict) -> str:
    parts = []
    for env, d in data["envs"].items():
        endings = lspi_endings(d["curves"])
        parts.append(f"{env}: good (within {GOOD_TOLERANCE:g} of optimal {d['optimal']:.1f}) from "
                     + ", ".join(f"{m} {g if g is not None else 'never'}" for m, g in d["good_from"].items())
                     + " (LSPI at its cap / cycling / ties at the cut, of the runs: "
                     + ", ".join(f"{m} {e['capped']}/{e['cycled']}/{e['ties']} of {e['runs']}"
                                 for m, e in endings.items()) + ")")
    return "; ".join(parts)


def readings_figure(data: dict) -> go.Figure:
    variants = list(data["variants"])
    envs = list(data["default"]["envs"])
    fig = make_subplots(rows=len(variants), cols=len(envs),
                        subplot_titles=[f"{v} — {e}" for v in variants for e in envs])
    for i, name in enumerate(variants, start=1):
        variant = data["variants"][name]["data"]
        for j, env in enumerate(envs, start=1):
            for k, method in enumerate(variant["methods"]):
                colour = PALETTE[k % len(PALETTE)]
                _band(fig, data["dims"], data["default"]["envs"][env]["curves"][method], f"{method} (default)",
                      colour, i, j, dash="dot", show=False)
                _band(fig, data["dims"], variant["envs"][env]["curves"][method], f"{method} ({name})", colour, i, j,
                      show=False)
            _reference_lines(fig, data["dims"], data["default"]["envs"][env], i, j, show=False)
    fig.update_layout(title="Fig 4.8 readings: solid = reading, dotted = default (exact steps, mean ± s.e.)",
                      height=300 * len(variants), showlegend=False)
    return fig


def readings_summary(data: dict) -> str:
    parts = []
    for name, v in data["variants"].items():
        goods = [f"{env} {m} {g}" for env, d in v["data"]["envs"].items() for m, g in d["good_from"].items()]
        parts.append(f"{name}: good from " + ", ".join(str(g) for g in goods))
    return "; ".join(parts)


def pq_figure(data: dict) -> go.Figure:
    names = list(data["results"])
    fig = make_subplots(rows=len(names), cols=2, shared_yaxes=True, subplot_titles=[
        f"{name} readings: {how}" for name in names
        for how in ("collected by node2vec's biased walk (eq. 4.5)", "collected by the random policy")])
    for row, name in enumerate(names, start=1):
        for col, sampling in ((1, "auto"), (2, "random")):
            for k, (label, stats) in enumerate(data["results"][name][sampling].items()):
                _band(fig, data["dims"], stats, label, PALETTE[k % len(PALETTE)], row, col,
                      show=row == 1 and col == 1)
            _reference_lines(fig, data["dims"], data["references"][name], row, col, show=row == 1 and col == 1)
        fig.update_yaxes(title_text="exact steps to goal (cap 100)", row=row, col=1)
    fig.update_xaxes(title_text="dimension d")
    fig.update_layout(title=f"Fig 4.10: node2vec (p, q) on {data['env']} (mean ± s.e., "
                            f"{data['settings']['n_runs']} runs)", height=420 * len(names))
    return fig


def pq_summary(data: dict) -> str:
    parts = []
    for name, r in data["results"].items():
        parts.append(f"{name} readings: lowest mean steps over d: {r['auto_best']} (biased-walk samples), "
                     f"{r['random_best']} (random-policy samples); optimal {data['references'][name]['optimal']:.1f}")
    return "; ".join(parts)


register_study(Study(
    id="fig4.8", title="GRPI steps to goal vs d: PVF, node2vec, struc2vec, VGAE, GraphWave, random",
    claim="node2vec reaches good policies from d = 30, VGAE from d = 20; PVFs need d = 70 (two-room) and 50 "
          "(obstacle-room); GraphWave and random features fail at every d <= 70.",
    run=one_blas_thread(run_fig48), figure=fig48_figure, summary=fig48_summary,
))
register_study(Study(
    id="fig4.8-readings", title="Fig 4.8 under the readings the text allows (Laplacian, graph, sampling, LSPI)",
    claim="The verdict of Fig 4.8 for each reading of Alg. 1 / §4.3.1 (today's defaults: the combinatorial "
          "Laplacian, walks reset at the goal, node2vec on fresh graph walks; a tie taken whole, LSPI from zero "
          "weights, the graph over all cells, the true graph, random-policy samples for node2vec, LSPI's eps and cap).",
    run=one_blas_thread(run_readings), figure=readings_figure, summary=readings_summary,
))
register_study(Study(
    id="fig4.10", title="node2vec GRPI steps to goal for several (p, q)",
    claim="p = 1, q = 4 (BFS-like walks) gives the best policies among the (p, q) shown.",
    run=one_blas_thread(run_pq), figure=pq_figure, summary=pq_summary,
))
