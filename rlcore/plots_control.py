"""Plotly figures of the control page: steps to the goal, sample coverage, a rollout (§4.3.1, §5.4).

Like :mod:`rlcore.plots`, every function takes data and returns a figure; none computes
anything of the thesis.  Grid environments only (``mdp.grid_shape``): GRPI's pages draw
mazes.
"""

from __future__ import annotations

import numpy as np

from . import _lazy as lazy
from .mdp import FiniteMDP
from .plots import PALETTE, curves, player_meta, state_map
from .text import html_literal

go = lazy.module("plotly.graph_objects")

LEARNED_COLOUR = PALETTE[0]
OPTIMAL_COLOUR = PALETTE[2]
CAP_COLOUR = "#888888"
AGENT_COLOUR = "#ff4fd8"


def steps_bars(learned_exact: float, learned_sampled: float, optimal_exact: float, horizon: int,
               title: str = "Average steps to the goal") -> go.Figure:
    """Bars of the learned policy's exact and sampled average steps next to the optimal
    policy's exact figure, with the rollout cap ``horizon`` as a dashed line."""
    names = ["learned (exact)", "learned (sampled)", "optimal (exact)"]
    values = [learned_exact, learned_sampled, optimal_exact]
    colours = [LEARNED_COLOUR, "#9ec5e8", OPTIMAL_COLOUR]
    fig = go.Figure(go.Bar(x=names, y=values, marker_color=colours, text=[f"{v:.1f}" for v in values],
                           textposition="inside", insidetextanchor="end", textfont=dict(size=15),
                           hovertemplate="%{x}: %{y:.2f} steps<extra></extra>", name="steps"))
    fig.add_hline(y=horizon, line=dict(color=CAP_COLOUR, dash="dash"),
                  annotation_text=f"cap: {horizon} steps = never arrives", annotation_position="top right")
    fig.update_layout(title=title, yaxis_title="steps", yaxis_range=[0, horizon * 1.12], height=380,
                      margin=dict(l=10, r=10, t=40, b=10), showlegend=False)
    return fig


def steps_vs_dim(dims, means: dict[str, np.ndarray], errors: dict[str, np.ndarray], optimal: float,
                 horizon: int, title: str) -> go.Figure:
    """Fig 4.8: average steps to the goal against ``d``, one curve per method (mean ± s.e.),
    the optimal policy's figure as a dashed line and the cap ``horizon`` dotted."""
    fig = curves(dims, means, title, "dimension d", "average steps to the goal", errors=errors, palette=PALETTE)
    fig.add_hline(y=optimal, line=dict(color="black", dash="dash"),
                  annotation_text=f"optimal policy: {optimal:.1f}", annotation_position="bottom right")
    fig.add_hline(y=horizon, line=dict(color=CAP_COLOUR, dash="dot"),
                  annotation_text=f"cap {horizon}", annotation_position="top right")
    fig.update_layout(yaxis_range=[0, horizon * 1.08], height=420)
    return fig


def coverage_map(mdp: FiniteMDP, visits: np.ndarray, title: str, kinds: np.ndarray | None = None,
                 height: int = 420) -> go.Figure:
    """How often the samples visited each cell (``visits`` per state, as ``s`` or ``s'``);
    cells never visited are crossed out in grey."""
    fig = state_map(mdp, np.asarray(visits, float), title, height=height, kinds=kinds, colourscale="Blues")
    unseen = np.flatnonzero((np.asarray(visits) == 0) & (mdp.coords[:, 0] >= 0))
    if unseen.size:
        fig.add_trace(go.Scatter(x=mdp.coords[unseen, 1], y=mdp.coords[unseen, 0], mode="markers",
                                 marker=dict(symbol="x-thin", size=12, line=dict(width=2, color="#d62728")),
                                 name="never visited", hoverinfo="skip", showlegend=True))
        fig.update_layout(legend=dict(orientation="h", y=-0.02, yanchor="top"))
    return fig


def rollout_animation(mdp: FiniteMDP, values: np.ndarray, policy: np.ndarray, path: np.ndarray, title: str,
                      kinds: np.ndarray | None = None, duration_ms: int = 200, height: int = 460) -> go.Figure:
    """One rollout ``path`` (states, start first) animated over the value map with the
    arrows of ``policy`` (``S x A``, as :func:`rlcore.plots.state_map`): frame ``t`` shows
    the agent after ``t`` steps and the trail so far, stepped by the app's player in the browser
    (:func:`rlcore.plots.player_meta`).  The colour bar stands at the right: below the map the
    player's bar would cover it."""
    fig = state_map(mdp, values, title, height=height, kinds=kinds, policy=policy, colourbar_below=False)
    xs, ys = mdp.coords[path, 1].astype(float), mdp.coords[path, 0].astype(float)
    fig.add_trace(go.Scatter(x=xs[:1], y=ys[:1], mode="lines", line=dict(color=AGENT_COLOUR, width=3),
                             hoverinfo="skip", showlegend=False, name="trail"))
    fig.add_trace(go.Scatter(x=xs[:1], y=ys[:1], mode="markers",
                             marker=dict(size=18, color=AGENT_COLOUR, line=dict(width=2, color="white")),
                             hoverinfo="skip", showlegend=False, name="agent"))
    trail, agent = len(fig.data) - 2, len(fig.data) - 1
    # A failed move repeats a cell of the path: the agent stays put for that frame.  Frames
    # as plain dicts given to the constructor: plotly validates them ten times faster so.
    frames = [dict(data=[dict(type="scatter", x=xs[: t + 1], y=ys[: t + 1]),
                         dict(type="scatter", x=xs[t:t + 1], y=ys[t:t + 1])], traces=[trail, agent], name=str(t))
              for t in range(len(path))]
    layout = fig.layout.to_plotly_json() | dict(meta=player_meta([f"step {t}" for t in range(len(path))],
                                                                   fps=1000 / duration_ms))
    return go.Figure(data=fig.data, layout=layout, frames=frames)


