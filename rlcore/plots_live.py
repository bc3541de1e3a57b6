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
#: A cell's size (px) on the live map, up to its largest height.
CELL_PX = 46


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
    written at the top of each cell (grids up to :data:`MAX_WRITTEN_SIDE` a side; dark on the
    scale's light half, light on its dark half) and its greedy arrows.  Drawn about
    :data:`CELL_PX` a cell, so that a number and an arrow fit side by side."""
    lo, hi = min(0.0, float(np.min(fixed_point))), max(0.0, float(np.max(fixed_point)))
    side = max(mdp.grid_shape) if mdp.grid_shape is not None else 0
    height = int(np.clip(CELL_PX * side + 110, 420, 900))
    fig = state_map(mdp, values, title, kinds=kinds, policy=greedy, scale="linear", zrange=(lo, hi), height=height)
    if mdp.grid_shape is not None and side <= MAX_WRITTEN_SIDE:
        on_grid = np.flatnonzero(mdp.coords[:, 0] >= 0)
        cell = (height - 110) / side
        text = written(values)
        light = (np.asarray(values, float) - lo) / ((hi - lo) or 1.0) > 0.55       # viridis turns light there
        for bright in (False, True):
            idx = on_grid[light[on_grid] == bright]
            fig.add_trace(go.Scatter(x=mdp.coords[idx, 1], y=mdp.coords[idx, 0] - 0.3, mode="text",
                                     text=[text[s] for s in idx], hoverinfo="skip", showlegend=False,
                                     textfont=dict(size=int(np.clip(cell / 4, 7, 12)),
                                                   color="#111" if bright else "#f4f4f4"), name="values"))
    return fig
