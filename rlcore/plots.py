"""Plotly figures of per-state quantities, shared by the app and the CLI.

Every function takes data (arrays and an MDP for geometry) and returns a
``plotly.graph_objects.Figure``; none computes anything of the thesis.  Grid
environments (``mdp.grid_shape``) are drawn as heatmaps with walls in dark grey and
special cells marked; graph environments (``mdp.positions``) as node-link scatters.
"""

from __future__ import annotations

import base64

import numpy as np
import plotly.graph_objects as go
import scipy.sparse as sp
from plotly.subplots import make_subplots

from .mdp import FiniteMDP

WALL_COLOUR = "#3b3b3b"
COLOURSCALE = "Viridis"
DIVERGING = "RdBu_r"
#: Fixed colours for series that must look the same across panels of one figure
#: (plotly's default colourway would give each panel's traces new colours).
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")


def grid_of(mdp: FiniteMDP, per_state: np.ndarray) -> np.ndarray:
    """Per-state values placed on the grid; walls and non-cell states are NaN."""
    h, w = mdp.grid_shape
    grid = np.full((h, w), np.nan)
    per_state = np.asarray(per_state, dtype=float)
    for s, (r, c) in enumerate(mdp.coords):
        if r >= 0:
            grid[r, c] = per_state[s]
    return grid


def _cell_marks(mdp: FiniteMDP, kinds: np.ndarray | None) -> list[go.Scatter]:
    """Markers for goal (G), danger (X), start (S) and difficult (~) cells."""
    if kinds is None:
        return []
    style = {"G": ("star", "#ffd700", "goal"), "X": ("x", "#ff3030", "danger"),
             "S": ("circle-open", "#ffffff", "start"), "~": ("square-open", "#9fd3ff", "difficult access")}
    traces = []
    for ch, (symbol, colour, name) in style.items():
        idx = np.flatnonzero(kinds == ch)
        if idx.size:
            traces.append(go.Scatter(
                x=mdp.coords[idx, 1], y=mdp.coords[idx, 0], mode="markers", name=name,
                marker=dict(symbol=symbol, size=12 if ch != "~" else 16, color=colour,
                            line=dict(width=2, color=colour)),
                hoverinfo="skip", showlegend=False))
    return traces


def _policy_arrows(mdp: FiniteMDP, policy: np.ndarray) -> go.Scatter:
    """One short segment per non-terminal cell in the direction of its greedy action."""
    xs, ys = [], []
    best = np.argmax(policy, axis=1)
    for s, (r, c) in enumerate(mdp.coords):
        if r < 0 or mdp.terminal[s]:
            continue
        dr, dc = mdp.action_deltas[best[s]]
        xs += [c - 0.3 * dc, c + 0.3 * dc, None]
        ys += [r - 0.3 * dr, r + 0.3 * dr, None]
        xs += [c + 0.3 * dc, c + 0.15 * dc - 0.12 * dr, None]
        ys += [r + 0.3 * dr, r + 0.15 * dr + 0.12 * dc, None]
        xs += [c + 0.3 * dc, c + 0.15 * dc + 0.12 * dr, None]
        ys += [r + 0.3 * dr, r + 0.15 * dr - 0.12 * dc, None]
    return go.Scatter(x=xs, y=ys, mode="lines", line=dict(color="white", width=2),
                      hoverinfo="skip", showlegend=False, name="greedy policy")


