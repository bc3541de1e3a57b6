"""A state map as one SVG picture, drawn without plotly.js: the landing page's map.

A fresh browser tab fetches and compiles plotly.js (the app's cartesian bundle, 1.5 MB; 4.7 MB
for Streamlit's own) before it can draw its first chart: 0.5-2 s on this 2-core machine.  A
picture shows with the page's text.
It draws what :func:`rlcore.plots.state_map` draws, minus the hover: the cells in the same
colours (:func:`rlcore.plots.colour_mapping` on Viridis, or the diverging scale centred at 0
for a signed quantity, in :data:`rlcore.plots.COLOUR_LEVELS` steps, one pixel per cell of an embedded PNG scaled up without smoothing), walls in
:data:`rlcore.plots.WALL_COLOUR`, the cell marks of :data:`rlcore.plots.MARK_STYLE` as
vectors, and the colour bar below with the same ticks.  Graph environments are drawn as
node-link pictures at ``mdp.positions``.

No Streamlit here; the app shows the string with ``st.image``.
"""

from __future__ import annotations

import base64
import io
from html import escape

import numpy as np

from .mdp import FiniteMDP
from .plots import (MARK_FRACTION, MARK_STYLE, WALL_COLOUR, colour_levels, colour_mapping, colour_table, colourscale_of,
                    graph_edges, grid_of, hex_rgb, nice_ticks, plain_number)

#: Pixels above the map for its title, and below it for the colour bar and its labels.
TITLE_PX, BAR_PX = 28, 44
#: The colour bar's thickness and its share of the map's width (as the plotly maps' bar).
BAR_THICKNESS, BAR_LENGTH = 12, 0.9
#: Stops of the colour bar's gradient (linear interpolation between them is invisible).
BAR_STOPS = 16
NODE_RADIUS = 6
#: A generous width of one character of the 16 px title, so that the picture never cuts it.
TITLE_CHAR_PX = 8.5
#: Text in a mid grey that reads on the light and the dark theme's backgrounds (the picture has none of its own).
FONT = "font-family='Source Sans Pro, sans-serif' fill='#808495'"


def _table(mapping: dict) -> np.ndarray:
    """The colour steps of ``mapping``'s scale: diverging for a signed quantity, Viridis otherwise."""
    return colour_table(colourscale=colourscale_of(mapping))


def _hex(rgb) -> str:
    return "#%02x%02x%02x" % tuple(int(c) for c in rgb)


def _png_data_uri(levels: np.ndarray, wall: np.ndarray, table: np.ndarray) -> str:
    """One pixel per cell: its colour level (a row of ``table``), or wall grey; a palette PNG as a data URI."""
    from PIL import Image

    wall_index = len(table)
    pixels = np.where(wall, wall_index, levels).astype(np.uint8)
    palette = np.vstack([table, [hex_rgb(WALL_COLOUR)]]).astype(np.uint8)
    image = Image.fromarray(pixels, mode="P")
    image.putpalette(palette.ravel().tolist())
    buffer = io.BytesIO()
    image.save(buffer, "PNG")
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def _star(cx: float, cy: float, radius: float) -> str:
    """A five-pointed star's polygon points, one point up, inner radius 0.45 of the outer."""
    angles = -np.pi / 2 + np.arange(10) * np.pi / 5
    r = np.where(np.arange(10) % 2 == 0, radius, 0.45 * radius)
    return " ".join(f"{cx + a:.1f},{cy + b:.1f}" for a, b in zip(r * np.cos(angles), r * np.sin(angles)))


def _mark(ch: str, cx: float, cy: float, cell: float) -> str:
    """The SVG of one cell mark: goal star, danger cross, start ring, difficult-access square."""
    _, colour, _ = MARK_STYLE[ch]
    half = max(MARK_FRACTION[ch] * cell, 5) / 2
    if ch == "G":
        return f"<polygon points='{_star(cx, cy, half)}' fill='{colour}' stroke='#5a4a00' stroke-width='1'/>"
    if ch == "X":
        return (f"<path d='M{cx - half:.1f},{cy - half:.1f}L{cx + half:.1f},{cy + half:.1f}M{cx - half:.1f},"
                f"{cy + half:.1f}L{cx + half:.1f},{cy - half:.1f}' stroke='{colour}' stroke-width='1.5'/>")
    if ch == "S":
        return f"<circle cx='{cx:.1f}' cy='{cy:.1f}' r='{half:.1f}' fill='none' stroke='{colour}' stroke-width='1.5'/>"
    return (f"<rect x='{cx - half:.1f}' y='{cy - half:.1f}' width='{2 * half:.1f}' height='{2 * half:.1f}' "
            f"fill='none' stroke='{colour}' stroke-width='1.5'/>")


