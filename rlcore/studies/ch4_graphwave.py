"""Fig 4.9 (thesis §4.3.2): GraphWave's value map, and equal embeddings of symmetric states.

The thesis fits the two-room's values with GRPI (LSPI) on GraphWave features of
dimension 70 and finds that geometrically similar states (the corners) get similar
values, because GraphWave embeds structure, not position.  Here:

* two readings of the thesis's ``d = 70``: 70 features (35 sample points, the method's
  ``d``; the value map) and 70 sample points (140 features, §4.1.3.3's wording);
* value map: least squares (eq. 4.10) of the optimal ``V*`` of the 10x10 two-room on
  GraphWave features of the ground-truth graph, ``d = 70`` as the thesis (capped at
  what GraphWave gives, ``2 |S|``); LSPI is left out so the map shows what the features
  can represent, not the control loop's noise;
* MSE against ``V*`` for several ``d``, GraphWave vs PVFs vs random features (mean of
  ``n_random`` draws) of the same dimension (those two only up to ``d = |S|``);
* corners (cells with one wall above or below and one left or right): the mean
  pairwise distance of their embeddings over the mean pairwise distance of all
  embeddings (0 = all corners embedded alike);
* exact symmetry: the automorphisms of the weighted ground-truth graph (networkx
  VF2 with equal edge weights), on this environment and on the small two-room of
  Fig 4.2 (whose rows mirror); the largest embedding difference between a state and
  its image under any automorphism, to compare with the typical distance.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..approximation import least_squares_fit
from ..environments import load_maze
from ..graphs import ground_truth_graph
from ..maze import Maze, WALL
from ..plots import PALETTE, curves, state_traces
from ..representations import REGISTRY, FeatureSpec
from ..representations.graphwave import graphwave_points
from ..solvers import optimal_values
from . import Study, register_study
from ._common import cached_env, features, one_blas_thread, run_seeds

nx = lazy.module("networkx")
go = lazy.module("plotly.graph_objects")
GraphMatcher = lazy.function("networkx.algorithms.isomorphism", "GraphMatcher")
make_subplots = lazy.function("plotly.subplots", "make_subplots")

THESIS_DIM = 70


def corner_cells(maze: Maze) -> list[int]:
    """States with exactly one wall among up/down and exactly one among left/right."""
    h, w = maze.shape

    def wall(r, c):
        return not (0 <= r < h and 0 <= c < w) or maze.rows[r][c] == WALL

    return [s for s, (r, c) in enumerate(maze.cells())
            if (wall(r - 1, c) != wall(r + 1, c)) and (wall(r, c - 1) != wall(r, c + 1))]


def automorphisms(mdp) -> list[dict]:
    """Every automorphism of the weighted ground-truth graph, identity first."""
    W = ground_truth_graph(mdp)
    G = nx.from_scipy_sparse_array(W)
    G.add_nodes_from(range(mdp.n_states))
    matcher = GraphMatcher(G, G, edge_match=lambda a, b: abs(a["weight"] - b["weight"]) < 1e-12)
    return list(matcher.isomorphisms_iter())


def _mean_pairwise(X: np.ndarray) -> float:
    diff = np.linalg.norm(X[:, None, :] - X[None, :, :], axis=-1)
    n = X.shape[0]
    return float(diff.sum() / (n * (n - 1)))


def symmetry_check(env: str, dim: int) -> dict:
    """Largest ``||f(u) - f(sigma(u))||`` over automorphisms ``sigma`` vs the mean distance."""
    mdp = cached_env(env)
    dim = min(dim, REGISTRY["graphwave"].max_dim(mdp, {}))
    F = features(env, FeatureSpec.of("graphwave", dim))
    autos = automorphisms(mdp)
    moved = [(u, v) for a in autos for u, v in a.items() if u != v]
    gap = max((float(np.linalg.norm(F[u] - F[v])) for u, v in moved), default=0.0)
    return {"env": env, "dim": dim, "n_automorphisms": len(autos), "moved_pairs": len(moved),
            "max_automorphic_distance": gap, "mean_pairwise_distance": _mean_pairwise(F)}


def run_graphwave(quick: bool = False, seed: int = 0, env: str = "two-room",
                  symmetric_env: str = "two-room-small", n_random: int | None = None) -> dict:
    mdp = cached_env(env)
    V = optimal_values(mdp)
    top = REGISTRY["graphwave"].max_dim(mdp, {})
    dim = min(THESIS_DIM, top)
    dims = sorted({d for d in (10, 20, 30, 40, 2 * (mdp.n_states // 2), dim) if d <= top})
    n_random = n_random or (3 if quick else 10)
    mse = {"graphwave": [], "pvf": [], "random": []}
    for d in dims:
        mse["graphwave"].append(least_squares_fit(features(env, FeatureSpec.of("graphwave", d)), V).mse)
        if d > mdp.n_states:  # PVFs and random features stop at |S|; GraphWave's [Re, Im] go to 2|S|
            mse["pvf"].append(None)
            mse["random"].append(None)
            continue
        mse["pvf"].append(least_squares_fit(features(env, FeatureSpec.of("pvf", d)), V).mse)
        mse["random"].append(float(np.mean([
            least_squares_fit(features(env, FeatureSpec.of("random", d, s)), V).mse
            for s in run_seeds(seed, n_random)])))
    F = features(env, FeatureSpec.of("graphwave", dim))
    fit = least_squares_fit(F, V)
    corners = corner_cells(load_maze(env))
    by_points = graphwave_points(ground_truth_graph(mdp), THESIS_DIM)
    points_reading = {"features": int(by_points.shape[1]), "mse": least_squares_fit(by_points, V).mse,
                      "feature_rank": int(np.linalg.matrix_rank(by_points)),
                      "corner_distance_ratio": _mean_pairwise(by_points[corners]) / _mean_pairwise(by_points)}
    return {
        "env": env, "n_states": mdp.n_states, "dim": dim, "thesis_dim": THESIS_DIM,
        "settings": {"graph": "true", "values": "optimal (policy iteration)", "fit": "least squares (eq. 4.10)",
                     "n_random": n_random, "seed": seed,
                     "graphwave_params": REGISTRY["graphwave"].defaults()},
        "values": V.tolist(), "fitted": fit.fitted.tolist(), "mse": fit.mse,
        "feature_rank": int(np.linalg.matrix_rank(F)),
        "dims": dims, "mse_by_dim": mse,
        "corners": corners,
        "corner_true_values": V[corners].tolist(), "corner_fitted_values": fit.fitted[corners].tolist(),
        "corner_distance_ratio": _mean_pairwise(F[corners]) / _mean_pairwise(F),
        "symmetry": [symmetry_check(e, dim) for e in dict.fromkeys((env, symmetric_env))],
        "thesis_d_as_points": points_reading,
    }


def graphwave_figure(data: dict) -> go.Figure:
    mdp = cached_env(data["env"])
    fig = make_subplots(rows=1, cols=3, column_widths=[0.3, 0.3, 0.4], horizontal_spacing=0.12,
                        subplot_titles=("V* (optimal values)", f"least squares on GraphWave, d = {data['dim']}",
                                        "MSE against V* vs d"))
    lo, hi = min(data["values"] + data["fitted"]), max(data["values"] + data["fitted"])
    for col, vals in ((1, data["values"]), (2, data["fitted"])):
        for trace in state_traces(mdp, vals, zrange=(lo, hi), showscale=col == 2, colorbar_x=0.58):
            fig.add_trace(trace, row=1, col=col)
    for trace in curves(data["dims"], data["mse_by_dim"], "", "d", "MSE", palette=PALETTE).data:
        fig.add_trace(trace, row=1, col=3)
    for k in (1, 2):
        fig.update_yaxes(autorange="reversed", scaleanchor=f"x{'' if k == 1 else k}", showticklabels=False,
                         showgrid=False, zeroline=False, row=1, col=k)
        fig.update_xaxes(showticklabels=False, showgrid=False, zeroline=False, row=1, col=k)
    fig.update_xaxes(title_text="d", gridcolor="#eeeeee", row=1, col=3)
    fig.update_yaxes(type="log", gridcolor="#eeeeee", row=1, col=3)
    fig.update_layout(title=f"Fig 4.9 on {data['env']}: GraphWave value map (MSE {data['mse']:.1f}); corner "
                            f"distance ratio {data['corner_distance_ratio']:.2f}", height=420, plot_bgcolor="white")
    return fig


def graphwave_summary(data: dict) -> str:
    sym = "; ".join(f"{s['env']}: {s['n_automorphisms']} automorphisms, max automorphic distance "
                    f"{s['max_automorphic_distance']:.1e} (mean distance {s['mean_pairwise_distance']:.2f})"
                    for s in data["symmetry"])
    m = data["mse_by_dim"]
    k = max(i for i, v in enumerate(m["pvf"]) if v is not None)
    return (f"d={data['dims'][k]}: MSE GraphWave {m['graphwave'][k]:.1f} vs PVF {m['pvf'][k]:.2g} vs random "
            f"{m['random'][k]:.2g}; d={data['dim']}: GraphWave {data['mse']:.1f} (feature rank "
            f"{data['feature_rank']}); corner distance ratio "
            f"{data['corner_distance_ratio']:.2f}; {sym}; reading d = {data['thesis_dim']} as sample points "
            f"({data['thesis_d_as_points']['features']} features): MSE {data['thesis_d_as_points']['mse']:.1f}, "
            f"rank {data['thesis_d_as_points']['feature_rank']}, corner distance ratio "
            f"{data['thesis_d_as_points']['corner_distance_ratio']:.2f}")


register_study(Study(
    id="fig4.9", title="GraphWave value map and equal embeddings of symmetric corners",
    claim="GraphWave embeds structurally similar states (the corners) alike, so a linear fit gives them "
          "similar values and approximates the two-room's value function badly.",
    run=one_blas_thread(run_graphwave), figure=graphwave_figure, summary=graphwave_summary,
))