def grid_traces(mdp: FiniteMDP, per_state: np.ndarray, *, kinds: np.ndarray | None = None,
                policy: np.ndarray | None = None, colourscale: str = COLOURSCALE,
                zmid: float | None = None, showscale: bool = True, zrange=None,
                highlight: list[int] | None = None, colorbar_x: float | None = None,
                clickable: bool = False) -> list:
    """The traces of one grid panel: walls, the value heatmap, marks, arrows, highlights.

    ``clickable`` adds a nearly transparent marker on every cell, carrying its state in
    ``customdata``: heatmaps report no point selections, markers do.
    """
    h, w = mdp.grid_shape
    grid = grid_of(mdp, per_state)
    labels = np.full((h, w), "", dtype=object)
    for s, (r, c) in enumerate(mdp.coords):
        if r >= 0:
            labels[r, c] = f"state {s} {mdp.labels[s] if mdp.labels else ''}"
    walls = np.where(np.isnan(grid), 1.0, np.nan)
    traces = [go.Heatmap(z=walls, colorscale=[[0, WALL_COLOUR], [1, WALL_COLOUR]], showscale=False,
                         hoverinfo="skip", name="walls")]
    zmin, zmax = (None, None) if zrange is None else zrange
    colorbar = dict(len=0.9) if colorbar_x is None else dict(len=0.9, x=colorbar_x)
    traces.append(go.Heatmap(z=grid, colorscale=colourscale, zmid=zmid, zmin=zmin, zmax=zmax,
                             showscale=showscale, colorbar=colorbar, customdata=labels,
                             hovertemplate="%{customdata}<br>row %{y}, col %{x}<br>%{z:.4g}<extra></extra>",
                             name="value"))
    traces += _cell_marks(mdp, kinds)
    if policy is not None and mdp.action_deltas:
        traces.append(_policy_arrows(mdp, policy))
    if clickable:
        cells = np.flatnonzero(mdp.coords[:, 0] >= 0)
        traces.append(go.Scatter(x=mdp.coords[cells, 1], y=mdp.coords[cells, 0], mode="markers",
                                 customdata=cells, marker=dict(symbol="square", size=18, opacity=0.01),
                                 hoverinfo="none", showlegend=False, name="cells"))
    if highlight:
        idx = [s for s in highlight if mdp.coords[s, 0] >= 0]
        traces.append(go.Scatter(x=mdp.coords[idx, 1], y=mdp.coords[idx, 0], mode="markers",
                                 marker=dict(symbol="square-open", size=22, color="#ff00ff", line=dict(width=3)),
                                 hoverinfo="skip", showlegend=False, name="selected"))
    return traces


def graph_traces(mdp: FiniteMDP, per_state: np.ndarray, *, colourscale: str = COLOURSCALE,
                 zmid: float | None = None, showscale: bool = True, zrange=None,
                 highlight: list[int] | None = None, colorbar_x: float | None = None) -> list:
    """Node-link traces for a graph environment drawn at ``mdp.positions``."""
    pos = mdp.positions
    moves = sum(p for p in mdp.P)
    edges = sp.triu(moves + moves.T, k=1).tocoo()
    xs, ys = [], []
    for i, j in zip(edges.row, edges.col):
        xs += [pos[i, 0], pos[j, 0], None]
        ys += [pos[i, 1], pos[j, 1], None]
    zmin, zmax = (None, None) if zrange is None else zrange
    colorbar = dict(len=0.9) if colorbar_x is None else dict(len=0.9, x=colorbar_x)
    traces = [
        go.Scatter(x=xs, y=ys, mode="lines", line=dict(color="#bbbbbb", width=1), hoverinfo="skip",
                   showlegend=False),
        go.Scatter(x=pos[:, 0], y=pos[:, 1], mode="markers", text=mdp.state_names(),
                   marker=dict(size=11, color=np.asarray(per_state, float), colorscale=colourscale,
                               cmid=zmid, cmin=zmin, cmax=zmax, showscale=showscale, colorbar=colorbar,
                               line=dict(width=0.5, color="#333")),
                   hovertemplate="%{text}<br>%{marker.color:.4g}<extra></extra>", showlegend=False),
    ]
    if highlight:
        traces.append(go.Scatter(x=pos[highlight, 0], y=pos[highlight, 1], mode="markers",
                                 marker=dict(symbol="circle-open", size=20, color="#ff00ff", line=dict(width=3)),
                                 hoverinfo="skip", showlegend=False))
    return traces


def state_traces(mdp: FiniteMDP, per_state: np.ndarray, **kwargs) -> list:
    """Grid traces for grid environments, node-link traces otherwise."""
    if mdp.grid_shape is not None:
        return grid_traces(mdp, per_state, **kwargs)
    kwargs.pop("kinds", None)
    kwargs.pop("policy", None)
    return graph_traces(mdp, per_state, **kwargs)


