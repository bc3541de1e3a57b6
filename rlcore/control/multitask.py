"""Several tasks on one maze, one representation for all (thesis §5.4, Fig 5.4, Fig 5.6-5.8).

A **task** ``k`` is the shared maze dynamics (walls, the moves of §4.3.1, success 0.9)
with its own reward function ``r_k``: goal cells (``+100`` on entering, terminal) and
danger cells (``-10`` on entering, not terminal).  Every task's MDP is built from the
same layout with only the cell kinds changed, so its states are the maze's non-wall
cells in row-major order in every task (:func:`rlcore.maze.maze_to_mdp`): state ``s``
is the same cell everywhere and one ``(S * A) x k`` feature matrix serves all tasks.

**Exploration (reward-agnostic).**  The representation is learned once, from walks of
the random policy on the *exploration MDP*: the layout with every goal and danger cell
made ordinary (no reward, no terminal state).  A cell that is the absorbing goal of one
task is an ordinary cell of another, so exploration must pass through it: a walk does
not end there (§5.4: "300 sample walks of length 100", uncut), and the state-action
pairs of the goal cells get embeddings like any other.  In a task where the cell is
terminal, its features are never bootstrapped from (LSTDQ's discount is 0 into a
terminal state), so those rows do no harm.

**Per task** (§5.4): GRPI with the shared features, ``Phi`` fixed: ``D_k`` is
``num_walks`` episodes of at most ``walk_length`` steps of the random policy on task
``k`` ending at its goal (``GRPIConfig(num_walks=50, walk_length=200, on_goal="stop",
sampling="random")``), then LSPI (eq. 5.12: ``Q_k(s, a) = Phi(s, a)^T theta_k``).  The
figure is the average cumulative reward: the exact expected undiscounted sum of rewards
of the greedy policy over at most ``horizon`` steps from a uniformly random non-goal
start (:func:`rlcore.control.evaluation.average_return`), next to the optimal policy's.

**The four-room task set** (:data:`FOUR_ROOM_TASKS`).  Fig 5.4 is not in the text;
§5.4 says 169 states (the 13 x 13 grid of the ``four-room`` preset, walls included: 104
accessible cells), 4 doorways, a goal object per task, danger zones in some tasks, and
that task (a) has "one goal at the corner" (Fig 5.8).  The set here is a design from
that text: (a) the goal in the far corner of the bottom-right room (the preset's ``G``),
no danger; (b) the goal in the top-right corner, a danger wall across the top-right
room that leaves a gap; (c) the goal in the top-left corner, danger cells in front of
both doorways of the top-left room; (d) the goal in the middle of the bottom-left room,
danger cells on three sides of it.

Randomness: :func:`run_tasks` spawns one Generator for the exploration (walks, then the
embedding's seed) and one per task, so two methods run with the same Generator see the
same exploratory walks and the same per-task samples (paired).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..environments import load_maze
from ..errors import InputError
from ..maze import DANGER, FREE, GOAL, WALL, GridDynamics, Maze, maze_to_mdp, parse_maze
from ..mdp import FiniteMDP
from ..representations import FeatureSpec, get_method
from .collection import collect
from .evaluation import HORIZON, average_return, optimal_actions
from .features import state_action_features
from .grpi import GRPIConfig, GRPIResult, grpi

Cell = tuple[int, int]

#: §5.4's feature learning: 300 walks of length 100 of the random policy.
EXPLORATION_WALKS = 300
EXPLORATION_LENGTH = 100


@dataclass(frozen=True)
class Task:
    """One reward function on the shared maze: ``goals`` (terminal, ``+goal_reward``) and
    ``dangers`` (``danger_reward`` on entering), as ``(row, col)`` cells of the layout."""

    name: str
    goals: tuple[Cell, ...]
    dangers: tuple[Cell, ...] = ()
    description: str = ""

    def __post_init__(self):
        if not self.goals:
            raise InputError(f"Task {self.name!r} needs at least one goal cell.")
        object.__setattr__(self, "goals", tuple(tuple(int(x) for x in c) for c in self.goals))
        object.__setattr__(self, "dangers", tuple(tuple(int(x) for x in c) for c in self.dangers))
        if set(self.goals) & set(self.dangers):
            raise InputError(f"Task {self.name!r}: a cell cannot be both a goal and a danger cell.")


#: The four-room tasks of Fig 5.4 as designed from §5.4's text (module docstring).
FOUR_ROOM_TASKS: tuple[Task, ...] = (
    Task("a", goals=((11, 11),), description="one goal at the corner (bottom-right room), no danger"),
    Task("b", goals=((1, 11),), dangers=((3, 8), (3, 9), (3, 10), (3, 11)),
         description="goal in the top-right corner behind a danger wall with a gap at column 7"),
    Task("c", goals=((1, 1),), dangers=((3, 5), (5, 2)),
         description="goal in the top-left corner, danger cells in front of both doorways of its room"),
    Task("d", goals=((9, 3),), dangers=((8, 3), (9, 4), (10, 3)),
         description="goal in the middle of the bottom-left room, danger on three sides of it"),
)


def neutral_layout(maze: Maze) -> Maze:
    """The layout with every goal and danger cell made ordinary: the exploration maze."""
    rows = tuple(row.replace(GOAL, FREE).replace(DANGER, FREE) for row in maze.rows)
    return Maze(rows, maze.name)


def task_maze(maze: Maze, task: Task) -> Maze:
    """The layout of ``maze`` with ``task``'s goal and danger cells (and no others)."""
    grid = [list(row) for row in neutral_layout(maze).rows]
    h, w = maze.shape
    for kind, cells in ((GOAL, task.goals), (DANGER, task.dangers)):
        for r, c in cells:
            if not (0 <= r < h and 0 <= c < w) or grid[r][c] == WALL:
                raise InputError(f"Task {task.name!r}: cell ({r}, {c}) is a wall or outside the {h}x{w} maze.")
            grid[r][c] = kind
    return parse_maze("\n".join("".join(row) for row in grid), f"{maze.name} ({task.name})")


