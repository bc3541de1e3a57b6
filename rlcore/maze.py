"""Grid mazes: the plain-text format and the dynamics of thesis §4.3.1.

Format: one character per cell, rows of equal length.

======  =====================================================================
``#``   wall (not a state)
``.``   free cell
``~``   difficult access: a move into it succeeds w.p. ``difficult_success``
``G``   goal: ``goal_reward`` on entering it, terminal
``X``   danger: ``danger_reward`` on entering it
``S``   start (optional; otherwise episodes start anywhere)
======  =====================================================================

After the grid, optional reward lines ``reward <row>,<col> <value>`` give one cell its own
reward on entering it (a goal's value, a danger cell's cost; e.g. ``reward 9,10 50``): a maze
without them is the maze it always was (G pays ``goal_reward``, X ``danger_reward``).

Dynamics (§4.3.1): four actions (up, right, down, left); a possible move succeeds
with probability ``success`` (``difficult_success`` into a ``~`` cell), otherwise the
agent stays; a move into a wall or off the grid leaves it in place.  Rewards are paid
when the agent moves into a different cell; a failed move or a bump pays nothing.
States are the non-wall cells in row-major order.
"""

from __future__ import annotations

import re
from collections import deque
from dataclasses import dataclass

import numpy as np

from . import _lazy as lazy
from .errors import InputError
from .mdp import FiniteMDP

sp = lazy.module("scipy.sparse")

WALL, FREE, DIFFICULT, GOAL, DANGER, START = "#", ".", "~", "G", "X", "S"
CELL_CHARS = frozenset(WALL + FREE + DIFFICULT + GOAL + DANGER + START)
ACTION_NAMES = ("up", "right", "down", "left")
ACTION_DELTAS = ((-1, 0), (0, 1), (1, 0), (0, -1))
#: The label :func:`room_labels` gives a doorway cell.
DOORWAY = "doorway"

#: Largest maze a user may load (cells, walls included): keeps every exact solver
#: and sparse eigensolver well under a second on the server. The thesis's largest,
#: the 100x50 three-room, has 5,000.
MAX_CELLS = 10_000


#: A reward line (module docstring): a cell's own reward on entering it.
REWARD_LINE = re.compile(r"reward (\d{1,5}),(\d{1,5}) (-?\d{1,7}(?:\.\d{1,6})?)")
#: Largest size of a cell's own reward.
MAX_CELL_REWARD = 1_000_000


def reward_line(cell: tuple[int, int], value: float) -> str:
    """The reward line of ``cell``: ``reward r,c value`` (a whole value without its ``.0``)."""
    return f"reward {cell[0]},{cell[1]} {int(value) if float(value).is_integer() else round(float(value), 6)}"


@dataclass(frozen=True)
class Maze:
    """A parsed maze: ``rows`` is the layout, one string per row (hashable, for caching);
    ``rewards`` the cells' own rewards on entering them, ``((row, col), value)`` in row-major
    order (the reward lines of the module docstring)."""

    rows: tuple[str, ...]
    name: str = "maze"
    rewards: tuple[tuple[tuple[int, int], float], ...] = ()

    @property
    def shape(self) -> tuple[int, int]:
        return len(self.rows), len(self.rows[0])

    def cells(self) -> list[tuple[int, int]]:
        """Non-wall cells in row-major order: the states."""
        return [(r, c) for r, row in enumerate(self.rows) for c, ch in enumerate(row) if ch != WALL]

    def count(self, chars: str) -> int:
        return sum(row.count(ch) for row in self.rows for ch in chars)

    @property
    def text(self) -> str:
        return "\n".join(self.rows + tuple(reward_line(cell, v) for cell, v in self.rewards))


@dataclass(frozen=True)
class GridDynamics:
    """Parameters of the grid dynamics and rewards (defaults from thesis §4.3.1, §5.4)."""

    success: float = 0.9
    difficult_success: float = 0.2
    goal_reward: float = 100.0
    danger_reward: float = -10.0
    gamma: float = 0.9

    def __post_init__(self):
        for name in ("success", "difficult_success"):
            v = getattr(self, name)
            if not 0.0 < v <= 1.0:
                raise InputError(f"{name} must be in (0, 1], got {v}.")
        if not 0.0 < self.gamma <= 1.0:
            raise InputError(f"gamma must be in (0, 1], got {self.gamma}.")