def _colour_bar(mapping: dict, x0: float, y0: float, length: float) -> list[str]:
    """The horizontal colour bar from ``(x0, y0)``, ``length`` wide, its ticks labelled below."""
    table = _table(mapping)
    stops = "".join(f"<stop offset='{u:.3f}' stop-color='{_hex(table[round(u * (len(table) - 1))])}'/>"
                    for u in np.linspace(0.0, 1.0, BAR_STOPS))
    lo, hi = mapping["zmin"], mapping["zmax"]
    if mapping["tickvals"] is None:
        ticks = nice_ticks(lo, hi)
        tickvals, ticktext = ticks, [plain_number(t) for t in ticks]
    else:
        tickvals, ticktext = mapping["tickvals"], mapping["ticktext"]
    out = [f"<defs><linearGradient id='bar'>{stops}</linearGradient></defs>",
           f"<rect x='{x0:.1f}' y='{y0:.1f}' width='{length:.1f}' height='{BAR_THICKNESS}' fill='url(#bar)'/>"]
    for value, label in zip(tickvals, ticktext):
        x = x0 + length * (value - lo) / (hi - lo) if hi > lo else x0 + length / 2
        out.append(f"<line x1='{x:.1f}' x2='{x:.1f}' y1='{y0 + BAR_THICKNESS:.1f}' y2='{y0 + BAR_THICKNESS + 4:.1f}' "
                   f"stroke='#808495'/><text x='{x:.1f}' y='{y0 + BAR_THICKNESS + 17:.1f}' font-size='11' "
                   f"text-anchor='middle' {FONT}>{escape(label)}</text>")
    return out


def _grid_body(mdp: FiniteMDP, mapping: dict, kinds, top: float, width: int, height: int) -> tuple[list[str], float]:
    """The grid's cells and marks in a ``width x height`` box from ``top``; and its width drawn."""
    h, w = mdp.grid_shape
    cell = min(width / w, height / h)
    z = grid_of(mdp, mapping["z"])                       # NaN off the cells: walls
    levels = colour_levels(z, (mapping["zmin"], mapping["zmax"]))
    body = [f"<image x='0' y='{top}' width='{w * cell:.1f}' height='{h * cell:.1f}' preserveAspectRatio='none' "
            f"style='image-rendering:pixelated' href='{_png_data_uri(levels, np.isnan(z), _table(mapping))}'/>"]
    if kinds is not None:
        for s in np.flatnonzero(mdp.coords[:, 0] >= 0):
            if kinds[s] in MARK_STYLE:
                r, c = mdp.coords[s]
                body.append(_mark(kinds[s], (c + 0.5) * cell, top + (r + 0.5) * cell, cell))
    return body, w * cell


def _graph_body(mdp: FiniteMDP, mapping: dict, top: float, width: int, height: int) -> tuple[list[str], float]:
    """Edges and coloured nodes at ``mdp.positions``, fitted into the box; and its width drawn."""
    pos = np.asarray(mdp.positions, dtype=float)
    span = np.maximum(pos.max(axis=0) - pos.min(axis=0), 1e-12)
    inner = np.array([width, height], dtype=float) - 2 * NODE_RADIUS - 2
    scale = float(np.min(inner / span))
    # y grows upwards in the plotly maps, downwards in SVG
    xy = np.c_[(pos[:, 0] - pos[:, 0].min()) * scale, (pos[:, 1].max() - pos[:, 1]) * scale] + NODE_RADIUS + 1
    xy[:, 1] += top
    path = "".join(f"M{xy[i, 0]:.1f},{xy[i, 1]:.1f}L{xy[j, 0]:.1f},{xy[j, 1]:.1f}" for i, j in zip(*graph_edges(mdp)))
    table = _table(mapping)
    levels = colour_levels(mapping["z"], (mapping["zmin"], mapping["zmax"]))
    body = [f"<path d='{path}' stroke='#bbbbbb' stroke-width='1' fill='none'/>"]
    body += [f"<circle cx='{x:.1f}' cy='{y:.1f}' r='{NODE_RADIUS}' fill='{_hex(table[k])}' stroke='#333' "
             f"stroke-width='0.5'/>" for (x, y), k in zip(xy, levels)]
    return body, span[0] * scale + 2 * NODE_RADIUS + 2


def state_map_svg(mdp: FiniteMDP, per_state: np.ndarray, title: str = "", *, kinds: np.ndarray | None = None,
                  scale: str = "linear", width: int = 560, height: int = 320) -> str:
    """An SVG document ``height`` pixels high: ``title``, the map of ``per_state`` (coloured by
    ``colour_mapping(per_state, scale=scale)``) at most ``width`` wide, its colour bar; the
    picture is wider than the map when its title needs it."""
    mapping = colour_mapping(per_state, scale=scale)
    top = TITLE_PX if title else 4
    box = height - top - BAR_PX
    if mdp.grid_shape is not None:
        body, drawn = _grid_body(mdp, mapping, kinds, top, width, box)
    else:
        body, drawn = _graph_body(mdp, mapping, top, width, box)
    drawn = max(drawn, 200.0)       # room for the colour bar's labels under a narrow map
    length = BAR_LENGTH * drawn
    bar = _colour_bar(mapping, (drawn - length) / 2, height - BAR_PX + 8, length)
    heading = f"<text x='0' y='18' font-size='16' {FONT}>{escape(title)}</text>" if title else ""
    full = max(drawn, TITLE_CHAR_PX * len(title))
    return (f"<svg xmlns='http://www.w3.org/2000/svg' width='{full:.0f}' height='{height}' "
            f"viewBox='0 0 {full:.0f} {height}'>{heading}{''.join(body)}{''.join(bar)}</svg>")