def exploration_mdp(maze: Maze, dynamics: GridDynamics = GridDynamics()) -> FiniteMDP:
    """The shared dynamics without any task's reward or terminal state (module docstring)."""
    return maze_to_mdp(neutral_layout(maze), dynamics)


def task_mdps(maze: Maze, tasks: tuple[Task, ...], dynamics: GridDynamics = GridDynamics()) -> list[FiniteMDP]:
    """One MDP per task, all with the state indexing of ``maze`` (non-wall cells, row-major)."""
    return [maze_to_mdp(task_maze(maze, task), dynamics) for task in tasks]


def four_room() -> tuple[Maze, tuple[Task, ...]]:
    """The ``four-room`` preset's layout and :data:`FOUR_ROOM_TASKS`."""
    return load_maze("four-room"), FOUR_ROOM_TASKS


def shared_features(explore: FiniteMDP, spec: FeatureSpec, rng: np.random.Generator,
                    n_walks: int = EXPLORATION_WALKS, walk_length: int = EXPLORATION_LENGTH,
                    construction: str = "auto") -> np.ndarray:
    """``(S * A) x k`` features learned once from ``n_walks`` random-policy walks of
    ``walk_length`` steps on the exploration MDP (reward-agnostic; ``spec.seed`` is
    ignored: the embedding's seed is drawn from ``rng`` after the walks).

    Methods that learn from samples learn from these walks (state2vec's trajectories,
    the estimated graph where ``graph = "estimated"``); others ignore them.
    """
    walk_rng, embed_rng = rng.spawn(2)
    data = collect(explore, n_walks, walk_length, walk_rng)
    seeded = FeatureSpec(spec.method, spec.dim, int(embed_rng.integers(2**63 - 1)), spec.params)
    return state_action_features(explore, seeded, data if get_method(spec.method).uses_data else None,
                                 construction)


@dataclass(frozen=True, eq=False)
class TaskOutcome:
    """One task's GRPI run on the shared features: ``result`` (policy, ``q``, ...), the
    exact ``average_return`` of its greedy policy and ``optimal_return`` (the optimum's)."""

    task: Task
    mdp: FiniteMDP
    result: GRPIResult
    average_return: float
    optimal_return: float

    @property
    def policy(self) -> np.ndarray:
        return self.result.policy

    @property
    def q(self) -> np.ndarray:
        return self.result.q


@dataclass(frozen=True, eq=False)
class MultiTaskResult:
    """The shared ``features`` (``(S * A) x k``) and one :class:`TaskOutcome` per task."""

    features: np.ndarray
    outcomes: tuple[TaskOutcome, ...]

    def returns(self) -> dict[str, float]:
        return {o.task.name: o.average_return for o in self.outcomes}


def section54_config(method: str = "state2vec", dim: int = 100, params: dict | None = None,
                     **settings: Any) -> GRPIConfig:
    """``GRPIConfig`` of §5.4's per-task LSPI: 50 episodes of at most 200 steps of the random
    policy, ending at the goal (``settings`` override, e.g. ``epsilon``)."""
    base = dict(num_walks=50, walk_length=200, on_goal="stop", sampling="random", embed_on="samples")
    return GRPIConfig.of(method, dim, params, **(base | settings))


def run_tasks(maze: Maze, tasks: tuple[Task, ...], config: GRPIConfig, rng: np.random.Generator,
              dynamics: GridDynamics = GridDynamics(), n_walks: int = EXPLORATION_WALKS,
              walk_length: int = EXPLORATION_LENGTH, horizon: int = HORIZON,
              features: np.ndarray | None = None) -> MultiTaskResult:
    """Learn ``config``'s representation once on the exploration MDP (``n_walks`` walks of
    ``walk_length`` steps), then GRPI/LSPI on every task reusing it (module docstring).

    ``features`` skips the learning and shares these instead.  ``config`` gives the
    method, ``d``, its parameters, the per-task collection and LSPI's settings
    (:func:`section54_config` for §5.4's).
    """
    if not tasks:
        raise InputError("Give at least one task.")
    explore_rng, *task_rngs = rng.spawn(1 + len(tasks))
    explore = exploration_mdp(maze, dynamics)
    mdps = task_mdps(maze, tasks, dynamics)
    if features is None:
        features = shared_features(explore, config.feature_spec(), explore_rng, n_walks, walk_length,
                                   config.construction)
    features = np.asarray(features, dtype=float)
    features.setflags(write=False)
    outcomes = []
    for task, mdp, task_rng in zip(tasks, mdps, task_rngs):
        result = grpi(mdp, config, task_rng, features=features)
        outcomes.append(TaskOutcome(task, mdp, result, average_return(mdp, result.policy, horizon),
                                    average_return(mdp, optimal_actions(mdp), horizon)))
    return MultiTaskResult(features, tuple(outcomes))
