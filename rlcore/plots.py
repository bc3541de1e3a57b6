"""Plotly figures of per-state quantities, shared by the app and the CLI.

Every function takes data (arrays and an MDP for geometry) and returns a
``plotly.graph_objects.Figure``; none computes anything of the thesis.  Grid
environments (``mdp.grid_shape``) are drawn as heatmaps with walls in dark grey and
special cells marked; graph environments (``mdp.positions``) as node-link scatters.

Colour conventions, the same on every page:

* a quantity that is constant to ``CONSTANT_TOL`` is drawn in one colour (round-off
  of 1e-16 is not stretched over the whole scale);
* values on ``"linear"``, ``"log"`` (symmetric log) or ``"quantile"`` (``VALUE_SCALES``):
  the random policy's value spans four decades;
* a signed quantity (one with a negative value: errors, basis functions, a fit's
  undershoot, a maze with danger cells) is drawn on a diverging scale centred at 0 whatever
  the scale named (``is_signed``): linear, symmetric log or signed rank, so a cell of
  V = -2.5 is blue, never the colour of 0; only a non-negative quantity gets the sequential
  Viridis, from its minimum up (``"diverging"`` asks for the centred scale outright);
* lines: one fixed colour per registered method (``method_colour``), other series a
  colour-blind-safe palette, then dashes (``line_style``);
* log axes labelled as powers of ten; plotly's toolbar gets a row of its own above
  the title (``_finish``), so it never covers it.
"""

from __future__ import annotations

import base64
import functools

import numpy as np

from . import _lazy as lazy
from .mdp import FiniteMDP

WALL_COLOUR = "#3b3b3b"
COLOURSCALE = "Viridis"
DIVERGING = "RdBu_r"
#: Colour-blind-safe qualitative palette (Okabe & Ito 2008), its yellow replaced by
#: grey, which reads better as a line on white, and its black by Paul Tol's teal, which
#: reads on the dark theme's background too.  Fixed colours also keep a series the
#: same across panels of one figure (plotly's colourway would give each panel new ones).
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#E69F00", "#CC79A7", "#56B4E9", "#44AA99", "#999999")
#: After the palette's colours, the dashes: ``len(PALETTE) * len(DASHES)`` distinct lines.
DASHES = ("solid", "dash", "dot", "dashdot")
#: One colour per registered representation method, the same on every plot.  Okabe-Ito
#: first (the most compared pair, PVF and node2vec, opposite: blue and vermillion; Tol's teal
#: for Okabe-Ito's black, unreadable on the dark theme), then four of Paul Tol's colour-blind-safe
#: "muted" colours (wine #882255 and indigo #332288 lightened to #B8336A and #6F5FC7 for the dark theme).
METHOD_COLOURS = {
    "pvf": "#0072B2", "node2vec": "#D55E00", "krylov": "#009E73", "graphwave": "#E69F00",
    "sr": "#CC79A7", "bebf": "#56B4E9", "onehot": "#44AA99", "random": "#999999",
    "state2vec": "#B8336A", "struc2vec": "#999933", "vgae": "#6F5FC7", "netmf": "#AA4499",
}
#: Spread below which a quantity counts as constant, relative to max(1, its magnitude).
CONSTANT_TOL = 1e-9
#: Named colour scales for values; ``"diverging"`` is for signed quantities.
from .views import VALUE_SCALES  # noqa: E402  (declared with the views that offer them)

go = lazy.module("plotly.graph_objects")
sp = lazy.module("scipy.sparse")
make_subplots = lazy.function("plotly.subplots", "make_subplots")
#: Decades the symmetric-log scale shows below the largest magnitude (linear below that).
LOG_DECADES = 4
#: An MSE this far below the largest on a curve is an exact fit up to round-off.
EXACT_FIT_REL = 1e-12
#: Above this many points a curve is a line without markers, its errors a band.
DENSE_POINTS = 40
#: Pixels kept free above a figure's title for plotly's toolbar (one row of buttons).
TOOLBAR_PX = 30
TITLE_PX = 26
#: Toolbar buttons that matter little here; fewer buttons keep the toolbar on one row
#: over a narrow column.
TOOLBAR_REMOVE = ("zoomIn2d", "zoomOut2d", "autoScale2d", "lasso2d", "select2d")
#: Cell marks: symbol, colour, name; drawn over the policy arrows.
MARK_STYLE = {"G": ("star", "#ffd700", "goal"), "X": ("x", "#ff3030", "danger"),
              "S": ("circle-open", "#ffffff", "start"), "~": ("square-open", "#9fd3ff", "difficult access")}


def method_colour(name: str) -> str:
    """The fixed colour of a registered method (grey-blue for an unregistered name)."""
    return METHOD_COLOURS.get(name, "#5f7f9f")