def parse_maze(text: str, name: str = "maze", max_cells: int = MAX_CELLS,
               require_goal: bool = True) -> Maze:
    """Parse and validate a maze; every problem raises :class:`InputError`.

    Accepts what text editors write (see :func:`maze_rows`): a UTF-8 byte-order mark,
    CRLF, CR-only or LF line endings, spaces and tabs at the end of a line, and blank
    lines before and after the maze.  Everything else that is not a rectangle of
    ``# . ~ G X S`` with a free cell, at most one start and (``require_goal``) a
    reachable goal is refused with a message saying what is wrong.
    """
    rows, rewards = split_rewards(maze_rows(text, max_cells))
    maze = Maze(tuple(rows), name, rewards)
    flat = "".join(maze.rows)
    if flat.count(WALL) == len(flat):
        raise InputError("The maze has no free cell.")
    if flat.count(START) > 1:
        raise InputError("The maze has more than one start cell S.")
    if require_goal:
        if GOAL not in flat:
            raise InputError("The maze has no goal cell G.")
        if not _goal_reachable(maze):
            raise InputError("No cell can reach the goal: it is walled in.")
    return maze


def max_text_chars(max_cells: int = MAX_CELLS) -> int:
    """Longest maze text accepted for ``max_cells`` cells: 6 characters a cell, room for a
    one-column maze written with CRLF and trailing spaces (64,000 for :data:`MAX_CELLS`)."""
    return 6 * max_cells + 4_000


#: Longest maze text accepted by default (characters; a file or a paste of that many bytes).
MAX_TEXT_CHARS = max_text_chars(MAX_CELLS)


def maze_rows(text: str, max_cells: int = MAX_CELLS) -> list[str]:
    """The rows of a maze text: a rectangle of known cell characters, at most ``max_cells``,
    then its reward lines (module docstring; their spaces collapsed), each checked.

    Tolerated, as editors write them: one leading byte-order mark (U+FEFF), ``\\r\\n`` or a
    lone ``\\r`` as line ends, spaces and tabs at the end of each line, blank lines before
    and after the maze.  Not tolerated: a blank line inside the maze, any other character
    (a space or tab inside a row, NUL, non-ASCII).  The size is checked before any work
    that grows with it, so a huge text or a huge row is refused in microseconds.
    """
    if not isinstance(text, str):
        raise InputError(f"A maze must be text, not {type(text).__name__}.")
    limit = max_text_chars(max_cells)
    if len(text) > limit:
        raise InputError(f"The maze text has {len(text):,} characters; at most {limit:,} are accepted "
                         f"(a maze has at most {max_cells:,} cells).")
    if text.startswith("\ufeff"):
        text = text[1:]
    lines = [line.rstrip(" \t") for line in text.replace("\r\n", "\n").replace("\r", "\n").split("\n")]
    while lines and not lines[-1]:
        lines.pop()
    first = next((i for i, line in enumerate(lines) if line), len(lines))
    lines = lines[first:]
    n_grid = len(lines)
    while n_grid and lines[n_grid - 1].startswith("reward"):
        n_grid -= 1
    rewards = [" ".join(line.split()) for line in lines[n_grid:]]
    for line in rewards:
        if not REWARD_LINE.fullmatch(line) or abs(float(line.rsplit(" ", 1)[1])) > MAX_CELL_REWARD:
            raise InputError(f"{line[:40]!r} is not a reward line: 'reward <row>,<col> <value>', a value of at most "
                             f"{MAX_CELL_REWARD:,} in size with at most 6 decimals.")
    lines = lines[:n_grid]
    if not lines:
        raise InputError("The maze is empty.")
    width = len(lines[0])
    if len(lines) * width > max_cells:
        raise InputError(f"The maze has {len(lines):,} row{'s' if len(lines) > 1 else ''} of {width:,} cells "
                         f"= {len(lines) * width:,} cells; the limit is {max_cells:,}.")
    # Whole-text checks first (C speed); the loop only runs to name the row at fault.
    if any(len(line) != width for line in lines) or set("".join(lines)) - CELL_CHARS:
        for i, line in enumerate(lines):
            if not line:
                raise InputError(f"Row {i + 1} of the maze is blank: a maze has no blank rows inside it.")
            if len(line) != width:
                raise InputError(
                    f"Row {i + 1} has {len(line)} characters but row 1 has {width}: rows must have equal length."
                )
            bad = sorted(set(line) - CELL_CHARS)
            if bad:
                raise InputError(f"Row {i + 1} has unknown character {bad[0]!r}; use # . ~ G X S.")
    return lines + rewards


def split_rewards(lines: list[str]) -> tuple[list[str], tuple]:
    """``(rows, rewards)`` of :func:`maze_rows`' lines: the grid, and its reward lines as
    ``((row, col), value)`` sorted by cell; a reward on a wall, outside the grid or given twice is
    refused (:class:`InputError`)."""
    grid = [line for line in lines if not line.startswith("reward")]
    rewards = {}
    for line in lines[len(grid):]:
        r, c, value = REWARD_LINE.fullmatch(line).groups()
        cell = (int(r), int(c))
        inside = cell[0] < len(grid) and cell[1] < len(grid[0])
        if not inside or grid[cell[0]][cell[1]] == WALL:
            raise InputError(f"{line!r}: cell ({r},{c}) is {'a wall' if inside else 'outside the maze'}; a reward "
                             "belongs to a cell an agent can enter.")
        if cell in rewards:
            raise InputError(f"Cell ({r},{c}) has two reward lines.")
        rewards[cell] = float(value)
    return grid, tuple(sorted(rewards.items()))


