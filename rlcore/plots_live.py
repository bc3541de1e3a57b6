"""The live-stepping map of Maze & values: ``V_k`` after ``k`` sweeps, each value written in its
cell, with the greedy arrows of ``V_k`` (:mod:`rlcore.bellman`).

Kept apart from :mod:`rlcore.plots` (the colour scales' module): it only adds the numbers over a
:func:`rlcore.plots.state_map`.
"""

from __future__ import annotations

import numpy as np

from . import _lazy as lazy
from .mdp import FiniteMDP
from .plots import FramedFigure, grid_of, player_meta, state_map

go = lazy.module("plotly.graph_objects")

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


#: The greedy action's arrow, by its move (row, col), as the cell writes it.
ARROW_GLYPHS = {(-1, 0): "↑", (0, 1): "→", (1, 0): "↓", (0, -1): "←"}
#: Text on the colour scale's dark part, and on its light part (viridis turns light past 0.55).
ON_DARK, ON_LIGHT, LIGHT_FROM = "#f4f4f4", "#111111", 0.55


def _cell_traces(mdp: FiniteMDP, values: np.ndarray, greedy: np.ndarray, cells: np.ndarray, lo: float,
                 hi: float) -> list[dict]:
    """Four text traces' data: the greedy arrows (none on a goal or a zero row of ``greedy``), then
    the values as written, each on the cells of the scale's dark part then of its light part
    (:data:`LIGHT_FROM`), so that a text's colour reads on its cell."""
    text = written(values)
    actions = np.argmax(greedy, axis=1)
    light = (np.asarray(values, float)[cells] - lo) / ((hi - lo) or 1.0) > LIGHT_FROM
    out = []
    none = mdp.terminal | (np.asarray(greedy).sum(axis=1) == 0)       # a goal, or every action ties
    glyphs = ["" if none[s] else ARROW_GLYPHS.get(tuple(mdp.action_deltas[a]), "") for s, a in enumerate(actions)]
    for offset, label in ((0.08, glyphs), (-0.3, text)):
        for bright in (False, True):
            idx = cells[light == bright]
            out.append(dict(type="scatter", x=mdp.coords[idx, 1].astype(float), y=mdp.coords[idx, 0] + offset,
                            text=[label[s] for s in idx]))
    return out


def writes_cells(mdp: FiniteMDP) -> bool:
    """Whether the live map of ``mdp`` writes values and arrows in its cells and carries its next
    sweeps as frames (grids up to :data:`MAX_WRITTEN_SIDE` a side)."""
    return mdp.grid_shape is not None and bool(mdp.action_deltas) and max(mdp.grid_shape) <= MAX_WRITTEN_SIDE


def live_value_map(mdp: FiniteMDP, frames: list[tuple[int, np.ndarray, np.ndarray]], title, *,
                   fixed_point: np.ndarray, kinds: np.ndarray | None = None, duration_ms: int = 500) -> go.Figure:
    """``V_k`` after ``k`` sweeps, ``frames`` = ``[(k, V_k, greedy of V_k), ...]`` for consecutive k
    (the first is drawn; ``title(k)`` names each): a linear colour range fixed by ``fixed_point``
    (the operator's limit, V_pi or V*), so a colour means the same number at every sweep.  On grids
    up to :data:`MAX_WRITTEN_SIDE` a side each cell writes its value and its greedy arrow (a glyph),
    and the later sweeps are plotly frames that the browser steps through itself (a slider, one
    sweep a tick, and play / pause at ``duration_ms`` a sweep): stepping costs a redraw of a few
    kB, not a round trip to the server.  Larger grids draw the arrows as :func:`rlcore.plots.state_map`
    does and no frames.  About :data:`CELL_PX` a cell."""
    k, values, greedy = frames[0]
    lo, hi = min(0.0, float(np.min(fixed_point))), max(0.0, float(np.max(fixed_point)))
    side = max(mdp.grid_shape) if mdp.grid_shape is not None else 0
    height = int(np.clip(CELL_PX * side + 110, 420, 900))
    if not writes_cells(mdp):
        return state_map(mdp, values, title(k), kinds=kinds, policy=greedy, scale="linear", zrange=(lo, hi),
                         height=height)
    fig = state_map(mdp, values, title(k), kinds=kinds, scale="linear", zrange=(lo, hi), height=height)
    cells = np.flatnonzero(mdp.coords[:, 0] >= 0)
    cell = (height - 110) / side
    sizes = {"arrows": int(np.clip(cell / 2.2, 8, 22)), "values": int(np.clip(cell / 4, 7, 12))}
    for n, trace in enumerate(_cell_traces(mdp, values, greedy, cells, lo, hi)):
        name = "arrows" if n < 2 else "values"
        fig.add_trace(go.Scatter(x=trace["x"], y=trace["y"], text=trace["text"], mode="text", hoverinfo="skip",
                                 showlegend=False, name=name,
                                 textfont=dict(size=sizes[name], color=ON_LIGHT if n % 2 else ON_DARK)))
    if len(frames) == 1:
        return fig
    traces = [i for i, t in enumerate(fig.data) if t.name in ("value", "arrows", "values")]
    plotly_frames = [dict(data=[dict(type="heatmap", z=grid_of(mdp, v)), *_cell_traces(mdp, v, pi, cells, lo, hi)],
                          traces=traces, name=str(f), layout=dict(title=dict(text=title(j))))
                     for f, (j, v, pi) in enumerate(frames)]
    # Stepped by the app's player (rlcore.plots.player_meta); the frames unvalidated (plotly
    # validates each one at length).
    spec = fig.to_dict()
    spec["layout"]["meta"] = player_meta([f"{j} sweeps" for j, _, _ in frames], fps=1000 / duration_ms)
    return FramedFigure(go.Figure(spec, _validate=False), plotly_frames)