def line_style(k: int) -> dict:
    """Colour and dash of the ``k``-th of many lines: the palette's colours, then dashes."""
    return dict(color=PALETTE[k % len(PALETTE)], dash=DASHES[(k // len(PALETTE)) % len(DASHES)])


def hex_rgb(colour: str) -> tuple[int, int, int]:
    """``#rrggbb`` as its three 0-255 channels."""
    r, g, b = (int(colour[i:i + 2], 16) for i in (1, 3, 5))
    return r, g, b


def _rgba(colour: str, alpha: float) -> str:
    """``#rrggbb`` as a plotly ``rgba(...)`` string with the given opacity."""
    r, g, b = hex_rgb(colour)
    return f"rgba({r},{g},{b},{alpha})"


def plain_number(x: float) -> str:
    """A tick label as a plain number: 0.001, 45, 1e-05 (never plotly's 1m or 10μ)."""
    return f"{x:.3g}"


def _finite(a) -> np.ndarray:
    a = np.asarray(a, dtype=float).ravel()
    return a[np.isfinite(a)]


def is_constant(values, tol: float = CONSTANT_TOL) -> bool:
    """Whether the finite entries of ``values`` agree to ``tol * max(1, max |v|)``."""
    v = _finite(values)
    return v.size == 0 or float(v.max() - v.min()) <= tol * max(1.0, float(np.abs(v).max()))


def is_signed(values, tol: float = CONSTANT_TOL) -> bool:
    """Whether ``values`` has a negative finite entry beyond round-off (below ``-tol * max(1, max |v|)``):
    a quantity whose sign a colour scale must show."""
    v = _finite(values)
    return v.size > 0 and float(v.min()) < -tol * max(1.0, float(np.abs(v).max()))


def _symlog(x, c: float):
    """Symmetric log, sign(x) log10(1 + |x|/c): logarithmic above ``c``, linear below."""
    x = np.asarray(x, dtype=float)
    return np.sign(x) * np.log10(1.0 + np.abs(x) / c)


def colour_mapping(values, *, scale: str = "linear", reference=None, zrange=None, signed: bool | None = None) -> dict:
    """How ``values`` are coloured: ``z`` (what the colour scale sees), ``zmin``, ``zmax``,
    the colourbar's ``tickvals`` / ``ticktext`` (in the values' own units) and ``signed``:
    whether the range is centred at 0, for a diverging colour scale (:func:`colourscale_of`).

    ``reference`` (default ``values``) sets the range, so panels that pass the same
    reference (true and fitted V) share one scale; ``zrange`` fixes the range.
    A constant quantity (``is_constant``) is drawn in one colour: ``z`` is its mean and
    the range is widened around it.  ``"diverging"`` is symmetric about 0.

    ``signed`` (default: whether ``values``, ``reference`` or ``zrange`` go below 0,
    :func:`is_signed`) centres every scale at 0: ``"linear"`` as ``"diverging"``, ``"log"``
    the symmetric log on ``[-m, m]``, ``"quantile"`` the rank among the negative values on
    ``[-1, 0)`` and among the positive ones on ``(0, 1]``.  So 0 is the scale's middle colour
    and a negative value is never painted as 0 (on a range clipped at 0 it was).
    """
    if scale not in VALUE_SCALES + ("diverging",):
        raise ValueError(f"unknown colour scale {scale!r}; one of {VALUE_SCALES + ('diverging',)}")
    values = np.asarray(values, dtype=float)
    if signed is None:
        signed = scale == "diverging" or is_signed(values) or (reference is not None and is_signed(reference)) \
            or (zrange is not None and is_signed(np.asarray(zrange, dtype=float)))
    if is_constant(values):
        finite = _finite(values)
        values = np.where(np.isfinite(values), finite.mean() if finite.size else 0.0, np.nan)
    ref = _finite(values if reference is None else reference)
    ref = ref if ref.size else np.zeros(1)
    lo, hi = (float(ref.min()), float(ref.max())) if zrange is None else map(float, zrange)
    big = max(abs(lo), abs(hi))
    out = dict(z=values, tickvals=None, ticktext=None, signed=bool(signed))
    if signed:
        m = big if big > CONSTANT_TOL else 1.0
        lo, hi = -m, m
        if scale in ("linear", "diverging"):
            return out | dict(zmin=-m, zmax=m)
    if scale == "linear" or is_constant([lo, hi]):
        if hi - lo <= CONSTANT_TOL * max(1.0, big):
            pad = 0.5 * max(1.0, big)
            lo, hi = (lo + hi) / 2 - pad, (lo + hi) / 2 + pad
        return out | dict(zmin=lo, zmax=hi)
    if scale == "log":
        c = big * 10.0 ** -LOG_DECADES
        powers = 10.0 ** np.arange(np.ceil(np.log10(c)), np.floor(np.log10(big)) + 1)
        powers = powers[::-1][::int(np.ceil(powers.size / 3))][::-1]  # at most 3 decades labelled
        ticks = np.r_[-powers[::-1], [0.0], powers]
        ticks = ticks[(ticks >= lo) & (ticks <= hi)]
        if lo < 0 < hi and not signed:  # the smaller side (a fit's overshoot, say): its largest tick only
            minor = ticks < 0 if -lo < hi else ticks > 0
            ticks = ticks[~minor | (np.abs(ticks) == np.abs(ticks[minor]).max(initial=0))]
        if ticks.size < 2 and hi > lo:  # under a decade: a lone "1" says little, so the range's ends too
            ends = np.clip([_two_digits_inside(lo, up=True), _two_digits_inside(hi, up=False)], lo, hi)
            ticks = np.unique(np.r_[ticks, ends])
        return out | dict(z=_symlog(values, c), zmin=float(_symlog(lo, c)), zmax=float(_symlog(hi, c)),
                          tickvals=_symlog(ticks, c).tolist(), ticktext=[plain_number(t) for t in ticks])
    if signed:
        return out | _signed_ranks(values, ref)
    # quantile: the mid-rank of each value among the reference values, in [0, 1]
    u, ranks = _mid_ranks(ref)
    qs = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    return out | dict(z=np.interp(values, u, ranks), zmin=0.0, zmax=1.0, tickvals=qs.tolist(),
                      ticktext=[plain_number(t) for t in np.interp(qs, ranks, u)])


def _mid_ranks(ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct values of ``ref`` and the mid-rank of each in [0, 1] (0.5 for a single value)."""
    u, counts = np.unique(ref, return_counts=True)
    if ref.size < 2:
        return u, np.full(u.size, 0.5)
    return u, (np.cumsum(counts) - 0.5 * counts - 0.5) / (ref.size - 1)


def _signed_ranks(values: np.ndarray, ref: np.ndarray) -> dict:
    """The quantile scale of a signed quantity: a negative value's rank among the reference's
    negative values on [-1, 0), a positive one's among the positive on (0, 1], 0 at 0 (a side
    the reference lacks is ranked among the values'); the colour bar labels each side's median
    and end."""
    z = np.where(np.isfinite(values), 0.0, np.nan)
    tickvals, ticktext = [0.0], ["0"]
    finite = values[np.isfinite(values)]
    for sign in (-1.0, 1.0):
        side = np.abs(ref[ref * sign > 0])
        if not side.size:          # a side the reference lacks (a fit's undershoot): ranked among its own values
            side = np.abs(finite[finite * sign > 0])
        if not side.size:
            continue
        u, ranks = _mid_ranks(side)
        ranks = 0.05 + 0.95 * ranks                       # off 0: the side's smallest is not 0's colour
        inside = np.isfinite(values) & (values * sign > 0)
        z[inside] = sign * np.interp(np.abs(values[inside]), u, ranks)
        qs = np.array([0.5, 1.0]) if u.size > 1 else np.array([ranks[0]])
        tickvals += (sign * qs).tolist()
        ticktext += [plain_number(sign * t) for t in np.interp(qs, ranks, u)]
    order = np.argsort(tickvals)
    return dict(z=z, zmin=-1.0, zmax=1.0, tickvals=np.asarray(tickvals)[order].tolist(),
                ticktext=[ticktext[k] for k in order])


def centred_colourscale(lo: float, hi: float, stops: int = 21) -> list:
    """:data:`DIVERGING` cut to the range ``[lo, hi]`` (``lo < 0``) of a quantity coloured linearly
    on it: the colour of a value ``v`` is the diverging scale's at ``v`` on ``[-m, m]``
    (``m = max(-lo, hi)``), 0 its white middle.  For a picture whose cells are already levels
    of ``[lo, hi]`` (the animation's bytes, :func:`colour_levels`): its numbers stay, its colours
    centre at 0."""
    from plotly.colors import sample_colorscale

    m = max(-lo, hi, CONSTANT_TOL)
    v = np.unique(np.r_[np.linspace(lo, hi, stops), [0.0] if lo < 0 < hi else []])
    u = (v - lo) / (hi - lo) if hi > lo else np.zeros_like(v)
    colours = sample_colorscale(DIVERGING, (0.5 + 0.5 * np.clip(v / m, -1, 1)).tolist())
    return [[float(a), c] for a, c in zip(u, colours)]


def colourscale_of(mapping: dict) -> str:
    """The plotly colour scale of a :func:`colour_mapping`: :data:`DIVERGING` centred at 0 for a
    signed quantity, :data:`COLOURSCALE` (Viridis) otherwise."""
    return DIVERGING if mapping.get("signed") else COLOURSCALE


def _two_digits_inside(x: float, up: bool) -> float:
    """``x`` to two significant digits, rounded up (``up``) or down: a range's end labelled
    inside the range."""
    if x == 0:
        return 0.0
    step = 10.0 ** (np.floor(np.log10(abs(x))) - 1)
    k = np.ceil(x / step - 1e-9) if up else np.floor(x / step + 1e-9)   # 0.31 / 0.01 is 31.000000000000004
    return float(k * step)


def _colourbar(mapping: dict, below: bool, x: float | None = None, length: float = 0.9,
               y: float | None = None) -> dict:
    bar = dict(thickness=12, outlinewidth=0, tickvals=mapping["tickvals"], ticktext=mapping["ticktext"],
               tickfont=dict(size=11))
    if below:
        bar |= dict(orientation="h", len=length, tickangle=0, x=0.5 if x is None else x, xanchor="center",
                    y=-0.02 if y is None else y, yanchor="top", yref="paper")
    else:
        bar |= dict(len=length) if x is None else dict(len=length, x=x)
    return bar


def grid_of(mdp: FiniteMDP, per_state: np.ndarray) -> np.ndarray:
    """Per-state values placed on the grid; walls and non-cell states are NaN."""
    h, w = mdp.grid_shape
    grid = np.full((h, w), np.nan)
    on_grid = mdp.coords[:, 0] >= 0
    rows, cols = mdp.coords[on_grid].T
    grid[rows, cols] = np.asarray(per_state, dtype=float)[on_grid]
    return grid


def _cell_px(mdp: FiniteMDP) -> float:
    """A cell's width (px) on a panel about 300 px across, the size marks are drawn for."""
    return float(np.clip(300 / max(mdp.grid_shape), 6, 40))


#: A mark's size as a fraction of its cell (the goal, which has no arrow, is larger) and
#: where an arrow on a marked cell starts: beyond the mark's radius.
MARK_FRACTION = {"G": 0.75, "X": 0.4, "S": 0.4, "~": 0.4}
MARKED_ARROW_START = 0.25


def _cell_marks(mdp: FiniteMDP, kinds: np.ndarray | None) -> list[go.Scatter]:
    """Markers for goal (G), danger (X), start (S) and difficult (~) cells."""
    if kinds is None:
        return []
    cell = _cell_px(mdp)
    traces = []
    for ch, (symbol, colour, name) in MARK_STYLE.items():
        idx = np.flatnonzero(kinds == ch)
        if idx.size:
            traces.append(go.Scatter(
                x=mdp.coords[idx, 1], y=mdp.coords[idx, 0], mode="markers", name=name,
                marker=dict(symbol=symbol, size=max(MARK_FRACTION[ch] * cell, 5), color=colour,
                            line=dict(width=1.5 if ch != "G" else 1, color=colour if ch != "G" else "#5a4a00")),
                hoverinfo="skip", showlegend=False))
    return traces


#: An arrow as a polygon in its cell's frame, the shaft then the head: each vertex's place along
#: the arrow (0 its back, 1 the head's base, 2 the tip) and across it (cells; shaft 0.05, head 0.15).
#: On a marked cell it starts beyond the mark (``MARKED_ARROW_START``) and is shorter.
ARROW_ALONG = np.array([0, 1, 1, 2, 1, 1, 0])
ARROW_ACROSS = np.array([-0.05, -0.05, -0.15, 0.0, 0.15, 0.05, 0.05])


def _arrow_offsets(deltas: np.ndarray, marked: np.ndarray, grow: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """``(x, y)`` offsets from the cell's centre of the 7 vertices of each arrow (``n x 7``),
    pointing along ``deltas[i] = (dr, dc)``; ``marked`` arrows start beyond the mark."""
    back = np.where(marked, MARKED_ARROW_START, -0.3)[:, None] - grow
    tip = np.where(marked, 0.52, 0.3)[:, None] + grow
    f = np.choose(ARROW_ALONG[None, :], [back, tip - 0.16 - grow, tip])
    side = ARROW_ACROSS[None, :] + np.sign(ARROW_ACROSS) * grow
    dr, dc = deltas[:, :1], deltas[:, 1:]
    return f * dc - side * dr, f * dr + side * dc


def _arrow_cells(mdp: FiniteMDP, policy: np.ndarray, kinds: np.ndarray | None):
    """The cells that get an arrow (on the grid, not terminal), their greedy actions, and
    whether each carries a mark (S, X, ~, G) its arrow must clear."""
    cells = np.flatnonzero((mdp.coords[:, 0] >= 0) & ~mdp.terminal)
    marked = np.isin(kinds[cells], list(MARK_STYLE)) if kinds is not None else np.zeros(cells.size, dtype=bool)
    return cells, np.argmax(policy, axis=1)[cells], marked


def arrow_polygons(mdp: FiniteMDP, policy: np.ndarray, kinds: np.ndarray | None = None,
                   grow: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """x, y of one closed arrow polygon per non-terminal cell along its greedy action, the
    polygons separated by NaN; ``grow`` (cells) widens and lengthens each, for a dark
    outline drawn beneath (:func:`arrow_image` draws them)."""
    cells, actions, marked = _arrow_cells(mdp, policy, kinds)
    deltas = np.asarray(mdp.action_deltas, dtype=float)[actions]             # (dr, dc)
    dx, dy = _arrow_offsets(deltas, marked, grow)
    x = mdp.coords[cells, 1][:, None] + dx
    y = mdp.coords[cells, 0][:, None] + dy
    gap = np.full((len(cells), 1), np.nan)
    return np.hstack([x, gap]).ravel(), np.hstack([y, gap]).ravel()


#: From this many arrows on, the arrows are one picture over the map (:func:`arrow_image`)
#: rather than two filled polygon traces: plotly.js spends ~0.1 s per path and map on the
#: three-room's 4,514 polygons (~30,000 vertices), the picture ~0.03 s.  Below, the polygons
#: stay vector (sharp in an SVG export) and cost little; as line segments, plotly.js drew each
#: as its own SVG element (~0.2 s a map on the four-room, ~20 s for a three-room PNG).
IMAGE_ARROWS_FROM = 1000
#: Outline and fill of the arrows: white with a dark rim reads on every colour of the scale.
ARROW_OUTLINE_RGBA, ARROW_RGBA = (0, 0, 0, 140), (255, 255, 255, 255)


def image_arrows(mdp: FiniteMDP) -> bool:
    """Whether a map of ``mdp`` draws its arrows as a picture (:data:`IMAGE_ARROWS_FROM`)."""
    return int(np.sum((mdp.coords[:, 0] >= 0) & ~mdp.terminal)) >= IMAGE_ARROWS_FROM


def arrow_raster(mdp: FiniteMDP, policy: np.ndarray, kinds: np.ndarray | None = None,
                 px: int | None = None) -> np.ndarray:
    """The :func:`arrow_polygons` (a dark outline, then white) painted as an RGBA picture of
    the grid, ``px`` pixels a cell (default about 1,600 pixels across), transparent elsewhere.

    Each of the few distinct arrows (an action, on a marked cell or not) is painted once at
    4x and averaged down (smooth edges), then placed on its cells; the part of an arrow that
    reaches past its cell (a marked cell's tip, by < 0.1 cell) is cut off.
    """
    from PIL import Image, ImageDraw

    h, w = mdp.grid_shape
    px = px or int(np.clip(1600 // max(h, w), 4, 32))
    cells, actions, marked = _arrow_cells(mdp, policy, kinds)
    kind = actions * 2 + marked                                              # which arrow each cell shows
    deltas = np.asarray(mdp.action_deltas, dtype=float)
    big = 4 * px
    sprites = np.zeros((2 * len(deltas), px, px, 4), dtype=np.uint8)
    for k in np.unique(kind):
        image = Image.new("RGBA", (big, big), (0, 0, 0, 0))
        draw = ImageDraw.Draw(image)
        for grow, colour in ((0.06, ARROW_OUTLINE_RGBA), (0.0, ARROW_RGBA)):
            dx, dy = _arrow_offsets(deltas[[k // 2]], np.array([bool(k % 2)]), grow)
            draw.polygon([((x + 0.5) * big, (y + 0.5) * big) for x, y in zip(dx[0], dy[0])], fill=colour)
        sprites[k] = np.asarray(image.resize((px, px), Image.Resampling.BOX))
    blocks = np.zeros((h, w, px, px, 4), dtype=np.uint8)
    blocks[mdp.coords[cells, 0], mdp.coords[cells, 1]] = sprites[kind]
    return blocks.transpose(0, 2, 1, 3, 4).reshape(h * px, w * px, 4)


def arrow_image(mdp: FiniteMDP, policy: np.ndarray, kinds: np.ndarray | None = None,
                xref: str = "x", yref: str = "y") -> dict:
    """:func:`arrow_raster` as a plotly layout image (a PNG) over the panel ``xref`` / ``yref``:
    one picture element in the browser whatever the number of arrows."""
    import io

    from PIL import Image

    h, w = mdp.grid_shape
    buffer = io.BytesIO()
    Image.fromarray(arrow_raster(mdp, policy, kinds), "RGBA").save(buffer, "PNG", compress_level=6)
    source = "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")
    return dict(source=source, xref=xref, yref=yref, x=-0.5, y=-0.5, sizex=w, sizey=h, xanchor="left",
                yanchor="top", sizing="stretch", layer="above", name="greedy policy")


def _policy_arrows(mdp: FiniteMDP, policy: np.ndarray, kinds: np.ndarray | None) -> list[go.Scatter]:
    """White arrows with a dark outline, readable on every colour of the scale: two filled
    polygon traces (:func:`arrow_polygons`), one SVG path each, whatever the number of arrows."""
    return [go.Scatter(x=x, y=y, mode="none", fill="toself", fillcolor=colour, hoverinfo="skip",
                       showlegend=False, name=name)
            for (x, y), colour, name in ((arrow_polygons(mdp, policy, kinds, grow=0.06), "rgba(0,0,0,0.55)",
                                          "policy outline"),
                                         (arrow_polygons(mdp, policy, kinds), "white", "greedy policy"))]


def _resolve_scale(scale: str | None, colourscale: str | None, zmid: float | None) -> str:
    """The named scale; ``zmid`` or DIVERGING mean diverging."""
    if scale is None:
        scale = "diverging" if zmid is not None or colourscale == DIVERGING else "linear"
    return scale


#: Grids of this many cells or more get no click layer: plotly.js draws every marker as its own
#: SVG element (~0.1 ms apiece, the three-room's 5,000 cost ~0.5 s a draw), and their cells are
#: a few pixels wide, too small to click; the pages' state pickers choose the cell instead.
#: Above the Control page's largest maze (~1,600 cells), whose task maps are edited by clicks.
CLICKABLE_CELLS = 2000


def clickable_grid(mdp: FiniteMDP) -> bool:
    """Whether a map of ``mdp`` can be clicked (:data:`CLICKABLE_CELLS`)."""
    return int(np.sum(mdp.coords[:, 0] >= 0)) < CLICKABLE_CELLS


def _walls_trace(wall: np.ndarray, **hover) -> go.Heatmap:
    """Wall grey on the cells of the boolean grid ``wall``, nothing elsewhere; ``hover`` as the panel needs."""
    return go.Heatmap(z=np.where(wall, 1.0, np.nan), colorscale=[[0, WALL_COLOUR], [1, WALL_COLOUR]],
                      showscale=False, name="walls", **hover)


def grid_traces(mdp: FiniteMDP, per_state: np.ndarray, *, kinds: np.ndarray | None = None,
                policy: np.ndarray | None = None, colourscale: str | None = None,
                zmid: float | None = None, showscale: bool = True, zrange=None,
                highlight: list[int] | None = None, colorbar_x: float | None = None,
                clickable: bool = False, scale: str | None = None, reference=None,
                colourbar_below: bool = False, colourbar: dict | None = None, signed: bool | None = None) -> list:
    """The traces of one grid panel: walls, the value heatmap, arrows, marks, highlights.

    ``scale`` / ``reference`` / ``zrange`` / ``signed`` as in ``colour_mapping`` (``zmid`` or
    the DIVERGING colour scale imply ``scale="diverging"``); the colour scale is
    ``colourscale`` when given, else diverging for a signed quantity (:func:`colourscale_of`).  ``clickable`` adds a nearly
    transparent marker on every cell, carrying its state in ``customdata``: heatmaps
    report no point selections, markers do; only on grids of fewer than
    :data:`CLICKABLE_CELLS` cells (:func:`clickable_grid`).
    """
    scale = _resolve_scale(scale, colourscale, zmid)
    raw = np.asarray(per_state, dtype=float)
    mapping = colour_mapping(raw, scale=scale, reference=reference, zrange=zrange, signed=signed)
    colourscale = colourscale or colourscale_of(mapping)
    plain = scale in ("linear", "diverging")  # z is the value itself: hover shows z
    # Hover data as numbers (the state, and the value where z holds its colour mapping), not
    # one string per cell: plotly deep-copies object arrays element by element, which on
    # the three-room's 5,000 cells cost seconds per figure.  A cell's label is its (row, col).
    states = grid_of(mdp, np.arange(mdp.n_states, dtype=float))
    traces = [_walls_trace(np.isnan(grid_of(mdp, raw)), hoverinfo="skip")]
    bar = _colourbar(mapping, colourbar_below, colorbar_x) | (colourbar or {})
    traces.append(go.Heatmap(z=grid_of(mdp, mapping["z"]), colorscale=colourscale, zmin=mapping["zmin"],
                             zmax=mapping["zmax"], showscale=showscale, colorbar=bar, customdata=states,
                             text=None if plain else grid_of(mdp, raw),
                             hovertemplate="state %{customdata}<br>row %{y}, col %{x}"
                                           + ("<br>%{z:.4g}" if plain else "<br>%{text:.4g}") + "<extra></extra>",
                             name="value"))
    if policy is not None and mdp.action_deltas:
        traces += _policy_arrows(mdp, policy, kinds)
    traces += _cell_marks(mdp, kinds)
    if clickable and clickable_grid(mdp):
        cells = np.flatnonzero(mdp.coords[:, 0] >= 0)
        traces.append(go.Scatter(x=mdp.coords[cells, 1], y=mdp.coords[cells, 0], mode="markers",
                                 customdata=cells, marker=dict(symbol="square", size=18, opacity=0.01),
                                 hoverinfo="none", showlegend=False, name="cells"))
    if highlight:
        idx = [s for s in highlight if mdp.coords[s, 0] >= 0]
        traces.append(go.Scatter(x=mdp.coords[idx, 1], y=mdp.coords[idx, 0], mode="markers",
                                 marker=dict(symbol="square-open", size=0.9 * _cell_px(mdp) + 4, color="#ff00ff",
                                             line=dict(width=3)),
                                 hoverinfo="skip", showlegend=False, name="selected"))
    return traces


def graph_edges(mdp: FiniteMDP) -> tuple[np.ndarray, np.ndarray]:
    """``(i, j)`` with ``i < j`` of each pair of states some action moves between (either way):
    the edges a graph environment is drawn with."""
    moves = sum(p for p in mdp.P)
    edges = sp.triu(moves + moves.T, k=1).tocoo()
    return edges.row, edges.col


def graph_traces(mdp: FiniteMDP, per_state: np.ndarray, *, colourscale: str | None = None,
                 zmid: float | None = None, showscale: bool = True, zrange=None,
                 highlight: list[int] | None = None, colorbar_x: float | None = None,
                 scale: str | None = None, reference=None, colourbar_below: bool = False,
                 colourbar: dict | None = None, signed: bool | None = None) -> list:
    """Node-link traces for a graph environment drawn at ``mdp.positions``."""
    scale = _resolve_scale(scale, colourscale, zmid)
    raw = np.asarray(per_state, dtype=float)
    mapping = colour_mapping(raw, scale=scale, reference=reference, zrange=zrange, signed=signed)
    colourscale = colourscale or colourscale_of(mapping)
    pos = mdp.positions
    xs, ys = [], []
    for i, j in zip(*graph_edges(mdp)):
        xs += [pos[i, 0], pos[j, 0], None]
        ys += [pos[i, 1], pos[j, 1], None]
    bar = _colourbar(mapping, colourbar_below, colorbar_x) | (colourbar or {})
    traces = [
        go.Scatter(x=xs, y=ys, mode="lines", line=dict(color="#bbbbbb", width=1), hoverinfo="skip",
                   showlegend=False),
        go.Scatter(x=pos[:, 0], y=pos[:, 1], mode="markers", text=mdp.state_names(), customdata=raw,
                   marker=dict(size=11, color=mapping["z"], colorscale=colourscale, cmin=mapping["zmin"],
                               cmax=mapping["zmax"], showscale=showscale, colorbar=bar,
                               line=dict(width=0.5, color="#333")),
                   hovertemplate="%{text}<br>%{customdata:.4g}<extra></extra>", showlegend=False, name="value"),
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
    kwargs.pop("clickable", None)
    return graph_traces(mdp, per_state, **kwargs)


def _style_axes(fig: go.Figure, mdp: FiniteMDP, n_panels: int, rows: int = 1) -> None:
    grid = mdp.grid_shape is not None
    for k in range(1, n_panels + 1):
        suffix = "" if k == 1 else str(k)
        fig.layout[f"xaxis{suffix}"].update(showgrid=False, zeroline=False, showticklabels=False,
                                            ticks="", constrain="domain")
        fig.layout[f"yaxis{suffix}"].update(showgrid=False, zeroline=False, showticklabels=False, ticks="",
                                            autorange="reversed" if grid else True,
                                            scaleanchor=f"x{suffix}", constrain="domain")


#: A map's plot area around its cells: the page's own background (white in the light theme and
#: in exports, dark in Streamlit's dark theme), not a white frame.
MAP_BACKGROUND = "rgba(0,0,0,0)"


def _finish(fig: go.Figure, title: str, height: int, *, extra_top: int = 0, bottom: int = 10,
            keep_select: bool = False, plot_bgcolor: str | None = None, **layout) -> go.Figure:
    """The layout every figure shares: the toolbar on a row of its own above the title.

    ``extra_top`` makes room for subplot titles under the main title; ``keep_select``
    keeps the box / lasso selection buttons (for scatters that select points).  Curves are
    drawn on the theme's background (``plot_bgcolor`` None: white in the light theme and in
    exports, dark in the dark theme; their colours read on both); maps pass :data:`MAP_BACKGROUND`.
    """
    remove = [b for b in TOOLBAR_REMOVE if not (keep_select and b in ("lasso2d", "select2d"))]
    if plot_bgcolor is not None:
        layout["plot_bgcolor"] = plot_bgcolor
    fig.update_layout(
        height=height,
        margin=dict(l=10, r=10, t=TOOLBAR_PX + (TITLE_PX if title else 0) + extra_top, b=bottom),
        title=dict(text=title, x=0.0, xref="paper", xanchor="left", y=1 - TOOLBAR_PX / height,
                   yref="container", yanchor="top", font=dict(size=16)),
        modebar=dict(remove=remove), **layout)
    return fig


#: A map's colour bar below it: this share of the map's width (never wider than the map).
BAR_SHARE = 0.9


def map_bar_px(grid_shape: tuple[int, int], plot_height: float, plot_width: float | None = None) -> float:
    """The pixel length of the colour bar under a grid map drawn in a plot area ``plot_height``
    (and at most ``plot_width``) pixels: :data:`BAR_SHARE` of the map's width, the map's aspect
    kept (cells square), so the bar is never wider than its map."""
    h, w = grid_shape
    width = plot_height * w / h
    if plot_width is not None:
        width = min(width, plot_width)
    return float(max(BAR_SHARE * width, 60.0))


def state_map(mdp: FiniteMDP, per_state: np.ndarray, title: str = "", height: int = 420, **kwargs) -> go.Figure:
    """One panel of a per-state quantity (value, feature, error), its colourbar below (as long as
    :func:`map_bar_px` of the map's width on a wide column); with ``policy``, its greedy arrows
    (lines, or on large grids one picture: :func:`image_arrows`)."""
    kwargs.setdefault("colourbar_below", True)
    top, bottom = TOOLBAR_PX + (TITLE_PX if title else 0), 50
    if kwargs["colourbar_below"] and mdp.grid_shape is not None:
        kwargs["colourbar"] = dict(lenmode="pixels", len=map_bar_px(mdp.grid_shape, height - top - bottom)) \
            | (kwargs.get("colourbar") or {})
    policy = kwargs.pop("policy", None)
    as_image = policy is not None and mdp.grid_shape is not None and bool(mdp.action_deltas) and image_arrows(mdp)
    fig = go.Figure(state_traces(mdp, per_state, policy=None if as_image else policy, **kwargs))
    if as_image:     # over every trace (layer "above"); each arrow stays in its cell, clear of the marks
        fig.add_layout_image(arrow_image(mdp, policy, kwargs.get("kinds")))
    below = kwargs["colourbar_below"] and kwargs.get("showscale", True)
    _finish(fig, title, height, bottom=50 if below else 10, plot_bgcolor=MAP_BACKGROUND)
    _style_axes(fig, mdp, 1)
    return fig


def state_maps(mdp: FiniteMDP, panels: list[tuple[str, np.ndarray]], cols: int | None = None,
               height: int | None = None, shared_scale: bool = False, title: str = "",
               colourbars: bool = True, **kwargs) -> go.Figure:
    """Several panels side by side (a gallery when ``cols`` < number of panels).

    ``title`` is one title over the whole gallery; ``colourbars=False`` draws none (for
    panels on their own scales, such as signed eigenvectors where the pattern matters).
    With ``shared_scale`` one colourbar under the figure serves every panel; otherwise
    each panel of a single row has its own under it.
    """
    n = len(panels)
    cols = cols or n
    rows = -(-n // cols)
    fig = make_subplots(rows=rows, cols=cols, subplot_titles=[t for t, _ in panels],
                        horizontal_spacing=0.03, vertical_spacing=0.1 if rows > 1 else 0.06)
    if shared_scale and kwargs.get("reference") is None:
        kwargs["reference"] = np.concatenate([np.asarray(v, float) for _, v in panels])
    for k, (_, values) in enumerate(panels):
        r, c = divmod(k, cols)
        show = colourbars and ((not shared_scale and rows == 1) or (shared_scale and k == n - 1))
        bar = dict(x=0.5, len=0.6) if shared_scale else dict(x=(c + 0.5) / cols, len=0.9 / cols)
        for trace in state_traces(mdp, values, showscale=show, colourbar_below=True, colourbar=bar, **kwargs):
            fig.add_trace(trace, row=r + 1, col=c + 1)
    bottom = 50 if colourbars else 10
    _finish(fig, title, height or 320 * rows, extra_top=22, bottom=bottom, plot_bgcolor=MAP_BACKGROUND)
    _style_axes(fig, mdp, rows * cols, rows)
    return fig


def curves(x, series: dict[str, np.ndarray], title: str, xlabel: str, ylabel: str,
           log_y: bool = False, errors: dict[str, np.ndarray] | None = None,
           log_x: bool = False, palette: tuple[str, ...] | None = None,
           colours: dict[str, str] | None = None, height: int = 380) -> go.Figure:
    """Line plot of named series over a shared x (optionally with error bars).

    Over ``DENSE_POINTS`` points the markers go and error bars become a shaded band
    (on a log axis stopping a decade below the curve).
    The k-th series takes ``line_style(k)`` (palette colours, then dashes: distinct for
    32 lines), or the k-th colour of ``palette``, or ``colours[name]``: fixed colours keep
    traces the same when moved into panels of another figure.  Log axes are labelled
    as powers of ten.
    """
    fig = go.Figure()
    x = list(x)
    dense = len(x) > DENSE_POINTS
    for k, (name, y) in enumerate(series.items()):
        y = np.asarray(y, float)
        line = line_style(k) if palette is None else dict(color=palette[k % len(palette)])
        if colours and name in colours:
            line = dict(color=colours[name])
        err = None if errors is None or name not in errors else np.asarray(errors[name], float)
        if err is not None and dense:  # a band: hundreds of error bars merge into a blot
            low = np.maximum(y - err, y / 10) if log_y else y - err  # a log axis has no 0
            fig.add_trace(go.Scatter(x=x + x[::-1], y=np.r_[y + err, low[::-1]], fill="toself",
                                     fillcolor=_rgba(line["color"], 0.2), line=dict(width=0), hoverinfo="skip",
                                     showlegend=False, legendgroup=name, name=f"{name} ± s.e."))
        fig.add_trace(go.Scatter(x=x, y=y, mode="lines" if dense else "lines+markers", name=name, legendgroup=name,
                                 error_y=None if err is None or dense else dict(type="data", array=err),
                                 line=line, marker=dict(size=6)))
    _finish(fig, title, height, xaxis_title=xlabel, yaxis_title=ylabel)
    _log_axes(fig, log_x, log_y)
    return fig


def _log_axes(fig: go.Figure, log_x: bool, log_y: bool) -> None:
    """Log axes with ticks as powers of ten (plotly's default SI prefixes read 1m, 10μ)."""
    if log_y:
        fig.update_yaxes(type="log", exponentformat="power", showexponent="all")
    if log_x:
        fig.update_xaxes(type="log", exponentformat="power", showexponent="all")


def mse_curves(dims, series: dict[str, np.ndarray], n_states: int, *, colours: dict[str, str] | None = None,
               current: list[tuple[str, int, float]] | None = None,
               title: str = "MSE of the least-squares fit") -> go.Figure:
    """MSE against the dimension d on a log axis, with the current d of each series marked.

    Exact fits (MSE below ``EXACT_FIT_REL`` times the largest, e.g. round-off of 1e-27 at
    d = |S|) would squash the useful range of a log axis into a line: they are left out of
    the lines and drawn as open triangles on the axis floor, labelled "exact fit".  A
    dashed line marks d = |S| when it is on the plot.  Each ``(name, d, mse)`` of ``current``
    puts a dotted vertical line and a diamond, in the series' colour, at the settings
    chosen above (two representations of one method may both be marked).
    """
    dims = np.asarray(dims, dtype=int)
    current = current or []
    everything = np.concatenate([_finite(y) for y in series.values()] + [_finite([m]) for *_, m in current]
                                + [np.zeros(0)])
    positive = everything[everything > 0]
    top = float(positive.max()) if positive.size else 1.0
    exact = EXACT_FIT_REL * top
    useful = everything[everything > exact]
    floor = float(useful.min()) / 3 if useful.size else top / 10
    fig = go.Figure()
    for k, (name, y) in enumerate(series.items()):
        y = np.asarray(y, dtype=float)
        line = dict(color=colours[name]) if colours and name in colours else line_style(k)
        is_exact = np.isfinite(y) & (y <= exact)
        fig.add_trace(go.Scatter(x=dims, y=np.where(is_exact, np.nan, y), mode="lines+markers", name=name,
                                 line=line, marker=dict(size=6), legendgroup=name,
                                 hovertemplate="d = %{x}<br>MSE %{y:.3g}<extra>" + name + "</extra>"))
        if is_exact.any():
            fig.add_trace(go.Scatter(x=dims[is_exact], y=np.full(int(is_exact.sum()), floor), mode="markers",
                                     marker=dict(symbol="triangle-down-open", size=11, color=line["color"],
                                                 line=dict(width=2)),
                                     name=f"{name}: exact fit", legendgroup=name, showlegend=False,
                                     hovertemplate="d = %{x}: exact fit (MSE ≈ 0, round-off)<extra></extra>"))
    for k, (name, d, mse) in enumerate(current):
        colour = colours[name] if colours and name in colours else line_style(k)["color"]
        fig.add_vline(x=d, line=dict(color=colour, width=2, dash="dot"))
        fig.add_trace(go.Scatter(x=[d], y=[mse if mse > exact else floor], mode="markers",
                                 marker=dict(symbol="diamond", size=14, color=colour, line=dict(width=1.5, color="white")),
                                 name=f"{name}: current d = {d}", legendgroup=name,
                                 hovertemplate=f"current d = {d}<br>MSE {mse:.3g}<extra>{name}</extra>"))
    if dims.size and dims.min() <= n_states <= dims.max():
        fig.add_vline(x=n_states, line=dict(color="#555", width=1, dash="dash"),
                      annotation=dict(text=f"d = |S| = {n_states}: exact fit", font=dict(size=12)),
                      annotation_position="top left")
    _finish(fig, title, 400, xaxis_title="dimension d", yaxis_title="MSE",
            legend=dict(orientation="h", x=0, y=-0.2, yanchor="top"))
    _log_axes(fig, False, True)
    fig.update_yaxes(range=[np.log10(floor) - 0.3, np.log10(top) + 0.3])
    return fig


def embedding_scatter(points: np.ndarray, colour, names: list[str], title: str,
                      categorical: bool = False, highlight: list[int] | None = None,
                      palette: tuple[str, ...] | None = None, scale: str = "linear",
                      height: int = 420) -> go.Figure:
    """2-D scatter of an embedding (PCA) coloured by value or by a category (rooms).

    ``palette`` fixes the colour of the k-th category in first-seen order (cycling), so
    several scatters of the same categories share their colours; values are coloured on
    the named ``scale`` (``VALUE_SCALES``)."""
    fig = go.Figure()
    palette = palette or PALETTE
    if categorical:
        colour = np.asarray(colour)
        for k, cat in enumerate(dict.fromkeys(colour.tolist())):
            idx = np.flatnonzero(colour == cat)
            fig.add_trace(go.Scatter(x=points[idx, 0], y=points[idx, 1], mode="markers", name=str(cat),
                                     text=[names[i] for i in idx], customdata=idx,
                                     hovertemplate="%{text}<extra>%{fullData.name}</extra>",
                                     marker=dict(size=9, color=palette[k % len(palette)])))
    else:
        raw = np.asarray(colour, float)
        mapping = colour_mapping(raw, scale=scale)
        fig.add_trace(go.Scatter(x=points[:, 0], y=points[:, 1], mode="markers",
                                 text=[f"{n}<br>{v:.4g}" for n, v in zip(names, raw)],
                                 customdata=np.arange(len(names)),
                                 marker=dict(size=9, color=mapping["z"], colorscale=colourscale_of(mapping),
                                             cmin=mapping["zmin"], cmax=mapping["zmax"], showscale=True,
                                             colorbar=_colourbar(mapping, False)),
                                 showlegend=False,
                                 hovertemplate="%{text}<extra></extra>"))
    if highlight:
        fig.add_trace(go.Scatter(x=points[highlight, 0], y=points[highlight, 1], mode="markers",
                                 marker=dict(symbol="circle-open", size=18, color="#ff00ff", line=dict(width=3)),
                                 hoverinfo="skip", showlegend=False))
    _finish(fig, title, height, keep_select=True, xaxis_title="PC 1", yaxis_title="PC 2")
    return fig


def fit_maps(mdp: FiniteMDP, V: np.ndarray, fitted: np.ndarray, scale: str, kinds: np.ndarray | None = None,
             compare: bool = False, signed: bool | None = None) -> list[go.Figure]:
    """The maps of a least-squares fit (eq. 4.10): the true ``V`` (not in compare mode, where it
    is drawn once above both fits), the fitted values on the true values' colour scale (a
    fit's overshoot saturates; its size is in the error map) and the error on a diverging one.
    A fit below 0 (or a V with danger cells) puts both value maps on a scale centred at 0
    (:func:`colour_mapping`'s ``signed``), so the fit's negative cells show as negative; ``signed``
    given decides it for several fits drawn beside one true V (compare mode)."""
    if signed is None:                             # one scale for both: centred at 0 when either has a sign
        signed = is_signed(V) or is_signed(fitted)
    panels = [("fitted V", dict(per_state=fitted, scale=scale, reference=V, signed=signed)),
              ("error = fitted − true", dict(per_state=fitted - V, scale="diverging"))]
    if not compare:
        panels.insert(0, ("true V", dict(per_state=V, scale=scale, signed=signed)))
    return [state_map(mdp, title=title, kinds=kinds, height=340 if compare else 400, **kw) for title, kw in panels]


def basis_gallery(mdp: FiniteMDP, phi: np.ndarray, label: str, kinds: np.ndarray | None = None,
                  n_shown: int = 8) -> go.Figure:
    """The first ``n_shown`` features of ``phi``, four to a row, each on its own diverging scale."""
    n = min(n_shown, phi.shape[1])
    return state_maps(mdp, [(f"feature {j + 1}", phi[:, j]) for j in range(n)], cols=4, scale="diverging",
                      kinds=kinds, colourbars=False, title=f"{label} (d = {phi.shape[1]}): the first {n} features",
                      height=80 + 190 * -(-n // 4))


def editor_value_map(mdp: FiniteMDP, values: np.ndarray, policy: str, scale: str,
                     kinds: np.ndarray | None = None) -> go.Figure:
    """The Maze editor's map of the edited maze's exact values of ``policy`` (``"random"`` or
    ``"optimal"``), on colour ``scale``, beside the grid."""
    return state_map(mdp, values, f"{'V*' if policy == 'optimal' else 'V'} of this maze", kinds=kinds,
                     height=330, scale=scale)


#: The Maze & values page's two maps: the policy whose exact values are drawn, and the title.
VALUE_MAP_TITLES = {"random": "Random policy V", "optimal": "Optimal V*"}


def value_map(mdp: FiniteMDP, values: np.ndarray, policy: str, scale: str, kinds: np.ndarray | None = None,
              greedy: np.ndarray | None = None) -> go.Figure:
    """The Maze & values page's map of ``policy``'s exact values (``"random"``: the random
    policy's V by exact policy evaluation, eq. 2.14; ``"optimal"``: V*), titled
    :data:`VALUE_MAP_TITLES`, on colour ``scale``, with the arrows of the ``greedy`` policy
    (``S x A``, :func:`rlcore.greedy_policy`) when given."""
    return state_map(mdp, values, VALUE_MAP_TITLES[policy], kinds=kinds, scale=scale, policy=greedy)


#: Colour levels of an animation's maps (and of its GIF, :func:`rlcore.figure_files.value_frames`):
#: the values are sent to the browser as one byte per cell, a quarter of float32's bytes,
#: which Streamlit's front end copies and scans several times per draw.  Viridis drawn in
#: 252 steps is indistinguishable from the continuous scale on screen.
COLOUR_LEVELS = 252


def colour_levels(values, zrange, n_levels: int = COLOUR_LEVELS) -> np.ndarray:
    """``round(clip((v - lo) / (hi - lo), 0, 1) * (n_levels - 1))`` as uint8: a value's step of
    the linear colour scale on ``zrange = (lo, hi)`` (``hi <= lo`` reads as ``(lo, lo + 1)``); NaN is 0."""
    lo, hi = map(float, zrange)
    if not hi > lo:
        hi = lo + 1.0
    u = np.clip((np.asarray(values, dtype=float) - lo) / (hi - lo), 0.0, 1.0)
    return np.nan_to_num(u * (n_levels - 1), nan=0.0).round().astype(np.uint8)


def colour_table(n_levels: int = COLOUR_LEVELS, colourscale: str = COLOURSCALE) -> np.ndarray:
    """The plotly colour scale ``colourscale`` (default :data:`COLOURSCALE`, Viridis; :data:`DIVERGING`
    for a signed quantity) in ``n_levels`` steps, an ``n_levels x 3`` uint8 RGB table, interpolated
    between its stops as plotly.js does: the colour of :func:`colour_levels`' step ``k`` is
    ``colour_table()[k]``."""
    from plotly.colors import get_colorscale, hex_to_rgb, unlabel_rgb

    scale = get_colorscale(colourscale)
    at = np.array([float(u) for u, _ in scale])
    stops = np.array([hex_to_rgb(c) if c.startswith("#") else unlabel_rgb(c) for _, c in scale], dtype=float)
    u = np.linspace(0.0, 1.0, n_levels)
    return np.stack([np.interp(u, at, stops[:, ch]) for ch in range(3)], axis=1).round().astype(np.uint8)


def level_table(zrange, n_levels: int = COLOUR_LEVELS) -> np.ndarray:
    """The RGB colour of each of :func:`colour_levels`' steps on ``zrange`` as the animation draws
    them: Viridis (:func:`colour_table`), or for a range below 0 :func:`centred_colourscale`'s
    (0 white); an ``n_levels x 3`` uint8 table, for pictures coloured without plotly (the GIF)."""
    lo, hi = map(float, zrange)
    if not lo < 0:
        return colour_table(n_levels)
    from plotly.colors import sample_colorscale, unlabel_rgb

    colours = sample_colorscale(centred_colourscale(lo, hi), np.linspace(0.0, 1.0, n_levels).tolist())
    return np.array([unlabel_rgb(c) for c in colours], dtype=float).round().astype(np.uint8)


def nice_ticks(lo: float, hi: float, most: int = 5) -> np.ndarray:
    """At most ``most`` round numbers (1, 2 or 5 times a power of ten apart) in ``[lo, hi]``."""
    span = hi - lo
    if not span > 0:
        return np.array([lo])
    for step in sorted(m * 10.0 ** e for e in range(int(np.floor(np.log10(span))) - 2, int(np.ceil(np.log10(span))) + 1)
                       for m in (1, 2, 5)):
        ticks = step * np.arange(np.ceil(lo / step - 1e-9), np.floor(hi / step + 1e-9) + 1)
        if ticks.size <= most:
            return np.where(np.abs(ticks) < 1e-12 * step, 0.0, ticks)
    return np.array([lo, hi])


def _animated_panel(mdp: FiniteMDP, levels: np.ndarray, zrange, kinds: np.ndarray | None, showscale: bool) -> list:
    """One animated panel's static traces: the values' heatmap (``levels``, a grid of
    :func:`colour_levels`), the walls drawn over it, the cell marks.

    The heatmap's hover names the cell; its colour bar is labelled in the values' units.
    Walls go over the values (their level is 0, not a gap: a byte has no NaN).
    """
    lo, hi = zrange
    ticks = nice_ticks(lo, hi)
    bar = _colourbar(dict(tickvals=(colour_levels(ticks, zrange).astype(float)).tolist(),
                          ticktext=[plain_number(t) for t in ticks]), False)
    colourscale = centred_colourscale(lo, hi) if lo < 0 else COLOURSCALE
    states = np.full(mdp.grid_shape, -1, dtype=np.int16)
    on_grid = np.flatnonzero(mdp.coords[:, 0] >= 0)
    states[mdp.coords[on_grid, 0], mdp.coords[on_grid, 1]] = on_grid
    return [go.Heatmap(z=levels, colorscale=colourscale, zmin=0, zmax=COLOUR_LEVELS - 1, showscale=showscale,
                       colorbar=bar, customdata=states, name="value",
                       hovertemplate="state %{customdata}<br>row %{y}, col %{x}<extra></extra>"),
            _walls_trace(np.isnan(grid_of(mdp, np.zeros(mdp.n_states))), hovertemplate="wall<extra></extra>",
                         hoverongaps=False),
            *_cell_marks(mdp, kinds)]


def animated_state_maps(mdp: FiniteMDP, values: np.ndarray, titles: list[str], frame_labels: list[str],
                        paths: list[np.ndarray] | None = None, marked: np.ndarray | None = None,
                        zrange=None, duration_ms: int = 120, kinds: np.ndarray | None = None,
                        height: int = 520, start: int = 0) -> go.Figure:
    """Panels of per-state values (``values[f, panel, s]``) animated client-side by plotly.

    ``paths[f]`` (states) is drawn as a line over every panel in frame ``f``;
    ``marked[f]`` puts a ★ in the label of frames where a reward arrived.  One linear colour
    scale for every panel and frame (``zrange``, default the values' range; ``(v, v + 1)``
    when they are all ``v``; a range below 0 is coloured by :func:`centred_colourscale`, 0 white),
    drawn in :data:`COLOUR_LEVELS` steps (:func:`colour_levels`,
    one byte per cell and frame).  The controls run in the browser, without a server round trip:
    play (``duration_ms`` per frame), pause, reset, one frame back / forward, and the slider.
    Plotly has no relative "next frame", so each frame's layout carries the three buttons whose
    targets depend on it (step back, play, step forward; reset and pause sit in a menu of their
    own that frames leave alone): showing frame ``f`` (by any control) re-aims them.  The figure
    opens on frame ``start``; reset goes to frame 0.  Each frame's layout also carries its
    label as the figure's title ("frame f of n: ..."), so the label is right whichever control
    showed it.  The slider has at most :data:`SLIDER_STEPS` positions, evenly spaced (plus the
    opening frame): plotly.js draws every position on each render, ~1 ms apiece on this
    machine, and the buttons reach every frame.
    """
    n_frames, n_panels, _ = values.shape
    if zrange is None:
        zrange = (float(np.nanmin(values)), float(np.nanmax(values)))
    if not zrange[1] > zrange[0]:
        zrange = (zrange[0], zrange[0] + 1.0)
    fig = make_subplots(rows=1, cols=n_panels, subplot_titles=titles, horizontal_spacing=0.03)
    cells = np.flatnonzero(mdp.coords[:, 0] >= 0)
    rows, cols = mdp.coords[cells, 0], mdp.coords[cells, 1]
    levels = colour_levels(values[:, :, cells], zrange)          # frames x panels x cells
    # A byte per coordinate where the grid allows (its sides under 256 cells), else int16.
    coordinate = np.uint8 if max(mdp.grid_shape) <= 256 else np.int16

    def grids(f):
        out = np.zeros((n_panels, *mdp.grid_shape), dtype=np.uint8)
        out[:, rows, cols] = levels[f]
        return out

    def path_xy(f):
        if paths is None:
            return np.zeros(0, coordinate), np.zeros(0, coordinate)
        on_grid = [s for s in paths[f] if mdp.coords[s, 0] >= 0]
        return mdp.coords[on_grid, 1].astype(coordinate), mdp.coords[on_grid, 0].astype(coordinate)

    opening = grids(start)
    for p in range(n_panels):
        for trace in _animated_panel(mdp, opening[p], zrange, kinds, showscale=p == n_panels - 1):
            fig.add_trace(trace, row=1, col=p + 1)
        x, y = path_xy(start)
        fig.add_trace(go.Scatter(x=x, y=y, mode="lines+markers", line=dict(color="#ff4fd8", width=3),
                                 marker=dict(size=5), hoverinfo="skip", showlegend=False, name="trajectory"),
                      row=1, col=p + 1)
    per_panel = len(fig.data) // n_panels
    value_idx = [p * per_panel for p in range(n_panels)]
    path_idx = [p * per_panel + per_panel - 1 for p in range(n_panels)]

    def show(f):
        # plotly.js's defaults fill in the rest (redraw: true); a frame repeats these args in full
        return [[str(f)], dict(mode="immediate", frame=dict(duration=0), transition=dict(duration=0))]

    def play_from(f, opening):
        # "fromcurrent" needs a frame shown by an animation; the opening frame is not, so
        # the opening layout lists the frames after it (every frame's layout plays on).
        return [str(g) for g in range(f + 1, n_frames)] if opening and start > 0 else None

    def moving_buttons(f, opening=False):
        # the buttons whose targets depend on the frame shown
        return [
            dict(label="◀ step", method="animate", args=show(max(f - 1, 0))),
            dict(label="▶ play", method="animate",
                 args=[play_from(f, opening), dict(frame=dict(duration=duration_ms), transition=dict(duration=0),
                                                   fromcurrent=True, mode="immediate")]),
            dict(label="step ▶", method="animate", args=show(min(f + 1, n_frames - 1))),
        ]

    # Two menus side by side: reset and pause never change; a frame's layout re-aims the other.
    # The second sits STILL_MENU_PX to the right of the first (plotly places menus in paper
    # units, padding in pixels; the first menu's two buttons are narrower than that).
    menu = dict(type="buttons", direction="left", x=0.0, y=-0.02, xanchor="left", yanchor="top", showactive=False)
    still = dict(menu, pad=dict(t=0, r=4), buttons=[
        dict(label="|◀ reset", method="animate", args=show(0)),
        dict(label="❚❚ pause", method="animate",
             args=[[None], dict(mode="immediate", frame=dict(duration=0, redraw=False), transition=dict(duration=0))]),
    ])
    moving = dict(menu, pad=dict(t=0, r=4, l=STILL_MENU_PX))

    star = set(np.asarray(marked if marked is not None else [], dtype=int).tolist())

    def title_text(f):
        # Bold, as Streamlit draws a figure's title: the frames' titles then look like the first.
        return f"<b>frame {f + 1} of {n_frames}: " + ("★ " if f in star else "") + frame_labels[f] + "</b>"

    # Frames as plain dicts of typed arrays, base64-encoded as plotly's own validation would
    # (plotly.js typed arrays): validating hundreds of frames would take seconds, and JSON-encoding
    # raw arrays as lists as long.
    frames = []
    for f in range(n_frames):
        z = grids(f)
        x, y = path_xy(f)
        # A frame's data and layout are merged into the figure's (a trace keeps its type, the title its
        # place and font); plotly.js merges layout arrays such as updatemenus item by item ({} keeps
        # one as it is) but replaces a menu's buttons as a whole.
        data = [dict(z=typed_array(z[p])) for p in range(n_panels)]
        data += [dict(x=typed_array(x), y=typed_array(y)) for _ in range(n_panels)]
        frames.append(dict(data=data, traces=value_idx + path_idx, name=str(f),
                           layout=dict(updatemenus=[{}, dict(buttons=moving_buttons(f))],
                                       title=dict(text=title_text(f)))))
    at = slider_frames(n_frames, start)
    steps = [dict(method="animate", label=frame_labels[f], args=show(f)) for f in at]
    fig.update_layout(
        height=height, margin=dict(l=10, r=10, t=70, b=110), plot_bgcolor=MAP_BACKGROUND,
        title=dict(text=title_text(start), x=0.0, xanchor="left", y=0.98, yanchor="top", yref="container",
                   font=dict(size=14)),   # the theme's colour: readable in the dark theme too
        updatemenus=[still, dict(moving, buttons=moving_buttons(start, opening=True))],
        sliders=[dict(active=at.index(start), steps=steps, x=0.0, y=-0.12, len=1.0, xanchor="left",
                      yanchor="top", currentvalue=dict(visible=False), pad=dict(t=10, b=0), ticklen=0,
                      minorticklen=0, tickcolor="rgba(0,0,0,0)", font=dict(color="rgba(0,0,0,0)"))],
    )
    _style_axes(fig, mdp, n_panels)
    return FramedFigure(fig, frames)


#: Most positions on an animation's slider (:func:`animated_state_maps`).
SLIDER_STEPS = 50
#: Where an animation's second menu of buttons starts, in pixels right of the first's left end.
STILL_MENU_PX = 150


def slider_frames(n_frames: int, start: int = 0, most: int = SLIDER_STEPS) -> list[int]:
    """The frames the slider's positions show: evenly spaced from 0 to the last, ``start`` among them."""
    stride = max(1, -(-(n_frames - 1) // (most - 1))) if n_frames > most else 1
    return sorted(set(range(0, n_frames, stride)) | {n_frames - 1, start})


@functools.cache
def _framed_figure_class() -> type:
    """:class:`FramedFigure`'s class, defined on first use so that importing this module imports no plotly."""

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

    return FramedFigure


def FramedFigure(figure: go.Figure, frames: list[dict]) -> go.Figure:  # noqa: N802 - reads as the class it builds
    """``figure`` with ``frames`` kept as plain dicts (see :func:`_framed_figure_class`)."""
    return _framed_figure_class()(figure, frames)


#: The speeds (frames a second) the app's player offers (appkit/chart.js ``SPEEDS``).
PLAYER_SPEEDS = (1, 2, 4, 8, 16, 32)


def player_meta(labels: list[str], start: int = 0, fps: float | None = None) -> dict:
    """``layout.meta`` of an animation stepped by the app's player (appkit/chart.js: reset, step,
    play / pause, speed and a slider, in the browser) instead of plotly's own buttons, whose pause
    rejects a promise with nothing (a ``pageerror`` "undefined"): the frames must be named
    ``"0"``, ``"1"``, ... in order; ``labels`` names each for the player, ``start`` is the frame it
    opens on, ``fps`` its opening speed (the nearest it offers)."""
    meta = {"labels": list(labels), "start": int(start), "n": len(labels)}
    if fps is not None:
        meta["fps"] = min(PLAYER_SPEEDS, key=lambda v: abs(v - fps))
    return {"player": meta}


def typed_array(array: np.ndarray) -> dict:
    """A float32 / uint8 / int16 / int32 array as a plotly.js typed-array spec (base64), as plotly encodes validated arrays."""
    array = np.ascontiguousarray(array)
    code = {np.dtype(np.float32): "f4", np.dtype(np.uint8): "u1", np.dtype(np.int16): "i2",
            np.dtype(np.int32): "i4", np.dtype(np.float64): "f8"}[array.dtype]
    spec = {"dtype": code, "bdata": base64.b64encode(array.tobytes()).decode("ascii")}
    if array.ndim > 1:
        spec["shape"] = ", ".join(str(n) for n in array.shape)
    return spec


def expected_trace_maps(mdp: FiniteMDP, state: int, learned: np.ndarray | None, exact: np.ndarray | None,
                        n_episodes: int, kinds: np.ndarray | None = None) -> dict[str, go.Figure]:
    """The Credit page's two maps of the expected trace ``z(state)`` (eq. 6.6, §6.4.1), by key:
    ET's learned ``z`` after ``n_episodes`` (``cr_trace``, clickable: a click picks the state)
    and the exact ``E[e_t | S_t = state]`` (``cr_trace_exact``), ``state`` ringed, on one colour
    range from 0 to the larger maximum so the two compare.  A map given as None is left out."""
    names = mdp.state_names()
    shown = [z for z in (learned, exact) if z is not None]
    span = (0.0, max([float(np.max(z)) for z in shown] + [1.0 if not shown else 0.0]))
    figures = {}
    if learned is not None:
        figures["cr_trace"] = state_map(mdp, learned, f"learned z({names[state]}) after episode {n_episodes}",
                                        kinds=kinds, highlight=[state], zrange=span, clickable=True)
    if exact is not None:
        figures["cr_trace_exact"] = state_map(mdp, exact, f"exact z({names[state]}) = E[e_t | S_t = s]",
                                              kinds=kinds, highlight=[state], zrange=span)
    return figures


#: The multi-chain's figures on the Credit page (their keys in the app), in the page's order.
MULTICHAIN_FIGURES = ("mc_graph_0", "mc_graph_1", "mc_rmse", "mc_chains")
#: Chains whose first state's value is drawn over the episodes (the first few).
MULTICHAIN_SHOWN = 8


def multichain_figures(chain_mdp: FiniteMDP, history: dict, m: int, n: int, n_episodes: int,
                       n_seeds: int) -> dict[str, go.Figure]:
    """The Credit page's multi-chain figures (Fig 6.3-6.6) of
    :func:`rlcore.credit.multichain_history`'s ``history``, by their keys
    :data:`MULTICHAIN_FIGURES`: each learner's values after the last episode on the chain graph
    (one colour range, the true values'), the RMSE over episodes (mean ± s.e. over ``n_seeds``
    seeds, log axis) and the value of the first state of the first :data:`MULTICHAIN_SHOWN`
    of the ``m`` chains (length ``n``) over episodes."""
    labels, values, true = history["labels"], history["values"], history["true_values"]
    zrange = (float(np.min(true)), float(np.max(true)))
    figures = {f"mc_graph_{k}": state_map(chain_mdp, values[k][-1],
                                          f"{labels[k]}: values after {n_episodes} episodes", zrange=zrange)
               for k in range(2)}
    episodes = np.arange(1, n_episodes + 1)
    figures["mc_rmse"] = curves(episodes, {lab: history["rmse"][k] for k, lab in enumerate(labels)},
                                f"RMSE over non-terminal states (mean of {n_seeds} seeds)", "episode", "RMSE",
                                log_y=True, errors={lab: history["stderr"][k] for k, lab in enumerate(labels)})
    shown = [1 + i * n for i in range(min(m, MULTICHAIN_SHOWN))]
    series = {f"{labels[k]} chain {i}": values[k][:, s] for k in range(2) for i, s in enumerate(shown)}
    figures["mc_chains"] = curves(episodes, series, "Value of the first state of each chain over episodes "
                                  f"(true {true[shown[0]]:.3g})", "episode", "V")
    return figures
