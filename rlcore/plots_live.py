"""The live-stepping map of Maze & values: ``V_k`` after ``k`` sweeps, each value written in its
cell, with the greedy arrows of ``V_k`` (:mod:`rlcore.bellman`).

Kept apart from :mod:`rlcore.plots` (the colour scales' module): it only adds the numbers over a
:func:`rlcore.plots.state_map`.
"""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go

from .mdp import FiniteMDP
from .plots import state_map

#: Largest grid side on which the values are written (beyond it a number does not fit its cell).
MAX_WRITTEN_SIDE = 24


def written(values: np.ndarray) -> list[str]:
    """Each value as the cells show it: three significant digits, no exponent below 1,000."""
    out = []
    for v in np.asarray(values, dtype=float):
        a = abs(v)
        out.append("0" if a < 5e-4 else f"{v:.0f}" if a >= 100 else f"{v:.1f}" if a >= 10 else
                   f"{v:.2f}" if a >= 0.1 else f"{v:.3f}")
    return out


def live_value_map(mdp: FiniteMDP, values: np.ndarray, title: str, *, fixed_point: np.ndarray,
                   kinds: np.ndarray | None = None, greedy: np.ndarray | None = None) -> go.Figure:
    """``values`` (``V_k``) on a linear colour range fixed by ``fixed_point`` (the operator's
    limit, V_pi or V*), so a cell's colour means the same number at every sweep; its value
    written in each cell (grids up to :data:`MAX_WRITTEN_SIDE` a side) and its greedy arrows."""
    lo, hi = min(0.0, float(np.min(fixed_point))), max(0.0, float(np.max(fixed_point)))
    fig = state_map(mdp, values, title, kinds=kinds, policy=greedy, scale="linear", zrange=(lo, hi), height=460)
    if mdp.grid_shape is not None and max(mdp.grid_shape) <= MAX_WRITTEN_SIDE:
        on_grid = np.flatnonzero(mdp.coords[:, 0] >= 0)
        size = int(np.clip(260 / max(mdp.grid_shape), 7, 13))
        fig.add_trace(go.Scatter(x=mdp.coords[on_grid, 1], y=mdp.coords[on_grid, 0] + 0.3, mode="text",
                                 text=[written(values)[s] for s in on_grid], textfont=dict(size=size, color="#111"),
                                 hoverinfo="skip", showlegend=False, name="values"))
    return fig