def _goal_reachable(maze: Maze) -> bool:
    """True when some non-goal cell reaches a goal through free cells."""
    h, w = maze.shape
    goals = [(r, c) for r, c in maze.cells() if maze.rows[r][c] == GOAL]
    seen = set(goals)
    queue = deque(goals)
    while queue:
        r, c = queue.popleft()
        for dr, dc in ACTION_DELTAS:
            nr, nc = r + dr, c + dc
            if 0 <= nr < h and 0 <= nc < w and (nr, nc) not in seen:
                ch = maze.rows[nr][nc]
                if ch == WALL:
                    continue
                if ch != GOAL:
                    return True
                seen.add((nr, nc))
                queue.append((nr, nc))
    return False


def maze_to_mdp(maze: Maze, dynamics: GridDynamics = GridDynamics()) -> FiniteMDP:
    """The MDP of a maze under the grid dynamics of §4.3.1 (see module docstring)."""
    cells = maze.cells()
    index = {cell: i for i, cell in enumerate(cells)}
    n = len(cells)
    h, w = maze.shape
    kind = cell_kinds(maze)
    terminal = kind == GOAL
    enter_reward = np.where(kind == GOAL, dynamics.goal_reward,
                            np.where(kind == DANGER, dynamics.danger_reward, 0.0))
    for cell, value in maze.rewards:
        enter_reward[index[cell]] = value
    P, R = [], []
    for dr, dc in ACTION_DELTAS:
        rows, cols, probs, rews = [], [], [], []
        for s, (r, c) in enumerate(cells):
            target = index.get((r + dr, c + dc)) if 0 <= r + dr < h and 0 <= c + dc < w else None
            if terminal[s] or target is None:
                rows.append(s); cols.append(s); probs.append(1.0); rews.append(0.0)
                continue
            p = dynamics.difficult_success if kind[target] == DIFFICULT else dynamics.success
            rows += [s, s]; cols += [target, s]; probs += [p, 1.0 - p]
            rews += [enter_reward[target], 0.0]
        P.append(sp.csr_matrix((probs, (rows, cols)), shape=(n, n)))
        # Explicit zeros would be dropped by coo->csr summing; keep rewards aligned to P.
        R.append(sp.csr_matrix((rews, (rows, cols)), shape=(n, n)))
    start = None
    if maze.count(START):
        start = (kind == START).astype(float)
    walls = np.array([[ch == WALL for ch in row] for row in maze.rows])
    return FiniteMDP(
        P=tuple(P), R_sas=tuple(R), terminal=terminal, gamma=dynamics.gamma,
        name=maze.name, coords=np.array(cells, dtype=int), grid_shape=(h, w),
        labels=tuple(f"({r},{c})" for r, c in cells), start=start,
        action_names=ACTION_NAMES, action_deltas=ACTION_DELTAS, walls=walls,
    )


def cell_kinds(maze: Maze) -> np.ndarray:
    """The character of each state, in state order."""
    return np.array([maze.rows[r][c] for r, c in maze.cells()])


def doorway_cells(maze: Maze) -> list[tuple[int, int]]:
    """Cells with walls on two opposite sides: the doorways between rooms."""
    rows = maze.rows
    h, w = maze.shape

    def wall(r, c):
        return not (0 <= r < h and 0 <= c < w) or rows[r][c] == WALL

    return [(r, c) for r, c in maze.cells()
            if (wall(r - 1, c) and wall(r + 1, c)) or (wall(r, c - 1) and wall(r, c + 1))]


def room_labels(maze: Maze) -> np.ndarray:
    """Per state: ``"room k"`` (connected regions once doorways are removed, numbered in
    row-major order of their first cell) or ``"doorway"`` (used to colour Fig 5.2/5.5/5.9)."""
    doors = set(doorway_cells(maze))
    cells = maze.cells()
    index = {cell: i for i, cell in enumerate(cells)}
    labels = np.array([DOORWAY if cell in doors else "" for cell in cells], dtype=object)
    room = 0
    for start in cells:
        if labels[index[start]]:
            continue
        room += 1
        labels[index[start]] = f"room {room}"
        queue = deque([start])
        while queue:
            r, c = queue.popleft()
            for dr, dc in ACTION_DELTAS:
                nb = (r + dr, c + dc)
                if nb in index and not labels[index[nb]]:
                    labels[index[nb]] = f"room {room}"
                    queue.append(nb)
    return labels.astype(str)
