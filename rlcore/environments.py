"""The environments of the thesis, as presets.

Grid mazes live as text files under ``rlcore/data/mazes`` (format in :mod:`rlcore.maze`);
the others are built in code:

* ``three-room`` (§4.3.3, Fig 4.11a): 50 rows x 100 columns, two horizontal inner
  walls; the upper wall opens near the right, the lower near the left.
* ``tree`` (§5.1, Fig 5.1c): a spanning tree of the 8 x 8 grid with every degree in
  {1, 2, 3}, grown breadth-first from the centre (short paths to the centre keep its
  stretch low); reward +1 at the centre.
* ``torus`` (§5.1, Fig 5.1e): a ring of 80 nodes, reward +1 at node 0.
* ``open-world`` (§6.4.1, Fig 6.1): the agent moves right or down at random from the
  top-left; any action in the bottom-right ends the episode with +1 w.p. 0.2, else 0.
* ``multichain`` (§6.4.2, Fig 6.3): start -> one of ``m`` chains of ``n`` states ->
  bottleneck -> end; every reward +1 but the last, +1 w.p. 0.9 / -1 w.p. 0.1; gamma 1.

Graph environments (tree, torus) follow §5.1: the uniform random walk over
neighbours with gamma 0.9 and reward +1 for acting in the rewarding node.  Their
MDP has one action per neighbour slot (``max degree`` actions; action ``k`` moves to
the ``k``-th neighbour, or stays where the node has fewer) and a default policy
uniform over the real neighbours.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from . import _lazy as lazy
from .errors import InputError
from .maze import MAX_CELLS, GridDynamics, Maze, max_text_chars, maze_to_mdp, parse_maze
from .mdp import FiniteMDP

nx = lazy.module("networkx")
sp = lazy.module("scipy.sparse")

MAZE_DIR = Path(__file__).resolve().parent / "data" / "mazes"   # package data (pyproject.toml)


def three_room_maze(rows: int = 50, cols: int = 100, door: int = 3) -> Maze:
    """The three-room maze of Fig 4.11a (see module docstring); goal at the bottom right."""
    grid = [["." for _ in range(cols)] for _ in range(rows)]
    for r in range(rows):
        grid[r][0] = grid[r][cols - 1] = "#"
    for c in range(cols):
        grid[0][c] = grid[rows - 1][c] = "#"
    upper, lower = rows // 3, 2 * rows // 3
    for c in range(cols):
        grid[upper][c] = grid[lower][c] = "#"
    right_door = cols - 1 - cols // 8
    left_door = cols // 8
    for c in range(right_door - door, right_door):
        grid[upper][c] = "."
    for c in range(left_door, left_door + door):
        grid[lower][c] = "."
    grid[rows - 2][cols - 2] = "G"
    return Maze(tuple("".join(row) for row in grid), "three-room")


def open_grid_maze(rows: int, cols: int, name: str = "open") -> Maze:
    """An open rectangle with a goal in the top-right corner (used in benchmarks)."""
    body = ["." * cols for _ in range(rows)]
    body[0] = "." * (cols - 1) + "G"
    return Maze(tuple(body), name)


def graph_mdp(graph: nx.Graph, reward_node, gamma: float = 0.9, name: str = "graph",
              positions: np.ndarray | None = None) -> FiniteMDP:
    """The random-walk MDP of §5.1 on a graph (see module docstring)."""
    nodes = list(graph.nodes())
    index = {v: i for i, v in enumerate(nodes)}
    n = len(nodes)
    nbrs = [sorted(index[u] for u in graph.neighbors(v)) for v in nodes]
    n_actions = max(1, max(len(x) for x in nbrs))
    P, R = [], []
    reward = np.zeros(n)
    reward[index[reward_node]] = 1.0
    for a in range(n_actions):
        target = np.array([x[a] if a < len(x) else i for i, x in enumerate(nbrs)])
        P.append(sp.csr_matrix((np.ones(n), (np.arange(n), target)), shape=(n, n)))
        R.append(sp.csr_matrix((reward, (np.arange(n), target)), shape=(n, n)))
    policy = np.zeros((n, n_actions))
    for i, x in enumerate(nbrs):
        policy[i, : max(1, len(x))] = 1.0 / max(1, len(x))
    return FiniteMDP(
        P=tuple(P), R_sas=tuple(R), terminal=np.zeros(n, dtype=bool), gamma=gamma,
        name=name, labels=tuple(str(v) for v in nodes), default_policy=policy,
        positions=positions,
    )


def low_stretch_tree(side: int = 8) -> nx.Graph:
    """Spanning tree of the ``side x side`` grid, degrees in {1, 2, 3}, grown by BFS from the centre."""
    grid = nx.grid_2d_graph(side, side)
    centre = (side // 2 - 1, side // 2 - 1) if side % 2 == 0 else (side // 2, side // 2)
    tree = nx.Graph()
    tree.add_node(centre)
    frontier = [centre]
    while frontier:
        nxt = []
        for v in frontier:
            for u in sorted(grid.neighbors(v)):
                if u not in tree and tree.degree(v) < 3:
                    tree.add_edge(v, u)
                    nxt.append(u)
        frontier = nxt
    if tree.number_of_nodes() != side * side:  # pragma: no cover - guarded by a test
        raise RuntimeError("BFS tree did not span the grid")
    return tree


def tree_mdp(side: int = 8, gamma: float = 0.9) -> FiniteMDP:
    tree = low_stretch_tree(side)
    centre = (side // 2 - 1, side // 2 - 1)
    pos = np.array([[c, -r] for r, c in tree.nodes()], dtype=float)
    return graph_mdp(tree, centre, gamma, "tree", positions=pos)


def torus_mdp(n: int = 80, gamma: float = 0.9) -> FiniteMDP:
    ring = nx.cycle_graph(n)
    angle = 2 * np.pi * np.arange(n) / n
    pos = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    return graph_mdp(ring, 0, gamma, "torus", positions=pos)


def open_world_mdp(size: int = 10, reward_prob: float = 0.2, gamma: float = 1.0) -> FiniteMDP:
    """The open world of §6.4.1 (Fig 6.1); the last state is the absorbing end."""
    if size < 2:
        raise InputError("The open world needs a size of at least 2.")
    n_cells = size * size
    n = n_cells + 1
    end = n_cells
    right, down = [], []
    for s in range(n_cells):
        r, c = divmod(s, size)
        if s == n_cells - 1:
            right.append(end); down.append(end)
            continue
        right.append(s + 1 if c + 1 < size else s)
        down.append(s + size if r + 1 < size else s)
    right.append(end); down.append(end)
    P = [sp.csr_matrix((np.ones(n), (np.arange(n), np.array(t))), shape=(n, n)) for t in (right, down)]
    R = [sp.csr_matrix(([reward_prob], ([n_cells - 1], [end])), shape=(n, n)) for _ in range(2)]
    policy = np.zeros((n, 2))
    for s in range(n_cells):
        r, c = divmod(s, size)
        ok = np.array([c + 1 < size, r + 1 < size], dtype=float)
        policy[s] = ok / ok.sum() if ok.sum() else 0.5
    policy[end] = 0.5
    terminal = np.zeros(n, dtype=bool)
    terminal[end] = True
    start = np.zeros(n)
    start[0] = 1.0
    coords = np.array([divmod(s, size) for s in range(n_cells)] + [(-1, -1)], dtype=int)
    return FiniteMDP(
        P=tuple(P), R_sas=tuple(R), terminal=terminal, gamma=gamma, name="open-world",
        coords=coords, grid_shape=(size, size),
        labels=tuple([f"({r},{c})" for r, c in coords[:-1]] + ["end"]),
        default_policy=policy, start=start,
        reward_noise=((n_cells - 1, (1.0, 0.0), (reward_prob, 1.0 - reward_prob)),),
        action_names=("right", "down"), action_deltas=((0, 1), (1, 0)),
        walls=np.zeros((size, size), dtype=bool),
    )


#: Measured cost of building the multi-chain, per state (``m n + 3`` of them): Python lists of
#: the transitions and labels, then the sparse arrays (tracemalloc peak ~385 B; ~2 us measured on
#: the quiet 2-core machine, doubled for a busy one; tests/test_work_estimates.py).
MULTICHAIN_STATE_BYTES = 400
MULTICHAIN_STATE_SECONDS = 5e-6


def multichain_mdp_cost(m: int, n: int) -> tuple[int, float, int]:
    """``(n_states, seconds, peak bytes)`` of :func:`multichain_mdp` from ``m`` and ``n``,
    before it is built: ``S = m n + 3`` (start, the chains, bottleneck, end), linear in ``S``."""
    S = int(m) * int(n) + 3
    return S, S * MULTICHAIN_STATE_SECONDS, S * MULTICHAIN_STATE_BYTES


def multichain_mdp(m: int = 4, n: int = 4, gamma: float = 1.0) -> FiniteMDP:
    """The multi-chain of §6.4.2 (Fig 6.3).

    States: 0 = start, then chain ``i`` position ``j`` at ``1 + i * n + j``, then the
    bottleneck, then the absorbing end.  One action; the chain is chosen by the
    environment uniformly at random.
    """
    if m < 1 or n < 1:
        raise InputError("The multi-chain needs m >= 1 chains of length n >= 1.")
    start, bottleneck = 0, 1 + m * n
    end = bottleneck + 1
    S = end + 1
    rows, cols, probs = [], [], []
    for i in range(m):
        rows.append(start); cols.append(1 + i * n); probs.append(1.0 / m)
        for j in range(n):
            s = 1 + i * n + j
            rows.append(s); cols.append(s + 1 if j + 1 < n else bottleneck); probs.append(1.0)
    rows += [bottleneck, end]; cols += [end, end]; probs += [1.0, 1.0]
    P = sp.csr_matrix((probs, (rows, cols)), shape=(S, S))
    rewards = np.array([1.0] * (len(rows) - 2) + [0.8, 0.0])
    R = sp.csr_matrix((rewards, (rows, cols)), shape=(S, S))
    terminal = np.zeros(S, dtype=bool)
    terminal[end] = True
    start_dist = np.zeros(S)
    start_dist[start] = 1.0
    labels = ["start"] + [f"chain {i} step {j}" for i in range(m) for j in range(n)] + ["bottleneck", "end"]
    pos = [(0.0, 0.0)] + [(1.0 + j, (m - 1) / 2 - i) for i in range(m) for j in range(n)]
    pos += [(n + 1.0, 0.0), (n + 2.0, 0.0)]
    return FiniteMDP(
        P=(P,), R_sas=(R,), terminal=terminal, gamma=gamma, name="multichain",
        labels=tuple(labels), start=start_dist,
        reward_noise=((bottleneck, (1.0, -1.0), (0.9, 0.1)),),
        positions=np.array(pos), action_names=("step",),
    )


@dataclass(frozen=True)
class Preset:
    """A named environment: ``maze`` builds its layout when it is a grid maze."""

    name: str
    description: str
    build: Callable[[], FiniteMDP]
    maze: Callable[[], Maze] | None = None


def _file_maze(stem: str) -> Callable[[], Maze]:
    def load() -> Maze:
        return parse_maze((MAZE_DIR / f"{stem}.txt").read_text(), stem)
    return load


def _maze_preset(name: str, description: str, maze: Callable[[], Maze]) -> Preset:
    return Preset(name, description, lambda: maze_to_mdp(maze()), maze)


PRESETS: dict[str, Preset] = {
    p.name: p
    for p in [
        _maze_preset("two-room-small", "7x8 two-room of Fig 4.2: 26 accessible cells", _file_maze("two-room-small")),
        _maze_preset("two-room", "10x10 two-room of Fig 4.7a: 57 accessible cells", _file_maze("two-room")),
        _maze_preset("obstacle-room", "10x10 room with 14 difficult cells (Fig 4.7b)", _file_maze("obstacle-room")),
        _maze_preset("difficult-rooms", "maze with difficult-access rooms (Fig 4.5)", _file_maze("difficult-rooms")),
        _maze_preset("four-room", "13x13 four-room of Sutton, Precup & Singh (Fig 5.4)", _file_maze("four-room")),
        _maze_preset("three-room", "50x100 three-room of Fig 4.11a", three_room_maze),
        Preset("tree", "64-node low-stretch spanning tree (Fig 5.1c)", tree_mdp),
        Preset("torus", "80-node 1-D torus (Fig 5.1e)", torus_mdp),
        Preset("open-world", "10x10 open world of Fig 6.1", open_world_mdp),
        Preset("multichain", "multi-chain of Fig 6.3, m = 4, n = 4", multichain_mdp),
    ]
}
MAZE_PRESETS = tuple(name for name, p in PRESETS.items() if p.maze is not None)


def load_maze(name_or_path: str) -> Maze:
    """A maze preset by name, or a maze file by path (validated)."""
    preset = PRESETS.get(name_or_path)
    if preset is not None:
        if preset.maze is None:
            raise InputError(f"{name_or_path!r} is a graph environment, not a grid maze.")
        return preset.maze()
    path = Path(name_or_path)
    if not path.is_file():
        raise InputError(
            f"Unknown maze {name_or_path!r}: give a preset ({', '.join(PRESETS)}) or a maze file."
        )
    # Read no further than the longest accepted maze: a huge file (or a device) costs nothing more.
    limit = max_text_chars(MAX_CELLS)
    too_long = InputError(f"The maze file {name_or_path!r} is longer than {limit:,} characters (a maze has at "
                          f"most {MAX_CELLS:,} cells).")
    try:
        with path.open("rb") as f:
            raw = f.read(4 * limit + 1)                  # UTF-8: at most 4 bytes a character
        if len(raw) > 4 * limit:                         # checked before decoding a cut-off character
            raise too_long
        text = raw.decode("utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f"Cannot read maze file {name_or_path!r}: {err}.") from err
    if len(text) > limit:
        raise too_long
    return parse_maze(text, path.stem, max_cells=MAX_CELLS)


def load_env(name_or_path: str, gamma: float | None = None) -> FiniteMDP:
    """The MDP of a preset or maze file; ``gamma`` overrides the environment's own."""
    preset = PRESETS.get(name_or_path)
    if preset is not None and preset.maze is None:
        mdp = preset.build()
        if gamma is None:
            return mdp
        return with_gamma(mdp, gamma)
    maze = load_maze(name_or_path)
    dyn = GridDynamics() if gamma is None else GridDynamics(gamma=gamma)
    return maze_to_mdp(maze, dyn)


def with_gamma(mdp: FiniteMDP, gamma: float) -> FiniteMDP:
    """A copy of ``mdp`` with another discount."""
    from dataclasses import replace

    return replace(mdp, gamma=gamma)