def task_returns(names: list[str], learned: list[float], optimal: list[float],
                 title: str = "Average cumulative reward per task") -> go.Figure:
    """§5.4's figure for each task: the learned greedy policy's average cumulative reward
    next to the optimal policy's, as grouped bars."""
    fig = go.Figure([
        go.Bar(x=names, y=learned, name="learned (shared representation)", marker_color=LEARNED_COLOUR,
               text=[f"{v:.1f}" for v in learned], textposition="outside"),
        go.Bar(x=names, y=optimal, name="optimal", marker_color=OPTIMAL_COLOUR,
               text=[f"{v:.1f}" for v in optimal], textposition="outside"),
    ])
    top = max([*learned, *optimal, 1.0])
    low = min([*learned, *optimal, 0.0])
    fig.update_layout(title=title, barmode="group", yaxis_title="reward over ≤ 100 steps", height=360,
                      yaxis_range=[low * 1.15, top * 1.18], margin=dict(l=10, r=10, t=40, b=10),
                      legend=dict(orientation="h", y=1.0, yanchor="bottom", x=1.0, xanchor="right"))
    return fig


#: The figures of one GRPI run on the Control page (their keys in the app), in the page's order.
GRPI_FIGURES = ("ctl_policy_map", "control_optimal_map", "control_steps_bars", "control_steps_map",
                "control_coverage", "control_rollout")


def grpi_figures(mdp: FiniteMDP, learned, optimal_values: np.ndarray, dim: int, start: int, path: np.ndarray,
                 kinds: np.ndarray | None = None, horizon: int = 100) -> dict[str, go.Figure]:
    """The Control page's figures of one GRPI run (:class:`rlcore.control.learned.Learned`), by
    their keys :data:`GRPI_FIGURES`: the learned greedy policy over ``max_a Q`` (``start``
    ringed, clickable), the optimal one over ``optimal_values`` (V*), the steps bars, the
    learned policy's expected steps from each cell (capped at ``horizon``, ``start`` ringed), the
    samples' coverage and the rollout ``path`` from ``start``."""
    from .control.lstd import as_policy_matrix

    S, A = mdp.n_states, mdp.n_actions
    live = np.flatnonzero(~mdp.terminal)
    report = learned.report
    policy = as_policy_matrix(learned.policy, S, A)
    seen = int(np.count_nonzero(learned.visits[live] > 0))
    arrived = bool(mdp.terminal[path[-1]])
    verdict = f"reached the goal in {len(path) - 1} steps" if arrived else f"did not arrive within {horizon} steps"
    return {
        "ctl_policy_map": state_map(mdp, learned.values, f"learned greedy policy over max_a Q (d = {dim})",
                                    kinds=kinds, policy=policy, clickable=True, highlight=[start]),
        "control_optimal_map": state_map(mdp, optimal_values, "optimal policy over V* (from the true model)",
                                         kinds=kinds, policy=as_policy_matrix(learned.optimal_policy, S, A)),
        "control_steps_bars": steps_bars(report.exact_avg_steps, report.avg_steps, report.optimal_avg_steps, horizon),
        "control_steps_map": state_map(mdp, learned.expected, "learned policy: expected steps to the goal",
                                       kinds=kinds, colourscale="YlOrRd", zrange=(0.0, float(horizon)),
                                       highlight=[start]),
        "control_coverage": coverage_map(mdp, learned.visits, f"sample coverage: {seen} of {live.size} cells visited",
                                         kinds=kinds),
        "control_rollout": rollout_animation(mdp, learned.values, policy, path,
                                             f"rollout from {mdp.state_names()[start]}: {verdict}", kinds=kinds),
    }


def preview_map(mdp: FiniteMDP, optimal_values: np.ndarray, greedy: np.ndarray,
                kinds: np.ndarray | None = None) -> go.Figure:
    """The Control page's map before a run (``control_preview``): the optimal policy
    (``greedy``, ``S x A`` as :func:`rlcore.greedy_policy` gives it) over ``V*``."""
    return state_map(mdp, optimal_values, "optimal policy over V*", kinds=kinds, policy=greedy)


def sweep_figure(labels: list[str], dims, values: np.ndarray, done: int, optimal: float, horizon: int,
                 env_label: str) -> go.Figure:
    """Fig 4.8 of the runs finished so far (``control_sweep_chart``): ``values[method, d, run]``
    the runs' average steps (NaN: not finished, or not learnable; ``done`` runs finished), drawn as each method's mean ±
    standard error over its finished runs (:func:`steps_vs_dim`); a point with no finished run is a gap."""
    import warnings

    values = np.asarray(values, dtype=float)
    means, errors = {}, {}
    for k, label in enumerate(labels):
        counts = np.sum(~np.isnan(values[k]), axis=1)
        with warnings.catch_warnings():  # a point with no finished run is a gap (NaN), not a warning
            warnings.simplefilter("ignore", RuntimeWarning)
            means[label] = np.nanmean(values[k], axis=1)
            spread = np.nanstd(values[k], axis=1, ddof=1)
        errors[label] = np.where(counts > 1, spread / np.sqrt(np.maximum(counts, 1)), 0.0)
    return steps_vs_dim(list(dims), means, errors, optimal, horizon,
                        f"Average steps to the goal vs d on {html_literal(env_label)} ({done} of {values.size} runs)")
