"""The credit animation as GIF and MP4 (rlcore.credit.movie): each opens (Pillow, ffmpeg through
imageio-ffmpeg), has a frame per animation frame, the goal, start, agent path and reward marks
where the frames put them, and the page's default runs stay under 10 MB."""

import io

import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image

import rlcore
from rlcore.credit import movie
from rlcore.maze import cell_kinds
from rlcore.views import credit as credit_view

from golden_views import TWELVE

LIMIT = 10 * 2**20


def default_run(name: str):
    """``(mdp, maze, frames)``: the Credit page's opening animation at its defaults."""
    if name == "open-world":
        mdp, maze, settings = rlcore.load_env("open-world"), None, {}
    else:
        maze = rlcore.parse_maze(TWELVE, "drawn")
        mdp, settings = rlcore.maze_to_mdp(maze, rlcore.GridDynamics()), {"cr_env": "the sidebar's environment"}
    data = credit_view.compute((mdp, maze), credit_view.inputs(settings, "learn"))
    return mdp, maze, credit_view.shown_frames(settings, data)


@pytest.fixture(scope="module")
def drawn():
    return default_run("drawn")


def region(image: np.ndarray, layout: dict, panel: int, cell_rc) -> np.ndarray:
    px = layout["cell"]
    x0, y0 = layout["origins"][panel]
    r, c = cell_rc
    return image[y0 + r * px:y0 + (r + 1) * px, x0 + c * px:x0 + (c + 1) * px]


def has(colour, pixels: np.ndarray, tol: int = 0) -> bool:
    return bool((np.abs(pixels.astype(int) - np.array(colour)).max(axis=-1) <= tol).any())


def centre(pixels: np.ndarray) -> np.ndarray:
    h, w = pixels.shape[:2]
    return pixels[h // 2 - 1:h // 2 + 2, w // 2 - 1:w // 2 + 2]


def marks(mdp, maze, frames, images, layout, tol=0):
    """Check every mark on ``images`` (RGB frames as the movie was given them, or decoded)."""
    goal, start = movie.goal_cells(mdp, cell_kinds(maze)), movie.start_cells(mdp, cell_kinds(maze))
    assert goal.size == 1 and start.size == 1
    true_panel = len(frames.labels)
    first = images[0]
    assert has(movie.GOAL_RGB, centre(region(first, layout, true_panel, mdp.coords[goal[0]])), tol)
    assert has(movie.START_RGB, region(first, layout, true_panel, mdp.coords[start[0]]), tol)
    assert not has(movie.START_RGB, region(first, layout, true_panel, mdp.coords[goal[0]]), tol)
    reward = int(np.argmax(frames.marked))
    quiet = next(f for f in range(len(frames.t)) if not frames.marked[f])
    for f in (reward, quiet):
        head = frames.trajectory(f)[-1]            # the agent, at the end of its recent path
        cell = region(images[f], layout, 0, mdp.coords[head])
        assert has(movie.PATH_RGB, centre(cell), tol)
        ring = region(images[f], layout, 1, mdp.coords[head])
        assert has(movie.REWARD_RGB, ring, tol) == bool(frames.marked[f]), f


def test_a_gif_of_the_drawn_two_room_has_its_frames_and_marks_and_fits(drawn):
    mdp, maze, frames = drawn
    indexed, layout = movie.movie_frames(mdp, frames, cell_kinds(maze))
    lut = movie.palette()
    marks(mdp, maze, frames, [lut[a] for a in indexed], layout)
    data = movie.animation_movie(mdp, frames, maze, "gif", fps=8)
    assert len(data) <= LIMIT
    gif = Image.open(io.BytesIO(data))
    assert gif.n_frames == len(frames.t) and gif.size == (layout["width"], layout["height"])
    assert gif.info["duration"] == 120 and gif.info["loop"] == 0          # 8 frames/s in whole centiseconds
    decoded = []
    for f in range(gif.n_frames):
        gif.seek(f)
        decoded.append(np.asarray(gif.convert("RGB")))
    marks(mdp, maze, frames, decoded, layout)                # the file's own pixels


def test_an_mp4_of_the_drawn_two_room_opens_with_its_frames_and_marks_and_fits(drawn, tmp_path):
    mdp, maze, frames = drawn
    data = movie.animation_movie(mdp, frames, maze, "mp4", fps=16)
    assert len(data) <= LIMIT and data[4:8] == b"ftyp"
    layout = movie.movie_frames(mdp, frames, cell_kinds(maze))[1]
    path = tmp_path / "cr_anim.mp4"
    path.write_bytes(data)
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    w, h = meta["size"]
    assert w >= layout["width"] and h >= layout["height"] and meta["fps"] == 16
    decoded = [np.frombuffer(b, np.uint8).reshape(h, w, 3) for b in reader]
    assert len(decoded) == len(frames.t)
    marks(mdp, maze, frames, decoded, layout, tol=60)          # lossy: colours within a tolerance


def test_the_open_worlds_default_movies_fit_and_mark_its_goal_corner():
    mdp, maze, frames = default_run("open-world")
    goal = movie.goal_cells(mdp, None)
    assert [tuple(mdp.coords[g]) for g in goal] == [(9, 9)]           # bottom-right ends the episode (§6.4.1)
    assert [tuple(mdp.coords[s]) for s in movie.start_cells(mdp, None)] == [(0, 0)]
    for fmt in movie.FORMATS:
        assert 0 < len(movie.animation_movie(mdp, frames, None, fmt, fps=8)) <= LIMIT


def test_bad_movie_requests_are_refused_with_a_reason(drawn):
    mdp, maze, frames = drawn
    with pytest.raises(rlcore.InputError, match="frames a second"):
        movie.animation_movie(mdp, frames, maze, "gif", fps=0.1)
    with pytest.raises(rlcore.InputError, match="gif"):
        movie.movie_bytes([np.zeros((4, 4), np.uint8)], "avi", 8)
