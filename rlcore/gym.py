"""A grid maze as a Gymnasium environment, on the very arrays of its :class:`~rlcore.mdp.FiniteMDP`.

``import rlcore.gym`` registers ``rlcore/Maze-v0``::

    env = gymnasium.make("rlcore/Maze-v0", maze="four-room")

``maze`` is a preset name (:data:`rlcore.MAZE_PRESETS`), a path to a maze file or the
maze text itself (format in :mod:`rlcore.maze`), or a :class:`~rlcore.maze.Maze`.

Dynamics: those of thesis §4.3.1 exactly as :func:`rlcore.maze_to_mdp` builds them. A
step draws ``s' ~ P[a][s, .]`` and pays ``R_sas[a][s, s']`` through
:class:`rlcore.sampling.TransitionTable`, the sampler every other learner in rlcore
uses, so the environment and the exact solvers share one source of truth.

* observation: the state index ``s`` (``Discrete(S)``, non-wall cells in row-major
  order); ``info["cell"]`` is its ``(row, col)``;
* actions: ``Discrete(4)`` in the maze's order, :data:`rlcore.maze.ACTION_NAMES`
  (0 up, 1 right, 2 down, 3 left);
* reset: a start state drawn from the MDP's start distribution (the ``S`` cell, or
  uniform over non-goal cells) with the ``np_random`` Generator that
  ``reset(seed=...)`` seeds; ``options={"state": s}`` starts in ``s`` instead;
* terminated: on entering a goal cell ``G`` (the MDP's terminal states);
* truncated: after :data:`MAX_EPISODE_STEPS` steps (100, the episode length of the
  thesis's evaluation runs, §4.3.3 Fig 4.8), applied by Gymnasium's ``TimeLimit``;
  change it with ``gymnasium.make(..., max_episode_steps=N)`` (large mazes such as the
  50 x 100 three-room need several hundred);
* render: ``"rgb_array"`` (``cell_pixels`` pixels per cell, colours in
  :data:`COLOURS`) or ``"ansi"`` (the maze text with the agent as ``A``).

The discount ``gamma`` of the MDP is not part of the Gymnasium API; it is
``env.unwrapped.mdp.gamma`` for agents that want the thesis's value.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .environments import PRESETS, load_maze
from .errors import InputError
from .maze import ACTION_NAMES, CELL_CHARS, DANGER, DIFFICULT, FREE, GOAL, START, WALL, GridDynamics, Maze, \
    maze_to_mdp, parse_maze
from .sampling import TransitionTable

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as err:  # pragma: no cover - gymnasium is in requirements.txt
    raise ImportError("rlcore.gym needs gymnasium: pip install -r requirements.txt") from err

ENV_ID = "rlcore/Maze-v0"
#: Steps before an episode is truncated (thesis §4.3.3, Fig 4.8: "episodes of a maximum of 100 steps").
MAX_EPISODE_STEPS = 100
#: RGB colour of each cell kind in ``rgb_array`` renders (the app's maze colours); the
#: agent is drawn as a square inside its cell, leaving a border of the cell's own colour.
COLOURS: dict[str, tuple[int, int, int]] = {
    WALL: (59, 59, 59),
    FREE: (255, 255, 255),
    START: (255, 255, 255),
    DIFFICULT: (159, 211, 255),
    GOAL: (255, 215, 0),
    DANGER: (255, 48, 48),
    "agent": (255, 0, 255),
}


def as_maze(maze: str | Maze) -> Maze:
    """A :class:`Maze` from a preset name, a maze file path or maze text (validated).

    Text is recognised by a line break, or, on one line, by being made only of maze
    characters and naming neither a preset nor a file.
    """
    if isinstance(maze, Maze):
        return maze
    if not isinstance(maze, str):
        raise InputError(f"maze must be a preset name, a maze file or maze text, got {type(maze).__name__}.")
    is_text = "\n" in maze.strip("\n") or (
        maze not in PRESETS and set(maze.strip()) <= CELL_CHARS and not Path(maze).is_file())
    if is_text:
        return parse_maze(maze, "maze")
    return load_maze(maze)


class MazeEnv(gymnasium.Env):
    """A grid maze under the dynamics of thesis §4.3.1 (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 4}

    def __init__(self, maze: str | Maze = "four-room", dynamics: GridDynamics | None = None,
                 render_mode: str | None = None, cell_pixels: int = 16):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InputError(
                f"Unknown render_mode {render_mode!r}; use one of {', '.join(self.metadata['render_modes'])}."
            )
        if not isinstance(cell_pixels, (int, np.integer)) or cell_pixels < 1:
            raise InputError(f"cell_pixels must be a positive integer, got {cell_pixels!r}.")
        self.maze = as_maze(maze)
        self.mdp = maze_to_mdp(self.maze, GridDynamics() if dynamics is None else dynamics)
        self._table = TransitionTable.of(self.mdp)
        self._start_cum = np.cumsum(self.mdp.start_distribution())
        self.render_mode = render_mode
        self.cell_pixels = int(cell_pixels)
        self.observation_space = spaces.Discrete(self.mdp.n_states)
        self.action_space = spaces.Discrete(self.mdp.n_actions)
        self._background = self._draw_cells()
        self._state: int | None = None

    def _info(self) -> dict:
        r, c = self.mdp.coords[self._state]
        return {"cell": (int(r), int(c))}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = options or {}
        if "state" in options:
            state = options["state"]
            if not (isinstance(state, (int, np.integer)) and 0 <= state < self.mdp.n_states):
                raise InputError(f"options['state'] must be a state index in [0, {self.mdp.n_states}), got {state!r}.")
            self._state = int(state)
        else:
            u = self.np_random.random()
            self._state = int(min(np.searchsorted(self._start_cum, u, side="right"), self.mdp.n_states - 1))
        return self._state, self._info()

    def step(self, action):
        if self._state is None:
            raise InputError("Call reset() before step().")
        if not self.action_space.contains(action):
            raise InputError(f"Unknown action {action!r}; actions are 0..3 ({', '.join(ACTION_NAMES)}).")
        u_next, u_reward = self.np_random.random(2)
        s_next, reward, _ = self._table.step(np.array([self._state]), np.array([int(action)]),
                                             np.array([u_next]), np.array([u_reward]))
        self._state = int(s_next[0])
        terminated = bool(self._table.terminal[self._state])
        return self._state, float(reward[0]), terminated, False, self._info()

    def _draw_cells(self) -> np.ndarray:
        """The maze without the agent: one colour per cell, ``cell_pixels`` wide."""
        kinds = np.array([list(row) for row in self.maze.rows])
        grid = np.zeros(kinds.shape + (3,), dtype=np.uint8)
        for ch in CELL_CHARS:
            grid[kinds == ch] = COLOURS[ch]
        return np.repeat(np.repeat(grid, self.cell_pixels, axis=0), self.cell_pixels, axis=1)

    def render(self):
        if self.render_mode is None:
            return None
        if self.render_mode == "ansi":
            rows = [list(row) for row in self.maze.rows]
            if self._state is not None:
                r, c = self.mdp.coords[self._state]
                rows[r][c] = "A"
            return "\n".join("".join(row) for row in rows) + "\n"
        image = self._background.copy()
        if self._state is not None:
            px = self.cell_pixels
            r, c = self.mdp.coords[self._state]
            border = px // 4
            image[r * px + border:(r + 1) * px - border, c * px + border:(c + 1) * px - border] = COLOURS["agent"]
        return image


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="rlcore.gym:MazeEnv", max_episode_steps=MAX_EPISODE_STEPS)
