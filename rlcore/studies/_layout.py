"""Rooms and doorways of a grid maze, for colouring embeddings (thesis §5.1, §5.4, Fig 5.2, 5.5).

A *doorway* is a free cell squeezed between two walls on opposite sides (left and
right, or above and below): the one-cell openings of the four-room (Sutton, Precup &
Singh 1999) and the two-rooms.  *Rooms* are the connected components of the free
cells once the doorways are removed (4-neighbourhood).  States get the label
``"room k"`` (rooms numbered in row-major order of their first cell) or ``"doorway"``.
"""

from __future__ import annotations

from collections import deque

from ..maze import WALL, Maze

DOORWAY = "doorway"


def _is_wall(maze: Maze, r: int, c: int) -> bool:
    h, w = maze.shape
    return not (0 <= r < h and 0 <= c < w) or maze.rows[r][c] == WALL


def doorway_cells(maze: Maze) -> set[tuple[int, int]]:
    """Free cells with walls on both sides along one axis."""
    return {
        (r, c) for r, c in maze.cells()
        if (_is_wall(maze, r, c - 1) and _is_wall(maze, r, c + 1))
        or (_is_wall(maze, r - 1, c) and _is_wall(maze, r + 1, c))
    }


def room_labels(maze: Maze) -> list[str]:
    """Per state (row-major free cells, as in :func:`rlcore.maze.maze_to_mdp`): room or doorway."""
    doors = doorway_cells(maze)
    cells = maze.cells()
    free = set(cells) - doors
    room_of: dict[tuple[int, int], int] = {}
    n_rooms = 0
    for cell in cells:
        if cell not in free or cell in room_of:
            continue
        n_rooms += 1
        room_of[cell] = n_rooms
        queue = deque([cell])
        while queue:
            r, c = queue.popleft()
            for nxt in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
                if nxt in free and nxt not in room_of:
                    room_of[nxt] = n_rooms
                    queue.append(nxt)
    return [DOORWAY if cell in doors else f"room {room_of[cell]}" for cell in cells]
