"""Table 4.1 and Fig 4.6 (thesis §4.2): is V* smooth on the estimated graph, and do its PVFs fit V*?

Setting (§4.2): the maze with difficult-access rooms (preset ``difficult-rooms``, not
the thesis's own Fig 4.5 maze, which is not given cell by cell), its optimal value
function ``V*`` (policy iteration, gamma 0.9, goal +100), and two state graphs:

* the ground-truth graph ``G``, edges weighted by transition probabilities
  (:func:`rlcore.graphs.ground_truth_graph`: 0.9 for ordinary moves under §4.3.1's
  dynamics, where the thesis writes 1; 0.2 into difficult cells);
* the estimated graph ``G^`` of Alg. 1: 100 episodes of the random policy from a
  uniformly drawn start, each ending at the goal or after ``max_steps`` steps (the
  thesis gives no cap; 100, the walk length of §4.3.1, is used), consecutive distinct
  states joined by a unit edge.

Two readings of the estimated graph (``chain_episodes``): each episode on its own
(default: Alg. 1 joins "temporally consecutive states" of sample transitions), or the
episodes chained into one sequence, which adds a spurious edge from each episode's last
state to the next one's first (:func:`rlcore.graphs.estimated_graph`).  The thesis does
not say which value function the table uses; ``V*`` is the default, and the table is
also reported for the random policy's values.

Table 4.1 reports the smoothness ``V*^T L V* = sum_(i,j) w_ij (V*_i - V*_j)^2`` on
both.  That number scales with the edge weights, and ``G^`` has unit weights where
``G`` has 0.9 and 0.2, so the study also reports the scale-free Rayleigh quotient
``V^T L V / (V^T V)`` divided by the mean eigenvalue ``tr(L) / |S|``, and the
smoothness on the complete unit-weight graph (the limit of ``G^`` with unlimited
samples), which separates "unit weights" from "missing edges", and on ``G`` with the
thesis's weights (1 for ordinary edges, 0.2 into difficult cells: the same maze with
moves that always succeed).

Fig 4.6 fits ``V*`` by least squares (eq. 4.10) on the first ``d`` PVFs of each graph
(combinatorial Laplacian, as Table 4.1 uses; the normalised one of Alg. 1 is reported
too) and plots the MSE against ``d``.  The estimated graph is redrawn for every run
and the curves are averaged over runs.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..environments import load_maze
from ..graphs import estimated_graph, ground_truth_graph, laplacian, smoothness
from ..maze import GridDynamics, maze_to_mdp
from ..plots import PALETTE, curves
from ..representations.pvf import smallest_eigenpairs
from ..sampling import episodes
from ..solvers import optimal_values, random_policy_values
from ..sweep import run_sweep
from . import Study, register_study
from ._common import cached_env, one_blas_thread, run_seeds, spread

go = lazy.module("plotly.graph_objects")
sp = lazy.module("scipy.sparse")

THESIS_TABLE = {"estimated": 14831.72, "true": 5705.65}
#: An MSE below this fraction of mean(V*^2) is a negligible error: near d = |S| both fits are exact to
#: six digits (measured at d = 115-117 of 117: 1e-13 to 1.6e-4 against mean V*^2 = 1244), and which is
#: smaller says nothing about the graphs (fig4.6 does not count such d).
NEGLIGIBLE = 1e-6


def normalised_smoothness(V: np.ndarray, L: sp.spmatrix) -> float:
    """``(V^T L V / V^T V) / (tr(L) / |S|)``: invariant to scaling V or the edge weights."""
    mean_eig = float(L.diagonal().sum()) / L.shape[0]
    return float(smoothness(V, L) / (V @ V) / mean_eig)


def sampled_graph(env: str, seed: int, n_episodes: int, max_steps: int,
                  chain_episodes: bool = False) -> sp.csr_matrix:
    """``G^`` of Alg. 1 from ``n_episodes`` random-policy episodes (see module docstring)."""
    mdp = cached_env(env)
    samples = episodes(mdp, n_episodes, max_steps, np.random.default_rng(seed))
    return estimated_graph(mdp.n_states, samples, chain_episodes)


def smoothness_run(env: str, seed: int, n_episodes: int, max_steps: int) -> dict:
    """One estimated graph: its smoothness of ``V*`` and coverage; the chained reading
    (same episodes) and the random policy's values alongside."""
    mdp = cached_env(env)
    V, V_random = optimal_values(mdp), random_policy_values(mdp)
    W = sampled_graph(env, seed, n_episodes, max_steps)
    L = laplacian(W)
    L_chained = laplacian(sampled_graph(env, seed, n_episodes, max_steps, chain_episodes=True))
    degree = np.asarray(W.sum(axis=1)).ravel()
    return {"seed": seed, "smoothness": smoothness(V, L), "normalised": normalised_smoothness(V, L),
            "chained": smoothness(V, L_chained), "random_policy": smoothness(V_random, L),
            "random_policy_chained": smoothness(V_random, L_chained),
            "unvisited_states": int((degree == 0).sum()), "edges": int(W.nnz // 2)}


def run_table(quick: bool = False, seed: int = 0, env: str = "difficult-rooms", n_episodes: int = 100,
              max_steps: int = 100, n_runs: int | None = None) -> dict:
    n_runs = n_runs or (5 if quick else 20)
    mdp = cached_env(env)
    V = optimal_values(mdp)
    W_true = ground_truth_graph(mdp)
    L_true = laplacian(W_true)
    L_unit = laplacian((W_true > 0).astype(float))
    # The thesis weighs ordinary edges 1, not the move's success probability 0.9
    L_thesis = laplacian(ground_truth_graph(maze_to_mdp(load_maze(env), GridDynamics(success=1.0))))
    runs = run_sweep(smoothness_run, [dict(env=env, seed=s, n_episodes=n_episodes, max_steps=max_steps)
                                      for s in run_seeds(seed, n_runs)])
    est = spread([r["smoothness"] for r in runs])
    true = smoothness(V, L_true)
    true_random = smoothness(random_policy_values(mdp), L_true)
    readings = {f"{values}, {graph}": spread([r[key] / ref for r in runs])
                for values, ref, keys in (("V*", true, ("smoothness", "chained")),
                                          ("V random", true_random, ("random_policy", "random_policy_chained")))
                for graph, key in zip(("episodes apart", "episodes chained"), keys)}
    return {
        "env": env, "n_states": mdp.n_states,
        "settings": {"n_episodes": n_episodes, "max_steps": max_steps, "n_runs": n_runs, "seed": seed,
                     "laplacian": "combinatorial", "values": "optimal (policy iteration)", "gamma": mdp.gamma},
        "true": true, "estimated": est, "ratio": est["mean"] / true,
        "ratio_spread": spread([r["smoothness"] / true for r in runs]),
        "complete_unit_graph": smoothness(V, L_unit),
        "true_with_thesis_weights": smoothness(V, L_thesis),
        "normalised": {"true": normalised_smoothness(V, L_true),
                       "estimated": spread([r["normalised"] for r in runs]),
                       "complete_unit_graph": normalised_smoothness(V, L_unit)},
        "runs": runs, "ratio_by_reading": readings, "true_random_policy": true_random,
        "thesis": dict(THESIS_TABLE, ratio=THESIS_TABLE["estimated"] / THESIS_TABLE["true"]),
    }


def table_figure(data: dict) -> go.Figure:
    est = data["estimated"]
    rows = [("Estimated graph G^ (unit edges, Alg. 1)", f"{est['mean']:.2f} ± {est['std']:.2f}",
             f"{data['normalised']['estimated']['mean']:.4f}", f"{data['thesis']['estimated']:.2f}"),
            ("Ground-truth graph G (weighted)", f"{data['true']:.2f}", f"{data['normalised']['true']:.4f}",
             f"{data['thesis']['true']:.2f}"),
            ("G with the thesis's weights (1, and 0.2 into difficult cells)",
             f"{data['true_with_thesis_weights']:.2f}", "-", "-"),
            ("Complete unit-weight graph", f"{data['complete_unit_graph']:.2f}",
             f"{data['normalised']['complete_unit_graph']:.4f}", "-")]
    # Type a projector shows from the back of a room; the first column, of words, aligned left.
    fig = go.Figure(go.Table(
        columnwidth=[2.4, 1.5, 1.0, 1.6],
        header=dict(values=["<b>graph</b>", "<b>V*ᵀ L V* (measured)</b>", "<b>normalised</b>",
                            "<b>thesis (its own maze)</b>"], font=dict(size=16), height=36,
                    align=["left", "center"]),
        cells=dict(values=[list(col) for col in zip(*rows)], font=dict(size=16), height=36,
                   align=["left", "center"]),
    ))
    if "ratio_by_reading" in data:
        readings = "; ".join(f"{k} {v['mean']:.2f}" for k, v in data["ratio_by_reading"].items())
        fig.add_annotation(text=f"ratio G^ / G by reading: {readings}", showarrow=False, x=0.5, y=-0.05,
                           xref="paper", yref="paper")
    fig.update_layout(height=380, margin=dict(l=10, r=20, t=60, b=40),
                      title=f"Table 4.1 on {data['env']}: {data['settings']['n_runs']} estimated graphs of "
                            f"{data['settings']['n_episodes']} episodes; ratio {data['ratio']:.2f} "
                            f"(thesis {data['thesis']['ratio']:.2f})")
    return fig


def table_summary(data: dict) -> str:
    est = data["estimated"]
    return (f"V*ᵀLV*: estimated {est['mean']:.0f} ± {est['std']:.0f} vs ground truth {data['true']:.0f} "
            f"(ratio {data['ratio']:.2f}; thesis {data['thesis']['ratio']:.2f} on its maze); normalised "
            f"{data['normalised']['estimated']['mean']:.4f} vs {data['normalised']['true']:.4f}; ratio by reading: "
            + "; ".join(f"{k} {v['mean']:.2f} ± {v['std']:.2f}" for k, v in data["ratio_by_reading"].items()))


def orthonormal_mse(U: np.ndarray, V: np.ndarray, dims) -> list[float]:
    """MSE of the least-squares fit of ``V`` on the first ``d`` columns of an orthonormal ``U``:
    ``(||V||^2 - sum_{k<=d} (u_k . V)^2) / |S|``, the same numbers as
    :func:`rlcore.approximation.mse_by_dimension` without one solve per ``d``."""
    captured = np.concatenate([[0.0], np.cumsum((U.T @ V) ** 2)])
    return [float(max(V @ V - captured[d], 0.0) / V.shape[0]) for d in dims]


def pvf_mse_run(env: str, seed: int, n_episodes: int, max_steps: int, dims: list[int]) -> dict:
    """MSE of V* on the first d PVFs of one estimated graph, both Laplacians."""
    mdp = cached_env(env)
    V = optimal_values(mdp)
    W = sampled_graph(env, seed, n_episodes, max_steps)
    out = {}
    for kind in ("combinatorial", "normalized"):
        _, U = smallest_eigenpairs(laplacian(W, kind == "normalized"), max(dims))
        out[kind] = orthonormal_mse(U, V, dims)
    return out


def run_pvf_mse(quick: bool = False, seed: int = 0, env: str = "difficult-rooms", n_episodes: int = 100,
                max_steps: int = 100, n_runs: int | None = None, dim_step: int | None = None) -> dict:
    n_runs = n_runs or (5 if quick else 20)
    mdp = cached_env(env)
    V = optimal_values(mdp)
    step = dim_step or (4 if quick else 1)
    dims = sorted(set(range(1, mdp.n_states + 1, step)) | {mdp.n_states})
    W_true = ground_truth_graph(mdp)
    true = {}
    for kind in ("combinatorial", "normalized"):
        _, U = smallest_eigenpairs(laplacian(W_true, kind == "normalized"), max(dims))
        true[kind] = orthonormal_mse(U, V, dims)
    runs = run_sweep(pvf_mse_run, [dict(env=env, seed=s, n_episodes=n_episodes, max_steps=max_steps, dims=dims)
                                   for s in run_seeds(seed, n_runs)])
    estimated = {kind: {"mean": np.mean([r[kind] for r in runs], axis=0).tolist(),
                        "std": np.std([r[kind] for r in runs], axis=0).tolist()}
                 for kind in ("combinatorial", "normalized")}
    comb_true = np.array(true["combinatorial"])
    comb_est = np.array(estimated["combinatorial"]["mean"])
    inner = (np.array(dims) > 1) & (np.array(dims) < mdp.n_states)
    # Where both errors are negligible (d near |S|) the comparison means nothing.
    negligible = NEGLIGIBLE * float(V @ V) / mdp.n_states
    exact = (comb_true < negligible) & (comb_est < negligible)
    return {
        "env": env, "n_states": mdp.n_states, "dims": dims,
        "settings": {"n_episodes": n_episodes, "max_steps": max_steps, "n_runs": n_runs, "seed": seed,
                     "values": "optimal (policy iteration)", "gamma": mdp.gamma},
        "true": true, "estimated": estimated,
        "fraction_of_dims_estimated_worse": float(np.mean(comb_est[inner] > comb_true[inner])),
        "dims_estimated_worse": [d for d, e, t, x in zip(dims, comb_est, comb_true, exact) if e > t and not x],
        "dims_both_exact": [d for d, x in zip(dims, exact) if x], "negligible_threshold": negligible,
        "mean_mse_true": float(comb_true[inner].mean()), "mean_mse_estimated": float(comb_est[inner].mean()),
    }


def pvf_mse_figure(data: dict) -> go.Figure:
    series, errors = {}, {}
    for kind in ("combinatorial", "normalized"):
        series[f"G, {kind} L"] = data["true"][kind]
        series[f"G^, {kind} L (mean ± sd)"] = data["estimated"][kind]["mean"]
        errors[f"G^, {kind} L (mean ± sd)"] = data["estimated"][kind]["std"]
    return curves(data["dims"], series, f"Fig 4.6 on {data['env']}: PVFs of the ground-truth vs the estimated graph",
                  "number of PVFs d", "MSE against V*", log_y=True, errors=errors, palette=PALETTE)


def pvf_mse_summary(data: dict) -> str:
    worse = data["dims_estimated_worse"]
    low = [d for d in worse if d <= 25]
    return (f"mean MSE over d: ground truth {data['mean_mse_true']:.1f} vs estimated "
            f"{data['mean_mse_estimated']:.1f}; estimated worse at {len(worse)} of {len(data['dims'])} d, "
            f"{len(low)} of them d <= 25 (combinatorial L; d where both errors are negligible, "
            f"{len(data.get('dims_both_exact', []))} of them, not counted)")


register_study(Study(
    id="tab4.1", title="Smoothness of V* on the estimated vs the ground-truth graph",
    claim="V*ᵀ L V* is larger on the graph estimated from 100 random episodes (14831.72) than on the "
          "ground-truth weighted graph (5705.65): the value function is less smooth on the estimate.",
    run=one_blas_thread(run_table), figure=table_figure, summary=table_summary,
))
register_study(Study(
    id="fig4.6", title="MSE vs number of PVFs: ground-truth vs estimated graph",
    claim="PVFs of the estimated graph fit V* worse (higher MSE) than PVFs of the ground-truth graph.",
    run=one_blas_thread(run_pvf_mse), figure=pvf_mse_figure, summary=pvf_mse_summary,
))
