"""Editing mazes as text, and packing a maze into a link.

Pure functions on the maze format of :mod:`rlcore.maze` (one character per cell, rows
of equal length), used by the app's maze editor and its shareable links.  None of them
validates the maze as an environment: :func:`rlcore.parse_maze` does that.
"""

from __future__ import annotations

import base64
import binascii
import zlib

import numpy as np

from .errors import InputError
from .maze import (CELL_CHARS, DANGER, GOAL, MAX_CELL_REWARD, MAX_CELLS, START, WALL, GridDynamics, Maze, maze_rows,
                   reward_line, split_rewards)

#: Longest packed maze accepted from a link (characters of base64url).  A maze of
#: MAX_CELLS cells packs to a few kB at most; anything longer is not one of ours.
MAX_PACKED_CHARS = 20_000


def grid_rows(text: str, max_cells: int = MAX_CELLS) -> list[str]:
    """The lines of a maze text: its rows (rectangular, known characters, at most ``max_cells``),
    then its reward lines (:mod:`rlcore.maze`).

    The lines :func:`rlcore.maze.maze_rows` reads (byte-order mark, CRLF or CR, trailing
    spaces tolerated), laxer than :func:`rlcore.parse_maze` (no goal or free cell needed):
    an editor shows a half-drawn maze.  Raises :class:`InputError` otherwise.
    """
    return maze_rows(text, max_cells)


def split_maze(text: str, max_cells: int = MAX_CELLS) -> tuple[list[str], dict]:
    """``(rows, rewards)``: the grid's rows and ``{(row, col): reward}`` of its reward lines
    (a reward on a wall or outside the grid is refused, as :func:`rlcore.parse_maze` refuses it)."""
    rows, rewards = split_rewards(grid_rows(text, max_cells))
    return rows, dict(rewards)


def join_maze(rows: list[str], rewards: dict) -> str:
    """The maze text of ``rows`` and the rewards of its cells that are not walls, in row-major order."""
    kept = sorted((cell, v) for cell, v in rewards.items()
                  if cell[0] < len(rows) and cell[1] < len(rows[0]) and rows[cell[0]][cell[1]] != WALL)
    return "\n".join(list(rows) + [reward_line(cell, v) for cell, v in kept])


#: The reward a painted goal or danger cell pays unless given its own (thesis §4.3.1, §5.4).
KIND_REWARDS = {GOAL: GridDynamics.goal_reward, DANGER: GridDynamics.danger_reward}


def paint(text: str, cells, kind: str, reward: float | None = None) -> str:
    """``text`` with every ``(row, col)`` of ``cells`` set to the character ``kind``.

    A maze has at most one start, so painting ``S`` moves the start: earlier ``S``
    cells become free.  Cells outside the grid are ignored.  A painted cell loses its own
    reward; ``reward`` (a goal's value, a danger cell's cost) gives it one, written only where
    it differs from the kind's own (:data:`KIND_REWARDS`; ``0`` for the other kinds).
    """
    if kind not in CELL_CHARS:
        raise InputError(f"Unknown cell kind {kind!r}; use # . ~ G X S.")
    if reward is not None and (kind == WALL or not abs(reward) <= MAX_CELL_REWARD):
        raise InputError(f"A reward belongs to a cell an agent can enter, of at most {MAX_CELL_REWARD:,} in size.")
    rows, rewards = split_maze(text)
    grid = [list(row) for row in rows]
    h, w = len(grid), len(grid[0])
    inside = [(int(r), int(c)) for r, c in cells if 0 <= int(r) < h and 0 <= int(c) < w]
    if kind == START and inside:
        grid = [["." if ch == START else ch for ch in row] for row in grid]
        inside = inside[-1:]
    for r, c in inside:
        grid[r][c] = kind
        rewards.pop((r, c), None)
        if reward is not None and float(reward) != KIND_REWARDS.get(kind, 0.0):
            rewards[(r, c)] = float(reward)
    return join_maze(["".join(row) for row in grid], rewards)


