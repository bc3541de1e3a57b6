"""Plotly building blocks shared by the Chapter 4-5 studies.

* per-state values on a grid maze: a heatmap over ``FiniteMDP.grid_shape`` with walls
  (cells that are not states) left blank, row 0 at the top;
* per-state values on a graph environment (tree, torus): markers at
  ``FiniteMDP.positions`` joined by the edges of the ground-truth state graph;
* panels of such maps (feature maps, eigenvectors), curves with error bands, and 2-D
  scatters of embeddings coloured by a label.

Only data goes in (lists, arrays, the MDP for the layout); nothing is computed here.
"""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from ..graphs import ground_truth_graph
from ..mdp import FiniteMDP

PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")


def grid_matrix(mdp: FiniteMDP, values) -> np.ndarray:
    """``grid_shape`` array with ``values[s]`` at ``coords[s]`` and NaN elsewhere."""
    z = np.full(mdp.grid_shape, np.nan)
    values = np.asarray(values, dtype=float)
    for s, (r, c) in enumerate(mdp.coords):
        if r >= 0:
            z[r, c] = values[s]
    return z


def state_map_traces(mdp: FiniteMDP, values, colorscale: str = "Viridis",
                     showscale: bool = False, name: str = "", centred: bool = False) -> list:
    """Traces drawing ``values`` (one per state) on the MDP's grid or graph layout;
    ``centred`` puts 0 at the middle of the colour scale (signed features)."""
    mid = 0.0 if centred else None
    if mdp.grid_shape is not None and mdp.coords is not None:
        return [go.Heatmap(z=grid_matrix(mdp, values), colorscale=colorscale, showscale=showscale,
                           hoverongaps=False, name=name, zmid=mid,
                           hovertemplate="row %{y}, col %{x}<br>%{z:.4g}<extra></extra>")]
    if mdp.positions is None:
        raise ValueError(f"{mdp.name} has neither a grid nor graph positions to draw on")
    pos = np.asarray(mdp.positions, dtype=float)
    W = ground_truth_graph(mdp).tocoo()
    ex, ey = [], []
    for i, j in zip(W.row, W.col):
        if i < j:
            ex += [pos[i, 0], pos[j, 0], None]
            ey += [pos[i, 1], pos[j, 1], None]
    edges = go.Scatter(x=ex, y=ey, mode="lines", line=dict(color="#bbbbbb", width=1),
                       hoverinfo="skip", showlegend=False)
    nodes = go.Scatter(x=pos[:, 0], y=pos[:, 1], mode="markers", showlegend=False, name=name,
                       text=mdp.state_names(),
                       marker=dict(color=np.asarray(values, dtype=float).tolist(), colorscale=colorscale,
                                   size=8, showscale=showscale, line=dict(width=0), cmid=mid),
                       hovertemplate="node %{text}<br>%{marker.color:.4g}<extra></extra>")
    return [edges, nodes]


def _style_map_axes(fig: go.Figure, mdp: FiniteMDP, n_panels: int) -> None:
    for k in range(1, n_panels + 1):
        suffix = "" if k == 1 else str(k)
        fig.layout[f"xaxis{suffix}"].update(showticklabels=False, showgrid=False, zeroline=False)
        yaxis = fig.layout[f"yaxis{suffix}"]
        yaxis.update(showticklabels=False, showgrid=False, zeroline=False,
                     scaleanchor=f"x{suffix}", scaleratio=1)
        if mdp.grid_shape is not None:
            yaxis.update(autorange="reversed")


def maps_figure(mdp: FiniteMDP, columns, titles, n_cols: int = 3, title: str = "",
                colorscale: str = "RdBu", panel_height: int = 220) -> go.Figure:
    """One state map per entry of ``columns`` (each a per-state signed vector: colours centred
    at 0), in a grid of panels."""
    n = len(columns)
    n_rows = int(np.ceil(n / n_cols))
    fig = make_subplots(rows=n_rows, cols=n_cols, subplot_titles=list(titles),
                        horizontal_spacing=0.03, vertical_spacing=0.08 if n_rows > 1 else 0.1)
    for k, col in enumerate(columns):
        for trace in state_map_traces(mdp, col, colorscale=colorscale, centred=True):
            fig.add_trace(trace, row=k // n_cols + 1, col=k % n_cols + 1)
    _style_map_axes(fig, mdp, n_rows * n_cols)
    fig.update_layout(title=title, height=max(300, panel_height * n_rows + 80),
                      plot_bgcolor="white", margin=dict(l=20, r=20, t=80, b=20))
    return fig


def curves_figure(x, series: dict, x_title: str, y_title: str, title: str = "",
                  log_x: bool = False, log_y: bool = False) -> go.Figure:
    """Lines ``name -> {"y": [...], "err": [...] or None}`` against ``x``, with error bars."""
    fig = go.Figure()
    for k, (name, s) in enumerate(series.items()):
        err = s.get("err")
        fig.add_trace(go.Scatter(
            x=list(s.get("x", x)), y=list(s["y"]), mode="lines+markers", name=name,
            line=dict(color=PALETTE[k % len(PALETTE)]),
            error_y=None if err is None else dict(type="data", array=list(err), visible=True),
        ))
    fig.update_layout(title=title, xaxis_title=x_title, yaxis_title=y_title, plot_bgcolor="white")
    fig.update_xaxes(type="log" if log_x else "linear", gridcolor="#eeeeee")
    fig.update_yaxes(type="log" if log_y else "linear", gridcolor="#eeeeee")
    return fig


def scatter_traces(points, labels, hover=None) -> list:
    """2-D points, one trace per distinct label (legend = labels), in first-seen order."""
    points = np.asarray(points, dtype=float)
    labels = list(labels)
    hover = [str(h) for h in (hover if hover is not None else range(len(labels)))]
    traces = []
    for k, label in enumerate(dict.fromkeys(labels)):
        idx = [i for i, lab in enumerate(labels) if lab == label]
        traces.append(go.Scatter(
            x=points[idx, 0], y=points[idx, 1], mode="markers", name=str(label),
            text=[hover[i] for i in idx],
            marker=dict(size=7, color=PALETTE[k % len(PALETTE)],
                        symbol="diamond" if label == "doorway" else "circle"),
            hovertemplate="%{text}<extra>" + str(label) + "</extra>",
        ))
    return traces
