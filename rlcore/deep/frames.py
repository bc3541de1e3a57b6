"""A frame of each MinAtar game as stored data, so that showing one needs no JAX.

The Deep traces page shows what the agent sees: the frame after :data:`RANDOM_ACTIONS`
random actions from each game's start (seed 0).  Computing it imports JAX and compiles
the game's step (seconds per game), so the frames are computed once by
:func:`compute_first_frame` and shipped in ``rlcore/data/deep/first-frames.json`` (package data)
(:func:`write_first_frames`; ``python -m rlcore.deep.frames`` rewrites the file).
``tests/test_deep_frames.py`` recomputes them with JAX and compares.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..files import write_atomic
from .config import GAME_NAMES

FRAMES_FILE = Path(__file__).resolve().parents[1] / "data" / "deep" / "first-frames.json"
#: Random actions taken from the start before the frame is taken (a few objects have moved by then).
RANDOM_ACTIONS = 12


def compute_first_frame(game: str, n: int = RANDOM_ACTIONS, seed: int = 0) -> tuple[np.ndarray, tuple[str, ...]]:
    """The ``10 x 10 x channels`` frame after ``n`` uniformly random actions from ``game``'s start
    (JAX key and action generator from ``seed``), and the channels' names.  Imports JAX."""
    import jax

    from . import minatar

    g = minatar.GAMES[game]
    key = jax.random.PRNGKey(seed)
    state = minatar.env_reset(g, key)
    rng = np.random.default_rng(seed)
    step = jax.jit(minatar.env_step, static_argnums=0)     # a third of the CPU time of running it op by op
    frame = None
    for _ in range(n):
        key, k = jax.random.split(key)
        state, frame, _, _ = step(g, k, state, int(rng.integers(g.n_actions)))
    return np.asarray(frame), tuple(g.channels)


def write_first_frames(path: Path = FRAMES_FILE) -> None:
    """Compute every game's frame (:func:`compute_first_frame`) and write them to ``path`` as JSON."""
    out = {}
    for game in GAME_NAMES:
        frame, channels = compute_first_frame(game)
        out[game] = {"shape": list(frame.shape), "channels": list(channels),
                     "on": np.flatnonzero(frame.reshape(-1)).tolist(), "dtype": str(frame.dtype)}
    games = ",\n".join(f"  {json.dumps(game)}: {json.dumps(entry)}" for game, entry in out.items())
    write_atomic(path, f'{{"random_actions": {RANDOM_ACTIONS}, "seed": 0, "games": {{\n{games}\n}}}}\n')


def stored_first_frames(path: Path = FRAMES_FILE) -> dict[str, tuple[np.ndarray, tuple[str, ...]]]:
    """Game -> (frame, channel names) as :func:`compute_first_frame` gave them, read from ``path``
    (no JAX).  The frames are binary: the file lists the flat positions of their ones."""
    try:
        games = json.loads(path.read_text())["games"]
        frames = {}
        for game in GAME_NAMES:
            entry = games[game]
            frame = np.zeros(int(np.prod(entry["shape"])), dtype=entry["dtype"])
            frame[np.asarray(entry["on"], dtype=int)] = 1
            frames[game] = frame.reshape(entry["shape"]), tuple(entry["channels"])
    except (OSError, ValueError, KeyError, TypeError, IndexError) as err:
        raise InputError(f"The stored game frames ({path.name}) could not be read: {err}.") from None
    return frames


if __name__ == "__main__":
    write_first_frames()
    print(f"wrote {FRAMES_FILE}")
