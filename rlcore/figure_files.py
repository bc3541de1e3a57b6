"""Exports for slides and handouts: figures as PNG / SVG (laid out for a slide: :func:`slide_figure`),
their data as CSV, the credit animation as a GIF, a view's settings as a JSON document, and the
view's share link as a QR code.

Static images are drawn by plotly.js itself in the system's Chromium, driven by kaleido
(>= 1.0, through choreographer): the same renderer as ``fig.to_image``, pointed at an
installed browser (:func:`chromium_path`) and never downloading one.  It works offline:
plotly.js comes from the plotly package and MathJax is off (no figure here uses LaTeX).
One browser is kept open per process (:func:`figure_image`), so only the first export pays
for Chromium's start.

The GIF does not go through the browser: each frame's value maps are coloured with numpy
(the figures' Viridis scale, the same walls) and written by Pillow, a few milliseconds per
frame.

No Streamlit here: the app (appkit/downloads.py) and the CLI (``python -m rlcore export``) both
call these functions.
"""

from __future__ import annotations

import asyncio
import atexit
import csv
import io
import json
import math
import os
import shutil
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _lazy as lazy
from .errors import InputError
from .maze import maze_rows
from .plots import COLOUR_LEVELS, WALL_COLOUR, colour_levels, hex_rgb, level_table

go = lazy.module("plotly.graph_objects")

#: Presentation size of an exported figure (pixels, 16:9) and the largest accepted.
PRESENTATION = (1600, 900)
MAX_SIDE = 4000
MAX_SCALE = 4.0
FORMATS = ("png", "svg")
#: Seconds one figure may take to render (a cold start of Chromium included).
RENDER_TIMEOUT = 90.0
#: Where Chromium is looked for, after the ``RLCORE_CHROMIUM`` and ``BROWSER_PATH`` variables.
CHROMIUM_CANDIDATES = ("chromium", "chromium-browser", "/usr/bin/chromium", "google-chrome", "chrome")


def chromium_path() -> str | None:
    """The installed Chromium to render with (``RLCORE_CHROMIUM``, ``BROWSER_PATH``, then the
    usual names on ``PATH``), or None.  Never a browser of kaleido's own download."""
    for name in (os.environ.get("RLCORE_CHROMIUM"), os.environ.get("BROWSER_PATH"), *CHROMIUM_CANDIDATES):
        if not name:
            continue
        found = shutil.which(name)
        if found and Path(found).is_file():
            return found
    return None