def _style_axes(fig: go.Figure, mdp: FiniteMDP, n_panels: int, rows: int = 1) -> None:
    grid = mdp.grid_shape is not None
    for k in range(1, n_panels + 1):
        suffix = "" if k == 1 else str(k)
        fig.layout[f"xaxis{suffix}"].update(showgrid=False, zeroline=False, showticklabels=False,
                                            constrain="domain")
        fig.layout[f"yaxis{suffix}"].update(showgrid=False, zeroline=False, showticklabels=False,
                                            autorange="reversed" if grid else True,
                                            scaleanchor=f"x{suffix}", constrain="domain")


def state_map(mdp: FiniteMDP, per_state: np.ndarray, title: str = "", height: int = 420, **kwargs) -> go.Figure:
    """One panel of a per-state quantity (value, feature, error)."""
    fig = go.Figure(state_traces(mdp, per_state, **kwargs))
    fig.update_layout(title=title, height=height, margin=dict(l=10, r=10, t=40, b=10),
                      plot_bgcolor="white")
    _style_axes(fig, mdp, 1)
    return fig


def state_maps(mdp: FiniteMDP, panels: list[tuple[str, np.ndarray]], cols: int | None = None,
               height: int | None = None, shared_scale: bool = False, title: str = "",
               colourbars: bool = True, **kwargs) -> go.Figure:
    """Several panels side by side (a gallery when ``cols`` < number of panels).

    ``title`` is one title over the whole gallery; ``colourbars=False`` draws none (for
    panels on their own scales, such as signed eigenvectors where the pattern matters).
    """
    n = len(panels)
    cols = cols or n
    rows = -(-n // cols)
    fig = make_subplots(rows=rows, cols=cols, subplot_titles=[t for t, _ in panels],
                        horizontal_spacing=0.03, vertical_spacing=0.06)
    zrange = None
    if shared_scale:
        allv = np.concatenate([np.asarray(v, float) for _, v in panels])
        zrange = (float(np.nanmin(allv)), float(np.nanmax(allv)))
    for k, (_, values) in enumerate(panels):
        r, c = divmod(k, cols)
        show = colourbars and ((not shared_scale and rows == 1) or k == n - 1)
        cb_x = (c + 1) / cols - 0.01 if show and not shared_scale else None
        for trace in state_traces(mdp, values, showscale=show, zrange=zrange, colorbar_x=cb_x, **kwargs):
            fig.add_trace(trace, row=r + 1, col=c + 1)
    fig.update_layout(height=height or 320 * rows, margin=dict(l=10, r=10, t=80 if title else 40, b=10),
                      plot_bgcolor="white")
    if title:
        fig.update_layout(title=title)
    _style_axes(fig, mdp, rows * cols, rows)
    return fig


def curves(x, series: dict[str, np.ndarray], title: str, xlabel: str, ylabel: str,
           log_y: bool = False, errors: dict[str, np.ndarray] | None = None,
           log_x: bool = False, palette: tuple[str, ...] | None = None) -> go.Figure:
    """Line plot of named series over a shared x (optionally with error bars).

    ``palette`` fixes the colour of the k-th series (cycling), so the traces keep their
    colours when moved into panels of another figure."""
    fig = go.Figure()
    for k, (name, y) in enumerate(series.items()):
        err = None if errors is None or name not in errors else dict(type="data", array=np.asarray(errors[name]))
        line = None if palette is None else dict(color=palette[k % len(palette)])
        fig.add_trace(go.Scatter(x=list(x), y=np.asarray(y, float), mode="lines+markers", name=name,
                                 error_y=err, line=line))
    fig.update_layout(title=title, xaxis_title=xlabel, yaxis_title=ylabel, height=380,
                      margin=dict(l=10, r=10, t=40, b=10))
    if log_y:
        fig.update_yaxes(type="log")
    if log_x:
        fig.update_xaxes(type="log")
    return fig


def embedding_scatter(points: np.ndarray, colour, names: list[str], title: str,
                      categorical: bool = False, highlight: list[int] | None = None,
                      palette: tuple[str, ...] | None = None) -> go.Figure:
    """2-D scatter of an embedding (PCA) coloured by value or by a category (rooms).

    ``palette`` fixes the colour of the k-th category in first-seen order (cycling), so
    several scatters of the same categories share their colours."""
    fig = go.Figure()
    if categorical:
        colour = np.asarray(colour)
        for k, cat in enumerate(dict.fromkeys(colour.tolist())):
            idx = np.flatnonzero(colour == cat)
            marker = dict(size=9) if palette is None else dict(size=9, color=palette[k % len(palette)])
            fig.add_trace(go.Scatter(x=points[idx, 0], y=points[idx, 1], mode="markers", name=str(cat),
                                     text=[names[i] for i in idx], customdata=idx,
                                     hovertemplate="%{text}<extra>%{fullData.name}</extra>",
                                     marker=marker))
    else:
        fig.add_trace(go.Scatter(x=points[:, 0], y=points[:, 1], mode="markers", text=names,
                                 customdata=np.arange(len(names)),
                                 marker=dict(size=9, color=np.asarray(colour, float), colorscale=COLOURSCALE,
                                             showscale=True), showlegend=False,
                                 hovertemplate="%{text}<br>%{marker.color:.4g}<extra></extra>"))
    if highlight:
        fig.add_trace(go.Scatter(x=points[highlight, 0], y=points[highlight, 1], mode="markers",
                                 marker=dict(symbol="circle-open", size=18, color="#ff00ff", line=dict(width=3)),
                                 hoverinfo="skip", showlegend=False))
    fig.update_layout(title=title, xaxis_title="PC 1", yaxis_title="PC 2", height=420,
                      margin=dict(l=10, r=10, t=40, b=10))
    return fig


def animated_state_maps(mdp: FiniteMDP, values: np.ndarray, titles: list[str], frame_labels: list[str],
                        paths: list[np.ndarray] | None = None, marked: np.ndarray | None = None,
                        zrange=None, duration_ms: int = 120, kinds: np.ndarray | None = None,
                        height: int = 520, start: int = 0) -> go.Figure:
    """Panels of per-state values (``values[f, panel, s]``) animated client-side by plotly.

    ``paths[f]`` (states) is drawn as a line over every panel in frame ``f``;
    ``marked[f]`` puts a ★ in the slider label of frames where a reward arrived.  One colour
    scale for every panel and frame (``zrange``, default the values' range; ``(v, v + 1)``
    when they are all ``v``).  The controls run in the browser, without a server round trip:
    play (``duration_ms`` per frame), pause, reset, one frame back / forward, and the slider.
    Plotly has no relative "next frame", so each frame's layout carries the buttons whose
    targets are its neighbours: showing frame ``f`` (by any control) re-aims them.  The figure
    opens on frame ``start``; reset goes to frame 0.
    """
    n_frames, n_panels, _ = values.shape
    if zrange is None:
        zrange = (float(np.nanmin(values)), float(np.nanmax(values)))
    if not zrange[1] > zrange[0]:
        zrange = (zrange[0], zrange[0] + 1.0)
    fig = make_subplots(rows=1, cols=n_panels, subplot_titles=titles, horizontal_spacing=0.03)
    cells = np.flatnonzero(mdp.coords[:, 0] >= 0)
    rows, cols = mdp.coords[cells, 0], mdp.coords[cells, 1]

    def grids(f):
        out = np.full((n_panels, *mdp.grid_shape), np.nan, dtype=np.float32)
        out[:, rows, cols] = values[f][:, cells]
        return out

    def path_xy(f):
        if paths is None:
            return np.zeros(0), np.zeros(0)
        on_grid = [s for s in paths[f] if mdp.coords[s, 0] >= 0]
        return mdp.coords[on_grid, 1], mdp.coords[on_grid, 0]

    for p in range(n_panels):
        for trace in grid_traces(mdp, values[start, p], kinds=kinds, zrange=zrange, showscale=p == n_panels - 1):
            fig.add_trace(trace, row=1, col=p + 1)
        x, y = path_xy(start)
        fig.add_trace(go.Scatter(x=x, y=y, mode="lines+markers", line=dict(color="#ff4fd8", width=3),
                                 marker=dict(size=5), hoverinfo="skip", showlegend=False, name="trajectory"),
                      row=1, col=p + 1)
    per_panel = len(fig.data) // n_panels
    value_idx = [p * per_panel + 1 for p in range(n_panels)]
    path_idx = [p * per_panel + per_panel - 1 for p in range(n_panels)]

    def show(f):
        return [[str(f)], dict(mode="immediate", frame=dict(duration=0, redraw=True), transition=dict(duration=0))]

    def play_from(f, opening):
        # "fromcurrent" needs a frame shown by an animation; the opening frame is not, so
        # the opening layout lists the frames after it (every frame's layout plays on).
        return [str(g) for g in range(f + 1, n_frames)] if opening and start > 0 else None

    def controls(f, opening=False):
        button = dict(type="buttons", direction="left", x=0.0, y=-0.02, xanchor="left", yanchor="top",
                      pad=dict(t=0, r=4), showactive=False)
        return [dict(button, buttons=[
            dict(label="|◀ reset", method="animate", args=show(0)),
            dict(label="◀ step", method="animate", args=show(max(f - 1, 0))),
            dict(label="▶ play", method="animate",
                 args=[play_from(f, opening), dict(frame=dict(duration=duration_ms, redraw=True),
                                                   transition=dict(duration=0), fromcurrent=True, mode="immediate")]),
            dict(label="❚❚ pause", method="animate",
                 args=[[None], dict(mode="immediate", frame=dict(duration=0, redraw=False),
                                    transition=dict(duration=0))]),
            dict(label="step ▶", method="animate", args=show(min(f + 1, n_frames - 1))),
        ])]

    # Frames as plain dicts of float32 arrays, base64-encoded as plotly's own validation would
    # (plotly.js typed arrays): validating hundreds of frames would take seconds, and JSON-encoding
    # raw arrays as lists as long.
    frames = []
    for f in range(n_frames):
        z = grids(f)
        x, y = path_xy(f)
        data = [dict(type="heatmap", z=typed_array(z[p])) for p in range(n_panels)]
        xy = dict(x=typed_array(x.astype(np.int32)), y=typed_array(y.astype(np.int32)))
        data += [dict(type="scatter", **xy) for _ in range(n_panels)]
        frames.append(dict(data=data, traces=value_idx + path_idx, name=str(f),
                           layout=dict(updatemenus=controls(f))))
    star = set(np.asarray(marked if marked is not None else [], dtype=int).tolist())
    steps = [dict(method="animate", label=("★ " if f in star else "") + frame_labels[f], args=show(f))
             for f in range(n_frames)]
    fig.update_layout(
        height=height, margin=dict(l=10, r=10, t=60, b=130), plot_bgcolor="white",
        updatemenus=controls(start, opening=True),
        sliders=[dict(active=start, steps=steps, x=0.0, y=-0.12, len=1.0, xanchor="left", yanchor="top",
                      currentvalue=dict(prefix="frame: ", xanchor="left", font=dict(size=14, color="#262730")),
                      pad=dict(t=30, b=0), ticklen=0, minorticklen=0, tickcolor="rgba(0,0,0,0)",
                      font=dict(color="rgba(0,0,0,0)"))],
    )
    _style_axes(fig, mdp, n_panels)
    return FramedFigure(fig, frames)


class FramedFigure(go.Figure):
    """A figure whose animation frames are kept as plain, unvalidated dicts.

    ``to_dict`` (what ``plotly.io.to_json`` and ``st.plotly_chart`` read) adds them to the
    validated data and layout; ``fig.frames`` stays empty.
    """

    def __init__(self, figure: go.Figure, frames: list[dict]):
        super().__init__(figure.to_dict(), _validate=False)      # validated once already
        self._raw_frames = frames

    def to_dict(self) -> dict:
        out = super().to_dict()
        out["frames"] = self._raw_frames
        return out


def typed_array(array: np.ndarray) -> dict:
    """A float32 / int32 array as a plotly.js typed-array spec (base64), as plotly encodes validated arrays."""
    array = np.ascontiguousarray(array)
    code = {np.dtype(np.float32): "f4", np.dtype(np.int32): "i4", np.dtype(np.float64): "f8"}[array.dtype]
    spec = {"dtype": code, "bdata": base64.b64encode(array.tobytes()).decode("ascii")}
    if array.ndim > 1:
        spec["shape"] = ", ".join(str(n) for n in array.shape)
    return spec
