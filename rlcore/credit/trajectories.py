"""Episode streams for the credit-assignment learners.

:func:`sample_streams` draws, for each seed, ``K`` consecutive episodes of a fixed
policy (prediction: the trajectories do not depend on the learner, so every learner
and hyperparameter of a seed sees the same episodes - common random numbers).
Episodes start from ``mdp.start_distribution()`` and end on reaching a terminal state
or after ``max_steps`` transitions (then truncated: the last transition bootstraps as
usual and the next episode resets the traces).  The episodes come from
:func:`rlcore.sampling.episodes` (vectorised over episodes), one Generator per seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from ..sampling import episodes


@dataclass(frozen=True, eq=False)
class EpisodeStreams:
    """Per seed, its episodes one after another: arrays of shape ``(n_seeds, N)``.

    ``first`` marks the first transition of an episode, ``last`` its last one and
    ``active`` the real transitions (streams are padded to the longest seed).
    """

    s: np.ndarray
    r: np.ndarray
    s_next: np.ndarray
    discount: np.ndarray
    first: np.ndarray
    last: np.ndarray
    active: np.ndarray
    episode: np.ndarray

    @property
    def n_steps(self) -> int:
        return int(self.s.shape[1])


def sample_streams(mdp: FiniteMDP, n_episodes: int, rngs: list[np.random.Generator],
                   policy: np.ndarray | None = None, max_steps: int = 1000) -> EpisodeStreams:
    """``n_episodes`` episodes of ``policy`` (default: the random policy) for each Generator."""
    if n_episodes < 1:
        raise InputError(f"The number of episodes must be at least 1, got {n_episodes}.")
    if max_steps < 1:
        raise InputError(f"The episode length cap must be at least 1, got {max_steps}.")
    pi = mdp.uniform_policy() if policy is None else np.asarray(policy, dtype=float)
    per_seed = [episodes(mdp, n_episodes, max_steps, rng, pi) for rng in rngs]
    N = max(len(tr) for tr in per_seed)
    n = len(per_seed)
    out = {k: np.zeros((n, N)) for k in ("s", "r", "s_next", "discount")}
    flags = {k: np.zeros((n, N), dtype=bool) for k in ("first", "last", "active")}
    episode = np.full((n, N), n_episodes - 1, dtype=int)
    for i, tr in enumerate(per_seed):
        L = len(tr)
        for key in ("s", "r", "s_next", "discount"):
            out[key][i, :L] = getattr(tr, key)
        change = tr.episode[1:] != tr.episode[:-1]
        flags["first"][i, :L] = np.r_[True, change]
        flags["last"][i, :L] = np.r_[change, True]
        flags["active"][i, :L] = True
        episode[i, :L] = tr.episode
        # Padding repeats a harmless self-transition of the last state with step size 0.
        out["s"][i, L:] = out["s_next"][i, L:] = tr.s_next[-1]
    return EpisodeStreams(out["s"].astype(int), out["r"], out["s_next"].astype(int), out["discount"],
                          flags["first"], flags["last"], flags["active"], episode)
