"""The credit animation as a GIF or an MP4 for slides: the three learners' maps and the true V, with
the goal, the start, the agent's recent path and a mark on every reward.

Each movie frame is one animation frame (:class:`rlcore.credit.Frames`) drawn with Pillow: four
panels (TD(0), TD(λ), ET(λ), the true V) on one linear colour scale that clips nothing
(:func:`rlcore.credit.figures.value_range`), walls grey; the goal cells carry a gold star
(:data:`GOAL_RGB`), the start cells a white ring (:data:`START_RGB`), the episode's recent path a
magenta line ending in a dot at the agent (:data:`PATH_RGB`); a frame where a reward arrived draws a
gold ring round the agent (:data:`REWARD_RGB`) and "★ reward" beside its label.  The colour bar below
states the scale's ends.  GIF by Pillow; MP4 (H.264, yuv420p) by the ffmpeg that imageio-ffmpeg ships.
"""

from __future__ import annotations

import io
import math
import os
import tempfile

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from .figures import REWARD_MARK, TRUE_TITLE, frame_labels, value_range

GOAL_RGB = (255, 215, 0)
START_RGB = (255, 255, 255)
PATH_RGB = (255, 79, 216)
REWARD_RGB = (255, 170, 0)
WALL_RGB = (59, 59, 59)
BACKGROUND_RGB = (255, 255, 255)
TEXT_RGB = (20, 20, 20)
#: A panel's side in pixels, about (fewer pixels a cell on a large grid, at least :data:`MIN_CELL_PX`).
PANEL_PX = 240
MIN_CELL_PX = 3
#: The largest movie the app makes (pixels x frames): a default run is far below it.
MAX_MOVIE_PIXELS = 400_000_000
GAP_PX, TOP_PX, BOTTOM_PX = 8, 44, 40
FORMATS = ("gif", "mp4")


def goal_cells(mdp: FiniteMDP, kinds: np.ndarray | None) -> np.ndarray:
    """The goal's states: the maze's ``G`` cells, or (the open world) the cells from which a move ends the episode."""
    if kinds is not None and (kinds == "G").any():
        return np.flatnonzero(kinds == "G")
    ends = np.flatnonzero(mdp.terminal)
    into_end = sum(np.asarray(Pa[:, ends].sum(axis=1)).ravel() for Pa in mdp.P)
    return np.flatnonzero((into_end > 0) & ~mdp.terminal & (mdp.coords[:, 0] >= 0))


def start_cells(mdp: FiniteMDP, kinds: np.ndarray | None) -> np.ndarray:
    """The start's states: the maze's ``S`` cell, or a start distribution on at most four cells (none
    when episodes start anywhere)."""
    if kinds is not None and (kinds == "S").any():
        return np.flatnonzero(kinds == "S")
    support = np.flatnonzero(mdp.start_distribution() > 0)
    return support if support.size <= 4 else np.zeros(0, int)


def _font(size: int):
    from PIL import ImageFont

    return ImageFont.load_default(size=size)