def resize(text: str, rows: int, cols: int, max_cells: int = MAX_CELLS) -> str:
    """The maze grown or cut to ``rows`` x ``cols`` at the bottom and the right.

    New cells are free.  A maze enclosed by a ring of walls stays enclosed: its
    interior is resized and the ring redrawn around it.
    """
    if rows < 1 or cols < 1:
        raise InputError("A maze needs at least one row and one column.")
    if rows * cols > max_cells:
        raise InputError(f"{rows} x {cols} = {rows * cols} cells; the limit is {max_cells}.")
    old, rewards = split_maze(text, max_cells=max_cells)
    h, w = len(old), len(old[0])
    walled = h >= 3 and w >= 3 and set(old[0] + old[-1] + "".join(r[0] + r[-1] for r in old)) == {WALL}
    if walled and rows >= 3 and cols >= 3:
        inner = [row[1:-1] for row in old[1:-1]]
        body = [(inner[r] if r < len(inner) else "").ljust(cols - 2, ".")[: cols - 2] for r in range(rows - 2)]
        return join_maze([WALL * cols] + [WALL + row + WALL for row in body] + [WALL * cols], rewards)
    return join_maze([(old[r] if r < h else "").ljust(cols, ".")[:cols] for r in range(rows)], rewards)


def changed_cells(before: str, after: str) -> list[tuple[int, int, str, str]]:
    """``(row, col, old, new)`` for each cell that differs, in kind or in its own reward (cells outside
    one grid count as walls)."""
    (a, ra), (b, rb) = split_maze(before), split_maze(after)
    h, w = max(len(a), len(b)), max(len(a[0]), len(b[0]))

    def at(g, r, c):
        """The cell's character, with its own reward when it has one (``G=50``)."""
        rewards = ra if g is a else rb
        ch = g[r][c] if r < len(g) and c < len(g[0]) else WALL
        return f"{ch}={rewards[(r, c)]:g}" if (r, c) in rewards else ch

    return [(r, c, at(a, r, c), at(b, r, c)) for r in range(h) for c in range(w) if at(a, r, c) != at(b, r, c)]


def value_change(before: Maze, v_before: np.ndarray, after: Maze, v_after: np.ndarray) -> np.ndarray:
    """Per state of ``after``: ``V_after(s) - V_before(s)`` on the same cell; NaN where
    the cell was not a state before (it was a wall or outside the grid)."""
    old = {cell: i for i, cell in enumerate(before.cells())}
    v_before = np.asarray(v_before, float)
    return np.array([v_after[s] - v_before[old[cell]] if cell in old else np.nan
                     for s, cell in enumerate(after.cells())])


def pack_maze(text: str) -> str:
    """A maze text as a compact link-safe token: zlib, then unpadded base64url.

    Any ASCII text packs (the link's reader, :func:`unpack_maze` then :func:`grid_rows`, checks
    the cells); anything else is no maze and raises :class:`InputError`."""
    try:
        raw = text.encode("ascii")
    except UnicodeEncodeError as err:
        raise InputError(f"A maze is ASCII text (# . ~ G X S), not {text[err.start]!r}.") from None
    return base64.urlsafe_b64encode(zlib.compress(raw, 9)).rstrip(b"=").decode("ascii")


def unpack_maze(token: str, max_cells: int = MAX_CELLS) -> str:
    """The maze text of :func:`pack_maze`'s token; :class:`InputError` for anything else.

    Bounded both ways: a token over :data:`MAX_PACKED_CHARS` is refused before decoding,
    and decompression stops past the largest text a maze of ``max_cells`` can have (so a
    small "zip bomb" cannot expand in memory).
    """
    if len(token) > MAX_PACKED_CHARS:
        raise InputError(f"The maze in the link is {len(token):,} characters long; at most "
                         f"{MAX_PACKED_CHARS:,} are accepted.")
    if not token or any(ch not in _B64URL for ch in token):
        raise InputError("The maze in the link is not base64url text.")
    try:
        packed = base64.urlsafe_b64decode(token + "=" * (-len(token) % 4))
        limit = 2 * max_cells + 2  # every cell and a newline after each
        inflater = zlib.decompressobj()
        raw = inflater.decompress(packed, limit)
        if inflater.unconsumed_tail or not inflater.eof:
            raise InputError("The maze in the link is too large or cut short.")
        return raw.decode("ascii")
    except (binascii.Error, zlib.error, UnicodeDecodeError, ValueError) as err:
        if isinstance(err, InputError):
            raise
        raise InputError("The maze in the link cannot be decoded.") from err


_B64URL = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_")
