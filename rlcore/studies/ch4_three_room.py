"""Fig 4.11 (thesis §4.3.3): MSE vs d on the 100x50 three-room, PVFs vs node2vec.

Setting: the ``three-room`` preset (50 rows x 100 columns), its optimal values ``V*``
by value iteration (as the thesis computes them), one graph estimated from samples
(Alg. 1; the registry's ``graph = "estimated"``: ``sample_walks`` random-policy walks
of ``sample_steps`` steps, 500 x 100 as §4.3.3, restarted on reaching the goal), and
on that graph

* PVFs (combinatorial Laplacian): one eigendecomposition, the first ``d`` columns for
  each ``d`` (nested bases);
* node2vec with ``p = 1``, ``q = 4`` (§4.3.1's choice for GRPI; §4.3.3 does not repeat
  it) and the method's defaults otherwise, trained once per ``d``.

Both methods draw the estimated graph first from the spec's seed, so with one seed
they see the same graph; the study checks that by rebuilding it
(:func:`rlcore.representations.common.state_graph`) and reports how many states the
samples never reached (isolated nodes: a zero row of node2vec, an eigenvector of
eigenvalue 0 for the PVFs).  Least squares as eq. 4.10.

``quick``: two dimensions and one node2vec walk per node instead of the defaults (10): a
smoke run whose node2vec numbers are worse than the full run's.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..approximation import least_squares_fit, mse_by_dimension
from ..plots import PALETTE, curves
from ..representations import FeatureSpec, compute_features
from ..representations.common import state_graph
from ..solvers import value_iteration
from ..sweep import run_sweep
from . import Study, register_study
from ._common import RECORDED_NODE2VEC_ENGINE, cached_env, one_blas_thread

go = lazy.module("plotly.graph_objects")

ENV = "three-room"
DIMS = (10, 20, 30, 50, 70, 100)
QUICK_DIMS = (10, 30)
GRPI_NODE2VEC = {"p": 1.0, "q": 4.0, **RECORDED_NODE2VEC_ENGINE}
QUICK_NODE2VEC = {"num_walks": 1}


def optimal_three_room_values(env: str) -> np.ndarray:
    return value_iteration(cached_env(env))


def node2vec_mse(env: str, dim: int, seed: int, graph_params: dict, node2vec_params: dict) -> float:
    """MSE against ``V*`` of one node2vec embedding of the estimated graph."""
    mdp = cached_env(env)
    F = compute_features(mdp, FeatureSpec.of("node2vec", dim, seed, **graph_params, **node2vec_params))
    return least_squares_fit(F, optimal_three_room_values(env)).mse


def run_three_room(quick: bool = False, seed: int = 0, env: str = ENV, sample_walks: int = 500,
                   sample_steps: int = 100, dims: tuple | None = None, n_jobs: int = 1) -> dict:
    dims = list(dims or (QUICK_DIMS if quick else DIMS))
    mdp = cached_env(env)
    V = optimal_three_room_values(env)
    graph_params = {"graph": "estimated", "sample_walks": sample_walks, "sample_steps": sample_steps}
    node2vec_params = dict(GRPI_NODE2VEC, **(QUICK_NODE2VEC if quick else {}))
    W = state_graph(mdp, graph_params, np.random.default_rng(seed))
    unvisited = int((np.asarray(W.sum(axis=1)).ravel() == 0).sum())
    pvf = compute_features(mdp, FeatureSpec.of("pvf", max(dims), seed, **graph_params))
    n2v = run_sweep(node2vec_mse, [dict(env=env, dim=d, seed=seed, graph_params=graph_params,
                                        node2vec_params=node2vec_params) for d in dims], n_jobs=n_jobs)
    pvf_mse = mse_by_dimension(pvf, V, dims).tolist()
    return {
        "env": env, "n_states": mdp.n_states, "grid_shape": list(mdp.grid_shape), "dims": dims,
        "mse": {"pvf": pvf_mse, "node2vec": n2v},
        "node2vec_better_at": [d for d, a, b in zip(dims, n2v, pvf_mse) if a < b],
        "estimated_graph": {"edges": int(W.nnz // 2), "unvisited_states": unvisited},
        "value_variance": float(np.var(V)),
        "settings": dict(graph_params, node2vec=node2vec_params, seed=seed, values="optimal (value iteration)",
                         gamma=mdp.gamma),
    }


def three_room_figure(data: dict) -> go.Figure:
    return curves(data["dims"], {"PVFs": data["mse"]["pvf"], "node2vec": data["mse"]["node2vec"]},
                  f"Fig 4.11 on {data['env']} ({data['n_states']} states): graph from "
                  f"{data['settings']['sample_walks']} walks of {data['settings']['sample_steps']} "
                  f"steps, {data['estimated_graph']['unvisited_states']} states unvisited",
                  "dimension d", "MSE against V* (eq. 4.10)", log_y=True, palette=PALETTE)


def three_room_summary(data: dict) -> str:
    pairs = ", ".join(f"d={d}: {a:.1f} vs {b:.1f}" for d, a, b in
                      zip(data["dims"], data["mse"]["node2vec"], data["mse"]["pvf"]))
    return f"MSE node2vec vs PVF: {pairs}; node2vec better at {len(data['node2vec_better_at'])}/{len(data['dims'])} d"


register_study(Study(
    id="fig4.11", title="Three-room (100x50): MSE vs d, PVFs vs node2vec",
    claim="On the large three-room, node2vec features approximate V* with lower MSE than PVFs of the same "
          "dimension, both built from a graph estimated from 500 samples of length <= 100.",
    run=one_blas_thread(run_three_room), figure=three_room_figure, summary=three_room_summary,
))