class _Renderer:
    """One kaleido browser on its own event-loop thread, shared by every caller of the process.

    kaleido's own sync server hands results back through one queue, so two threads (two
    Streamlit sessions) could swap them, and it waits forever if the browser dies; here calls
    are serialised by a lock, each waits at most ``timeout``, and a failure closes the browser
    so the next call starts a fresh one.
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._loop = None
        self._kaleido = None

    def _start(self) -> None:
        import kaleido  # imported here: the CSV, GIF and settings exports need no browser

        path = chromium_path()
        if path is None:
            raise InputError("Image export needs Chromium (e.g. `apt-get install chromium`), or its path in "
                             "RLCORE_CHROMIUM; none was found.")
        self._loop = asyncio.new_event_loop()
        threading.Thread(target=self._loop.run_forever, daemon=True, name="kaleido").start()

        async def open_browser():
            k = kaleido.Kaleido(path=path, mathjax=False, timeout=RENDER_TIMEOUT)
            await k.open()
            return k

        self._kaleido = asyncio.run_coroutine_threadsafe(open_browser(), self._loop).result(RENDER_TIMEOUT)

    def close(self) -> None:
        with self._lock:
            self._close()

    def _close(self) -> None:
        if self._kaleido is not None:
            try:
                asyncio.run_coroutine_threadsafe(self._kaleido.close(), self._loop).result(20)
            except Exception:  # noqa: BLE001 - the browser may be gone already
                pass
        if self._loop is not None:
            self._loop.call_soon_threadsafe(self._loop.stop)
        self._loop = self._kaleido = None

    def render(self, fig_dict: dict, opts: dict, timeout: float) -> bytes:
        with self._lock:
            try:
                if self._kaleido is None:
                    self._start()
                job = asyncio.run_coroutine_threadsafe(self._kaleido.calc_fig(fig_dict, opts=opts), self._loop)
                return job.result(timeout)
            except InputError:
                raise
            except Exception as err:  # noqa: BLE001 - any browser failure: say so, start afresh next time
                self._close()
                raise InputError(f"Chromium could not draw the figure ({type(err).__name__}: "
                                 f"{str(err)[:160]}).") from None


_RENDERER = _Renderer()
atexit.register(_RENDERER.close)


def image_size(width: int | None = None, height: int | None = None, scale: float = 1.0) -> tuple[int, int, float]:
    """``(width, height, scale)`` checked: sides in [50, MAX_SIDE] px, scale in (0, MAX_SCALE]."""
    width, height = int(width or PRESENTATION[0]), int(height or PRESENTATION[1])
    if not (50 <= width <= MAX_SIDE and 50 <= height <= MAX_SIDE):
        raise InputError(f"An image is 50 to {MAX_SIDE} pixels a side, not {width} x {height}.")
    if not (isinstance(scale, (int, float)) and 0 < scale <= MAX_SCALE):
        raise InputError(f"The scale must be in (0, {MAX_SCALE:g}], not {scale}.")
    return width, height, float(scale)


def figure_image(fig: go.Figure, format: str = "png", width: int | None = None, height: int | None = None,
                 scale: float = 1.0, timeout: float = RENDER_TIMEOUT, caption: str | None = None) -> bytes:
    """The figure drawn by plotly.js in Chromium as a slide (:func:`slide_figure`): PNG or SVG bytes.

    The layout is drawn at ``width x height`` CSS pixels (default :data:`PRESENTATION`); a PNG
    has ``scale`` times as many pixels a side (``scale=2`` for a sharp 3200 x 1800 slide), an
    SVG is vector and ``scale`` only sets its nominal size.  An animated figure is drawn at the
    frame it opens on.  ``caption`` (the view's settings in one line: method, d, maze) goes
    under the title.  :class:`InputError` when no Chromium is installed or it fails.
    """
    if format not in FORMATS:
        raise InputError(f"Unknown image format {format!r}; one of {', '.join(FORMATS)}.")
    width, height, scale = image_size(width, height, scale)
    fig_dict = slide_figure(fig, caption=caption, vector=format == "svg", size=(width, height))
    opts = dict(format=format, width=width, height=height, scale=scale)
    return _RENDERER.render(fig_dict, opts, timeout)


#: A slide's type sizes (CSS pixels at 1600 x 900), readable from the back of a room: ticks,
#: axis and subplot titles, the title and the caption under it, legend; and the colour bars' thickness.
SLIDE_FONT = dict(tick=20, axis=22, title=30, caption=20, legend=20, annotation=22)
SLIDE_BAR_PX = 24
#: Characters of the caption a line (at 20 px, about 1,400 pixels): longer captions wrap.
CAPTION_LINE = 120
#: Pixels above the plot for the title, and for each line of the caption under it.
SLIDE_TITLE_PX, SLIDE_CAPTION_PX = 56, 28


def wrap_caption(caption: str, width: int = CAPTION_LINE) -> list[str]:
    """``caption`` in lines of at most ``width`` characters, broken after its " · " separators
    (within a part at spaces)."""
    import textwrap

    lines, line = [], ""
    for part in caption.split(" · "):
        piece = part if not line else f"{line} · {part}"
        if len(piece) <= width:
            line = piece
            continue
        if line:
            lines.append(line + " ·")
        wrapped = textwrap.wrap(part, width) or [""]
        lines += wrapped[:-1]
        line = wrapped[-1]
    return lines + ([line] if line else [])


def slide_figure(fig: go.Figure, caption: str | None = None, vector: bool = False,
                 size: tuple[int, int] = PRESENTATION) -> dict:
    """The figure's dict laid out for a slide: white (plotly's "plotly_white" template in place of
    the app's theme), type of :data:`SLIDE_FONT` (ticks 20 px), colour bars :data:`SLIDE_BAR_PX`
    thick, the title bold with ``caption`` (wrapped, :func:`wrap_caption`) under it and the top
    margin made for both; a still of an animation (its frames dropped).  ``vector``: each heatmap
    cell becomes a rectangle (:func:`vector_cells`), so an SVG's map is shapes, not a picture.
    ``size``: the slide's width and height in pixels."""
    import plotly.io as pio

    fig_dict = fig.to_dict()
    fig_dict.pop("frames", None)            # a still: the frame shown, not the animation
    layout = fig_dict.setdefault("layout", {})
    layout.pop("height", None)              # the app's panel height would override the slide's
    layout.pop("width", None)
    layout["template"] = pio.templates["plotly_white"].to_plotly_json()
    layout["font"] = dict(layout.get("font") or {}, size=SLIDE_FONT["tick"], color="#262730")
    for name in [k for k in layout if k.startswith(("xaxis", "yaxis"))]:
        axis = layout[name]
        axis["tickfont"] = dict(axis.get("tickfont") or {}, size=SLIDE_FONT["tick"])
        if isinstance(axis.get("title"), dict):
            axis["title"] = dict(axis["title"], font=dict(axis["title"].get("font") or {}, size=SLIDE_FONT["axis"]))
    for note in layout.get("annotations") or []:
        note["font"] = dict(note.get("font") or {}, size=SLIDE_FONT["annotation"])
    if "legend" in layout or any(t.get("showlegend") is not False for t in fig_dict.get("data", [])):
        layout["legend"] = dict(layout.get("legend") or {}, font=dict(size=SLIDE_FONT["legend"]))
    for trace in fig_dict.get("data", []):
        for holder in (trace, trace.get("marker") or {}):
            if isinstance(holder.get("colorbar"), dict):
                bar = holder["colorbar"]
                holder["colorbar"] = dict(bar, thickness=SLIDE_BAR_PX,
                                          tickfont=dict(bar.get("tickfont") or {}, size=SLIDE_FONT["tick"]))
    for menu in layout.get("updatemenus") or []:
        menu["visible"] = False                # an animation's buttons do nothing on a slide
    for slider in layout.get("sliders") or []:
        slider["visible"] = False
    title = layout.get("title")
    text = (title.get("text") if isinstance(title, dict) else title) or ""
    lines = wrap_caption(caption) if caption else []
    margin = layout.get("margin") or {}
    extra = max(0, int(margin.get("t", 0)) - 60)        # room the figure made for subplot titles
    top = (SLIDE_TITLE_PX if text else 0) + SLIDE_CAPTION_PX * len(lines)
    layout["margin"] = dict(margin, t=top + extra + 16, b=max(int(margin.get("b", 0)), _slide_bottom(fig_dict)))
    if text or lines:
        heading = f"<b>{text}</b>" if text and not text.startswith("<b>") else text
        # plotly.js places the title's first line at y: the caption's lines hang below it
        layout["title"] = dict(text=heading or " ", x=0.0, xref="paper", xanchor="left", y=1 - 12 / size[1],
                               yref="container", yanchor="top", font=dict(size=SLIDE_FONT["title"]),
                               subtitle=dict(text="<br>".join(lines), font=dict(size=SLIDE_FONT["caption"])))
    _slide_bar_lengths(fig_dict, size)
    if vector:
        vector_cells(fig_dict)
    return fig_dict


def _slide_bar_lengths(fig_dict: dict, size: tuple[int, int]) -> None:
    """A map's colour bar measured in pixels (:func:`rlcore.plots.map_bar_px`, for the app's panel)
    measured again for the slide's plot area, so it stays under its map, not wider."""
    from .plots import map_bar_px

    layout = fig_dict["layout"]
    margin = layout.get("margin") or {}
    plot_h = size[1] - margin.get("t", 0) - margin.get("b", 0)
    plot_w = size[0] - margin.get("l", 0) - margin.get("r", 0)
    for trace in fig_dict.get("data", []):
        bar = trace.get("colorbar")
        z = _array(trace.get("z"))
        if isinstance(bar, dict) and bar.get("lenmode") == "pixels" and z is not None and z.ndim == 2:
            bar["len"] = map_bar_px(z.shape, plot_h, plot_w)


def _slide_bottom(fig_dict: dict) -> int:
    """The bottom margin a slide needs: room for a horizontal colour bar and its 20 px ticks."""
    below = any(isinstance(t.get("colorbar"), dict) and t["colorbar"].get("orientation") == "h"
                and t.get("showscale", True) for t in fig_dict.get("data", []))
    return SLIDE_BAR_PX + 2 * SLIDE_FONT["tick"] + 30 if below else 0


def _colour_at(colourscale, u: np.ndarray) -> list[str]:
    """The colours of a plotly colour scale (a name or ``[[position, colour], ...]``) at ``u`` in [0, 1],
    interpolated between its stops as plotly.js does."""
    from plotly.colors import get_colorscale, sample_colorscale

    scale = get_colorscale(colourscale) if isinstance(colourscale, str) else [list(s) for s in colourscale]
    return sample_colorscale(scale, np.clip(u, 0.0, 1.0).tolist())


def vector_cells(fig_dict: dict) -> int:
    """Every heatmap's cells as rectangles (layout shapes under the traces, one per finite cell, in
    the cell's colour on the trace's scale), the heatmap left with no cells to draw but its colour
    bar; so plotly.js's SVG draws the map as shapes rather than one stretched picture.  Returns the
    number of rectangles."""
    shapes = list(fig_dict["layout"].get("shapes") or [])
    n = 0
    for trace in fig_dict.get("data", []):
        if trace.get("type") != "heatmap":
            continue
        z = _array(trace.get("z"))
        if z is None or z.ndim != 2:
            continue
        z = np.asarray(z, dtype=float)
        finite = np.isfinite(z)
        if not finite.any():
            continue
        lo = float(trace["zmin"]) if trace.get("zmin") is not None else float(z[finite].min())
        hi = float(trace["zmax"]) if trace.get("zmax") is not None else float(z[finite].max())
        rows, cols = np.nonzero(finite)
        u = (z[rows, cols] - lo) / (hi - lo) if hi > lo else np.full(rows.size, 0.5)
        colours = _colour_at(trace.get("colorscale") or "Viridis", u)
        x = _array(trace.get("x"))
        y = _array(trace.get("y"))
        dx, dy = float(trace.get("dx", 1.0)), float(trace.get("dy", 1.0))
        xs = (x.astype(float)[cols] if x is not None else float(trace.get("x0", 0.0)) + dx * cols)
        ys = (y.astype(float)[rows] if y is not None else float(trace.get("y0", 0.0)) + dy * rows)
        xref, yref = trace.get("xaxis", "x"), trace.get("yaxis", "y")
        shapes += [dict(type="rect", xref=xref, yref=yref, x0=a - dx / 2, x1=a + dx / 2, y0=b - dy / 2,
                        y1=b + dy / 2, fillcolor=c, line=dict(width=0), layer="below")
                   for a, b, c in zip(xs.tolist(), ys.tolist(), colours)]
        n += rows.size
        # the trace keeps its colour bar (explicit range) and hover-less place, but draws no cells
        trace["z"] = np.full(z.shape, np.nan).tolist()
        trace["zmin"], trace["zmax"] = lo, hi
        trace.pop("text", None)
        trace.pop("customdata", None)
    fig_dict["layout"]["shapes"] = shapes
    return n


# --- The share link as a QR code --------------------------------------------------------------

QR_FORMATS = ("png", "svg")
#: Pixels a module of the QR code's PNG (a 4-module quiet zone around it): a link of ~300
#: characters (version 10, 57 modules) is about 650 pixels square, sharp on a slide.
QR_MODULE_PX = 10
MAX_QR_CHARS = 2000


def qr_code(url: str, format: str = "png") -> bytes:
    """The QR code of ``url`` (segno, error correction M) as PNG or SVG bytes: a slide's way
    to give a room the link to the view.  :class:`InputError` for an unknown format or a
    link longer than :data:`MAX_QR_CHARS` characters."""
    import segno

    if format not in QR_FORMATS:
        raise InputError(f"A QR code is written as {' or '.join(QR_FORMATS)}, not {format!r}.")
    if not url or len(url) > MAX_QR_CHARS:
        raise InputError(f"A QR code holds a link of 1 to {MAX_QR_CHARS} characters, not {len(url)}.")
    out = io.BytesIO()
    segno.make(url, error="m", micro=False).save(out, kind=format, scale=QR_MODULE_PX, border=4)
    return out.getvalue()


# --- Data as CSV -------------------------------------------------------------------------

CSV_COLUMNS = ("trace", "name", "type", "i", "j", "x", "y", "z")


def _array(value) -> np.ndarray | None:
    """A trace's array (numpy, list, or plotly.js typed-array dict) as numpy; None if absent."""
    if value is None:
        return None
    if isinstance(value, dict) and "bdata" in value:
        import base64

        flat = np.frombuffer(base64.b64decode(value["bdata"]), dtype=np.dtype(value["dtype"]))
        shape = value.get("shape")
        return flat.reshape([int(n) for n in str(shape).split(",")]) if shape else flat
    return np.asarray(value, dtype=object if isinstance(value, (list, tuple)) else None)


def _cell(value) -> str:
    """A CSV field: numbers in full precision (``repr``), missing / NaN as empty."""
    if value is None:
        return ""
    if isinstance(value, (float, np.floating)):
        return repr(float(value)) if math.isfinite(value) else ""
    if isinstance(value, (np.integer,)):
        return str(int(value))
    return str(value)


def _texts(values) -> list[str]:
    """A column of CSV fields (:func:`_cell`), formatted a column at a time."""
    arr = np.asarray(values)
    if arr.dtype.kind == "f":
        return ["" if v != v or v in (math.inf, -math.inf) else repr(v) for v in arr.astype(float).tolist()]
    if arr.dtype.kind in "iub":
        return [str(v) for v in arr.tolist()]
    return [_cell(v) for v in arr.tolist()]


def figure_columns(fig: go.Figure) -> list[dict]:
    """Per trace, its data points as columns :data:`CSV_COLUMNS` (lists of CSV fields).

    A trace with ``z`` (a heatmap) gives a row per cell ``z[i][j]`` with its ``x[j]`` and
    ``y[i]`` (the indices when the trace has no x / y); a trace with only ``x`` / ``y``
    (lines, markers) a row per point ``i``.  Numbers are the ones drawn: on a log or
    quantile colour scale a heatmap's ``z`` is the coloured quantity, not the value.
    """
    out = []
    for k, trace in enumerate(fig.data):
        x, y, z = (_array(getattr(trace, a, None)) for a in ("x", "y", "z"))
        if z is not None and z.ndim == 2:
            i, j = np.indices(z.shape).reshape(2, -1)
            cols = dict(i=_texts(i), j=_texts(j), x=_texts(x[j] if x is not None else j),
                        y=_texts(y[i] if y is not None else i), z=_texts(z.ravel()))
        elif x is not None or y is not None:
            n = len(x) if x is not None else len(y)
            blank = [""] * n
            cols = dict(i=_texts(np.arange(n)), j=blank, x=_texts(x if x is not None else np.arange(n)),
                        y=_texts(y) if y is not None else blank, z=_texts(z) if z is not None else blank)
        else:
            continue
        n = len(cols["i"])
        out.append(dict(trace=[str(k)] * n, name=[trace.name or ""] * n, type=[trace.type] * n, **cols))
    return out


def table_csv(columns: dict) -> str:
    """Equal-length columns (name -> sequence) as CSV text, numbers in full precision."""
    names = list(columns)
    arrays = [np.asarray(columns[n]) for n in names]
    if len({len(a) for a in arrays}) > 1:
        raise ValueError("columns of different lengths")
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(names)
    for row in zip(*arrays):
        writer.writerow([_cell(v.item() if isinstance(v, np.generic) else v) for v in row])
    return out.getvalue()


def figure_csv(fig: go.Figure) -> str:
    """The figure's data (:func:`figure_columns`) as CSV text with a header row."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for cols in figure_columns(fig):
        writer.writerows(zip(*(cols[c] for c in CSV_COLUMNS)))
    return out.getvalue()


# --- The credit animation as a GIF ---------------------------------------------------------

WALL_RGB = hex_rgb(WALL_COLOUR)
TEXT_RGB = (38, 39, 48)
MAX_GIF_FRAMES = 600
#: Largest GIF (pixels a frame x frames) drawn, about 60 MB of frames in memory.
MAX_GIF_PIXELS = 60_000_000
#: GIF palette: the colour scale's steps (the app's animation's, :data:`rlcore.plots.COLOUR_LEVELS`),
#: then white, wall grey and the text colour.
N_LEVELS = COLOUR_LEVELS
WHITE, WALL, TEXT = N_LEVELS, N_LEVELS + 1, N_LEVELS + 2


def gif_palette(zrange=(0.0, 1.0)) -> np.ndarray:
    """The ``256 x 3`` palette of :func:`value_frames`' indices on ``zrange``: Viridis, or centred
    at 0 for a range below 0, as the app's animation (:func:`rlcore.plots.level_table`)."""
    palette = np.zeros((256, 3), dtype=np.uint8)
    palette[:N_LEVELS] = level_table(zrange)
    palette[[WHITE, WALL, TEXT]] = [(255, 255, 255), WALL_RGB, TEXT_RGB]
    return palette


def value_frames(grid_shape: tuple[int, int], coords: np.ndarray, values: np.ndarray, zrange=None,
                 cell_px: int = 12, gap_px: int = 8) -> np.ndarray:
    """Palette images ``(frames, H, W)`` (uint8 indices into :func:`gif_palette`) of per-state
    values ``values[f, panel, s]``, the panels side by side.

    Linear colour: the level :func:`rlcore.plots.colour_levels` of Viridis, one range for
    every panel and frame (``zrange``, default the values' range), the levels the app's
    animation draws (:func:`rlcore.plots.animated_state_maps`); walls and non-cell states are wall grey, the gaps
    white.  Each cell is ``cell_px`` pixels square.
    """
    values = np.asarray(values, dtype=float)
    n_frames, n_panels, _ = values.shape
    zrange = zrange if zrange is not None else (float(np.nanmin(values)), float(np.nanmax(values)))
    h, w = grid_shape
    cells = np.flatnonzero(coords[:, 0] >= 0)
    rows, cols = coords[cells, 0], coords[cells, 1]
    grids = np.full((n_frames, n_panels, h, w), WALL, dtype=np.uint8)
    grids[:, :, rows, cols] = colour_levels(values[:, :, cells], zrange)
    grids = grids.repeat(cell_px, axis=2).repeat(cell_px, axis=3)
    panel_w = w * cell_px
    out = np.full((n_frames, h * cell_px, n_panels * panel_w + (n_panels - 1) * gap_px), WHITE, dtype=np.uint8)
    for p in range(n_panels):
        x0 = p * (panel_w + gap_px)
        out[:, :, x0:x0 + panel_w] = grids[:, p]
    return out


def animation_gif(frames, grid_shape: tuple[int, int], coords: np.ndarray, labels: list[str] | None = None,
                  fps: float = 8.0, zrange=None, cell_px: int | None = None) -> bytes:
    """The credit animation (``frames`` of :func:`rlcore.credit.animation_frames`) as GIF bytes.

    One GIF frame per animation frame: the learners' value maps side by side (:func:`value_frames`),
    their names above, ``labels[f]`` (e.g. ``"ep 3 · t 12"``) and the colour scale with its range
    below; ``fps`` frames a second (GIF delays are whole centiseconds), looping.  Cells default to
    about 240 pixels a panel side, fewer for long animations (:data:`MAX_GIF_PIXELS`).
    """
    from PIL import Image, ImageDraw

    values = np.asarray(frames.values)
    n_frames, n_panels, _ = values.shape
    if n_frames > MAX_GIF_FRAMES:
        raise InputError(f"A GIF of {n_frames} frames; at most {MAX_GIF_FRAMES} (choose a larger stride).")
    if not 0.5 <= fps <= 50:
        raise InputError(f"A GIF plays at 0.5 to 50 frames a second, not {fps}.")
    cells = n_frames * n_panels * int(np.prod(grid_shape))
    if cell_px is None:  # about 240 px a panel, smaller when the frames would exceed MAX_GIF_PIXELS
        cell_px = max(2, min(24, 240 // max(grid_shape), math.isqrt(MAX_GIF_PIXELS // max(cells, 1))))
    if cells * int(cell_px) ** 2 > MAX_GIF_PIXELS:
        raise InputError("This animation is too large for a GIF; use fewer frames or a smaller maze.")
    cell_px = int(cell_px)
    if zrange is None:
        zrange = (float(np.nanmin(values)), float(np.nanmax(values)))
    maps = value_frames(grid_shape, coords, values, zrange=zrange, cell_px=cell_px)
    top, bottom = 22, 24
    _, h, w = maps.shape
    panel_w = (w - (n_panels - 1) * 8) // n_panels
    canvas = np.full((h + top + bottom, max(w, 360), ), WHITE, dtype=np.uint8)
    # the colour scale: a bar from lo to hi at the bottom right, its ends labelled
    bar_x0, bar_w = canvas.shape[1] - 150, 100
    canvas[top + h + 8:top + h + 16, bar_x0:bar_x0 + bar_w] = np.linspace(0, N_LEVELS - 1, bar_w).round()
    base = Image.fromarray(canvas, mode="P")
    draw = ImageDraw.Draw(base)
    for p, name in enumerate(frames.labels):
        draw.text((p * (panel_w + 8) + 4, 5), str(name), fill=TEXT)
    draw.text((bar_x0 - 6, top + h + 6), f"{zrange[0]:.3g}", fill=TEXT, anchor="ra")
    draw.text((bar_x0 + bar_w + 6, top + h + 6), f"{zrange[1]:.3g}", fill=TEXT)
    base = np.asarray(base)
    palette = gif_palette(zrange).ravel().tolist()
    images = []
    for f in range(n_frames):
        page = base.copy()
        page[top:top + h, :w] = maps[f]
        image = Image.fromarray(page, mode="P")
        if labels is not None:
            ImageDraw.Draw(image).text((4, top + h + 6), str(labels[f]), fill=TEXT)
        image.putpalette(palette)
        images.append(image)
    out = io.BytesIO()
    images[0].save(out, format="GIF", save_all=True, append_images=images[1:], loop=0,
                   duration=max(20, int(round(1000 / fps))), disposal=1, optimize=False)
    return out.getvalue()


def animation_labels(frames) -> list[str]:
    """The credit animation's frame labels, as its slider shows them: ``"ep 3 · t 12"`` (episode
    3, after its transition 12) in the steps view, ``"episode 3"`` (its end) in the episodes view."""
    if frames.view == "steps":
        return [f"ep {int(e) + 1} · t {int(t)}" for e, t in zip(frames.episode, frames.step)]
    return [f"episode {int(e) + 1}" for e in frames.episode]


def animation_zrange(values) -> tuple[float, float]:
    """The animation's one colour range: from ``min(0, lowest value)`` to the highest, so a map of
    zeros before the first reward is the scale's bottom colour, as later frames' unvisited cells."""
    values = np.asarray(values)
    return min(0.0, float(np.min(values))), float(np.max(values))


def frames_csv(frames, state_names: list[str], labels: list[str] | None = None) -> str:
    """The animation's data: one row per frame and state, a value column per learner."""
    values = np.asarray(frames.values, dtype=float)
    n_frames, n_panels, n_states = values.shape
    columns = {"frame": np.repeat(np.arange(n_frames), n_states),
               "episode": np.repeat(np.asarray(frames.episode) + 1, n_states),
               "step": np.repeat(np.asarray(frames.step), n_states),
               "state": np.tile(np.arange(n_states), n_frames),
               "state_name": np.tile(np.asarray(state_names, dtype=object), n_frames)}
    if labels is not None:
        columns["label"] = np.repeat(np.asarray(labels, dtype=object), n_states)
    for p, name in enumerate(frames.labels):
        columns[str(name)] = values[:, p, :].ravel()
    columns["true"] = np.tile(np.asarray(frames.true_values, dtype=float), n_frames)
    return table_csv(columns)


# --- A view's settings as JSON -----------------------------------------------------------

SETTINGS_KIND = "rlcore view settings"
SETTINGS_VERSION = 1
MAX_SETTINGS_BYTES = 64_000
#: The app's pages (their URL paths) whose settings a file may carry.
PAGES = ("maze", "editor", "representations", "credit", "studies", "control", "deep", "tour", "")


@dataclass(frozen=True)
class ViewSettings:
    """One page's view: its session settings (plain JSON values, keyed as the app's widgets),
    and the environment: a preset name or the text of a maze."""

    page: str
    settings: dict
    env: str | None = None
    maze: str | None = None

    def to_json(self) -> str:
        doc = {"kind": SETTINGS_KIND, "version": SETTINGS_VERSION, "page": self.page}
        doc |= {"env": self.env} if self.maze is None else {"maze": self.maze.split("\n")}
        doc["settings"] = dict(sorted(self.settings.items()))
        return json.dumps(doc, indent=2, ensure_ascii=False) + "\n"


def _plain_json(value) -> bool:
    if isinstance(value, (bool, int, str)):
        return True
    if isinstance(value, float):
        return math.isfinite(value)
    return isinstance(value, list) and all(isinstance(v, (bool, int, str)) or isinstance(v, float)
                                           and math.isfinite(v) for v in value)


def read_settings(text: str | bytes) -> ViewSettings:
    """Parse a settings file (:meth:`ViewSettings.to_json`); :class:`InputError` for anything else.

    The document's shape is checked here (JSON, kind, version, page, an environment, plain
    values) and the maze's rows as every other door checks them (:func:`rlcore.maze.maze_rows`:
    known cells, a rectangle, the size limit; a non-ASCII or control character is refused); what
    each value may be is checked by whoever applies it: the app through its link mechanism
    (appkit/ui.py ``read_link``, the widgets), the CLI by the view it draws.
    """
    if isinstance(text, bytes):
        if len(text) > MAX_SETTINGS_BYTES:
            raise InputError(f"The settings file is larger than {MAX_SETTINGS_BYTES // 1000} kB.")
        text = text.decode("utf-8", errors="replace")
    if len(text) > MAX_SETTINGS_BYTES:
        raise InputError(f"The settings file is larger than {MAX_SETTINGS_BYTES // 1000} kB.")

    def refuse(name):
        raise ValueError(f"{name} is not a number")

    try:
        doc = json.loads(text, parse_constant=refuse)
    except (ValueError, RecursionError) as err:
        raise InputError(f"The settings file is not JSON ({str(err)[:80]}).") from None
    if not isinstance(doc, dict) or doc.get("kind") != SETTINGS_KIND:
        raise InputError(f"Not a settings file: a JSON object with \"kind\": \"{SETTINGS_KIND}\" is expected.")
    if doc.get("version") != SETTINGS_VERSION:
        raise InputError(f"Settings of version {str(doc.get('version'))[:20]}; this app reads version "
                         f"{SETTINGS_VERSION}.")
    unknown = sorted(set(doc) - {"kind", "version", "page", "env", "maze", "settings"})
    if unknown:
        raise InputError(f"Unknown entries in the settings file: {', '.join(unknown)[:80]}.")
    page = doc.get("page")
    if page not in PAGES:
        raise InputError(f"Unknown page {str(page)[:40]!r} in the settings file.")
    settings = doc.get("settings", {})
    if not isinstance(settings, dict) or not all(isinstance(k, str) for k in settings):
        raise InputError("\"settings\" must be an object of names and values.")
    bad = [k for k, v in settings.items() if not _plain_json(v)]
    if bad:
        raise InputError(f"Settings that are not plain values: {', '.join(bad)[:80]}.")
    env, maze = doc.get("env"), doc.get("maze")
    if (env is None) == (maze is None):
        raise InputError("The settings file needs either \"env\" (a preset) or \"maze\" (its rows).")
    if env is not None and not isinstance(env, str):
        raise InputError("\"env\" must be a preset's name.")
    if maze is not None:
        if isinstance(maze, list) and all(isinstance(r, str) for r in maze):
            maze = "\n".join(maze)
        if not isinstance(maze, str):
            raise InputError("\"maze\" must be the maze's rows (a list of strings).")
        maze = "\n".join(maze_rows(maze))
    return ViewSettings(page, settings, env=env, maze=maze)