def _cell_px(grid_shape) -> int:
    return max(MIN_CELL_PX, PANEL_PX // max(grid_shape))


#: The movie's palette: :data:`LEVELS` steps of the value scale, then the marks' and the page's colours.
LEVELS = 240
WALL, BACKGROUND, TEXT, GOAL, GOAL_EDGE, PATH, REWARD, START = range(LEVELS, LEVELS + 8)


def palette() -> np.ndarray:
    """The movie's 256 colours (RGB, uint8): the value scale (Viridis, :func:`rlcore.plots.colour_table`
    in :data:`LEVELS` steps) and the marks' colours at their indices (``WALL``, ``GOAL`` ...)."""
    from .. import plots

    table = np.zeros((256, 3), np.uint8)
    table[:LEVELS] = plots.colour_table(LEVELS)
    for index, rgb in ((WALL, WALL_RGB), (BACKGROUND, BACKGROUND_RGB), (TEXT, TEXT_RGB), (GOAL, GOAL_RGB),
                       (GOAL_EDGE, (90, 74, 0)), (PATH, PATH_RGB), (REWARD, REWARD_RGB), (START, START_RGB)):
        table[index] = rgb
    return table


def movie_frames(mdp: FiniteMDP, frames, kinds: np.ndarray | None = None, cell_px: int | None = None):
    """The movie's frames as palette images (``H x W`` uint8 indices into :func:`palette`), one per
    animation frame, and the layout ``{"cell": px, "origins": [(x, y) of each panel's top-left], ...}``
    (the tests find the marks by it).  Drawn in the palette, so a GIF needs no quantising."""
    from PIL import Image, ImageDraw

    from .. import plots

    h, w = mdp.grid_shape
    cell = int(cell_px or _cell_px(mdp.grid_shape))
    n_frames, n_learners, _ = frames.values.shape
    panels = n_learners + 1
    width = panels * w * cell + (panels - 1) * GAP_PX
    height = TOP_PX + h * cell + BOTTOM_PX
    if width * height * n_frames > MAX_MOVIE_PIXELS:
        raise InputError(f"A movie of {n_frames} frames of {width} x {height} pixels is too large; use a larger "
                         "stride or a smaller window.")
    zrange = value_range(frames)
    on_grid = np.flatnonzero(mdp.coords[:, 0] >= 0)
    rows, cols = mdp.coords[on_grid, 0], mdp.coords[on_grid, 1]
    origins = [(p * (w * cell + GAP_PX), TOP_PX) for p in range(panels)]
    goals, starts = goal_cells(mdp, kinds), start_cells(mdp, kinds)
    labels = frame_labels(frames)
    titles = list(frames.labels) + [TRUE_TITLE]
    small, large = _font(13), _font(15)

    def centre(p, s):
        x0, y0 = origins[p]
        return x0 + (mdp.coords[s, 1] + 0.5) * cell, y0 + (mdp.coords[s, 0] + 0.5) * cell

    def paste_panel(canvas, p, values):
        grid = np.full((h, w), WALL, np.uint8)
        grid[rows, cols] = plots.colour_levels(values[on_grid], zrange, LEVELS)
        x0, y0 = origins[p]
        canvas[y0:y0 + h * cell, x0:x0 + w * cell] = np.repeat(np.repeat(grid, cell, axis=0), cell, axis=1)

    def star(draw, x, y, r):
        points = [(x + (r if k % 2 == 0 else r * 0.45) * math.sin(k * math.pi / 5),
                   y - (r if k % 2 == 0 else r * 0.45) * math.cos(k * math.pi / 5)) for k in range(10)]
        draw.polygon(points, fill=GOAL, outline=GOAL_EDGE)

    def ring(draw, x, y, r, colour, width):
        draw.ellipse([x - r, y - r, x + r, y + r], outline=colour, width=width)

    # What every frame shares: the true V's map, titles, the colour bar and its ends.
    base = np.full((height, width), BACKGROUND, np.uint8)
    paste_panel(base, n_learners, np.asarray(frames.true_values, float))
    bar_w = min(width // 2, 300)
    bar_x, bar_y = width - bar_w - 60, TOP_PX + h * cell + 12
    base[bar_y:bar_y + 10, bar_x:bar_x + bar_w] = np.linspace(0, LEVELS - 1, bar_w).round().astype(np.uint8)
    base_image = Image.fromarray(base, "P")
    draw = ImageDraw.Draw(base_image)
    for p, title in enumerate(titles):
        draw.text((origins[p][0], TOP_PX - 18), title, fill=TEXT, font=small)
    draw.text((bar_x - 6, bar_y + 5), f"{zrange[0]:.3g}", fill=TEXT, font=small, anchor="rm")
    draw.text((bar_x + bar_w + 6, bar_y + 5), f"{zrange[1]:.3g}", fill=TEXT, font=small, anchor="lm")
    draw.text((0, bar_y - 1), "value (one scale, nothing clipped)", fill=TEXT, font=small)
    base = np.asarray(base_image)

    out = []
    for f in range(n_frames):
        canvas = base.copy()
        for p in range(n_learners):
            paste_panel(canvas, p, np.asarray(frames.values[f, p], float))
        image = Image.fromarray(canvas, "P")
        draw = ImageDraw.Draw(image)
        label = labels[f].removeprefix(f"{REWARD_MARK} ")      # Pillow's own font has no star: one is drawn
        draw.text((0, 4), f"frame {f + 1} of {n_frames}: {label}", fill=TEXT, font=large)
        if frames.marked[f]:
            end = draw.textlength(f"frame {f + 1} of {n_frames}: {label}", font=large)
            star(draw, end + 16, 13, 8)
            draw.text((end + 28, 4), "reward", fill=TEXT, font=large)
        for p in range(panels):
            for s in starts:
                ring(draw, *centre(p, s), max(2.0, 0.32 * cell), START, max(1, cell // 8))
            for s in goals:
                star(draw, *centre(p, s), max(2.5, 0.42 * cell))
        path = frames.trajectory(f) if frames.paths is not None else np.zeros(0, int)
        path = [s for s in path if mdp.coords[s, 0] >= 0]
        for p in range(n_learners if path else 0):
            points = [centre(p, s) for s in path]
            if len(points) > 1:
                draw.line(points, fill=PATH, width=max(2, cell // 6))
            x, y = points[-1]
            r = max(2.0, 0.22 * cell)
            draw.ellipse([x - r, y - r, x + r, y + r], fill=PATH)
            if frames.marked[f]:
                ring(draw, x, y, max(3.0, 0.5 * cell), REWARD, max(2, cell // 5))
        out.append(np.asarray(image))
    return out, {"cell": cell, "origins": origins, "width": width, "height": height}


def movie_bytes(images: list[np.ndarray], fmt: str, fps: float) -> bytes:
    """``images`` (palette images of :func:`movie_frames`) as a looping GIF or an H.264 MP4 at ``fps``
    frames a second."""
    if fmt not in FORMATS:
        raise InputError(f"A movie is a .gif or an .mp4, not .{fmt}.")
    if not 0.5 <= fps <= 50:
        raise InputError(f"A movie plays at 0.5 to 50 frames a second, not {fps}.")
    colours = palette()
    if fmt == "gif":
        from PIL import Image

        flat = colours.ravel().tolist()
        pictures = []
        for a in images:
            picture = Image.fromarray(a, "P")
            picture.putpalette(flat)
            pictures.append(picture)
        buffer = io.BytesIO()
        pictures[0].save(buffer, format="GIF", save_all=True, append_images=pictures[1:], loop=0,
                         duration=max(20, round(1000 / fps / 10) * 10), optimize=False)
        return buffer.getvalue()
    import imageio_ffmpeg

    h, w = images[0].shape[:2]
    padded_w, padded_h = w + (-w) % 16, h + (-h) % 16       # H.264 in yuv420p: blocks of 16 pixels
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "animation.mp4")
        writer = imageio_ffmpeg.write_frames(path, (padded_w, padded_h), fps=fps, codec="libx264",
                                             pix_fmt_out="yuv420p", quality=7, macro_block_size=1,
                                             output_params=["-preset", "ultrafast", "-movflags", "+faststart"],
                                             ffmpeg_log_level="error")
        writer.send(None)
        for a in images:
            frame = np.full((padded_h, padded_w, 3), 255, np.uint8)
            frame[:h, :w] = colours[a]
            writer.send(frame.tobytes())
        writer.close()
        with open(path, "rb") as f:
            return f.read()


def animation_movie(mdp: FiniteMDP, frames, maze=None, fmt: str = "gif", fps: float = 8.0,
                    cell_px: int | None = None) -> bytes:
    """The credit animation's ``frames`` on ``mdp`` (``maze`` gives its goal and start cells) as GIF or MP4 bytes."""
    from ..maze import cell_kinds

    if mdp.grid_shape is None:
        raise InputError("Only a grid environment's animation makes a movie.")
    kinds = cell_kinds(maze) if maze is not None else None
    images, _ = movie_frames(mdp, frames, kinds, cell_px)
    return movie_bytes(images, fmt, fps)
