"""Episode streams for the credit-assignment learners.

:func:`sample_streams` draws, for each seed, ``K`` consecutive episodes of a fixed
policy (prediction: the trajectories do not depend on the learner, so every learner
and hyperparameter of a seed sees the same episodes - common random numbers).
Episodes start from ``mdp.start_distribution()`` and end on reaching a terminal state
or after ``max_steps`` transitions (then truncated: the last transition bootstraps as
usual and the next episode resets the traces).  The episodes come from
:func:`rlcore.sampling.episodes` (vectorised over episodes), one Generator per seed.

:func:`sample_streams_cost` estimates the seconds and bytes of :func:`sample_streams` from
its inputs, before anything is sampled (the sampler's dense buffer is
``max_steps x n_episodes``, so a long cap costs memory even when episodes are short).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


from .. import _lazy as lazy
from ..errors import InputError
from ..mdp import FiniteMDP
from ..sampling import episodes

sp = lazy.module("scipy.sparse")

#: Bytes of the sampler's buffer per (episode, step) slot: :func:`rlcore.sampling.episodes` holds
#: a dense ``max_steps x 5 x n_episodes`` float64 array and a ``max_steps x n_episodes`` bool mask
#: while it samples one seed (numpy asks for all of it up front).
SAMPLER_SLOT_BYTES = 5 * 8 + 1
#: Bytes per sampled transition and seed: the seed's ``Transitions`` (six 8-byte arrays, kept for
#: every seed until the streams are built), the streams (``s, r, s_next, discount, episode``: 8
#: each, ``first, last, active``: 1 each) and the float64 ``s, s_next`` they are built from.
TRANSITION_BYTES = 6 * 8 + 5 * 8 + 3 + 2 * 8
#: Sampler seconds, measured on the quiet 2-core machine (load < 1, bench/bench_estimates.py) and doubled, so a busy machine's
#: slower runs stay near the estimate: per step of the vectorised loop
#: ``a + b * n_episodes`` (one seed), and per slot of the dense buffer (zero-filled and gathered).
SAMPLER_STEP_SECONDS = (50e-6, 12.5e-9)
SAMPLER_SLOT_SECONDS = 20e-9
#: The sampler's fixed allocations (transition table, policy and start tables, generators), bytes.
SAMPLER_BASE_BYTES = 2**18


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


def expected_episode_length(mdp: FiniteMDP, policy: np.ndarray | None = None, max_steps: int = 1000,
                            exact_steps: int = 10_000) -> float:
    """``E[min(T, max_steps)]``, the mean length of a capped episode, ``T`` the transitions from
    the start distribution ``mu_0`` to a terminal state under ``policy``:

        E[min(T, M)] = sum_{t < M} P(T > t),    P(T > t) = mu_0 M_pi^t 1,

    ``M_pi = P_pi diag(1 - terminal)`` the continuing transitions (as in
    :func:`rlcore.solvers.policy_evaluation`).  The sum runs for at most ``exact_steps`` terms
    (and stops once the surviving mass is below 1e-12); past them the remaining terms are bounded
    by the last survival probability, so the result is exact or an upper bound.  ``max_steps``
    when no terminal state is reachable."""
    pi = mdp.uniform_policy() if policy is None else np.asarray(policy, dtype=float)
    step = sp.csr_matrix(mdp.continuing_matrix(pi).T)
    alive = np.asarray(mdp.start_distribution(), dtype=float) * mdp.continuation
    total, survival = 0.0, float(alive.sum())
    for t in range(min(int(max_steps), int(exact_steps))):
        total += survival                      # P(T > t)
        alive = step @ alive
        survival = float(alive.sum())
        if survival < 1e-12:
            return float(max(total, 1.0))
    remaining = max(0, int(max_steps) - int(exact_steps))
    return float(min(max(total + remaining * survival, 1.0), max_steps))


def sample_streams_cost(n_episodes: int, n_seeds: int, max_steps: int,
                        mean_length: float | None = None) -> tuple[float, int]:
    """Estimated ``(seconds, peak bytes)`` of :func:`sample_streams`.

    Memory: :data:`SAMPLER_BASE_BYTES`, one seed's dense buffer (``SAMPLER_SLOT_BYTES * max_steps * n_episodes``) plus
    :data:`TRANSITION_BYTES` per transition of every seed, ``n_episodes * mean_length`` per seed
    (``mean_length`` from :func:`expected_episode_length`; ``max_steps``, the worst case, if not
    given).  Time: the vectorised loop runs until the longest episode ends, about
    ``mean_length * (1 + ln n_episodes)`` steps (the expected maximum of ``K`` exponential
    lengths is the mean times ``H_K ~ ln K + 0.58``), at most ``max_steps``, and every seed fills
    and gathers its buffer.
    """
    length = float(max_steps if mean_length is None else min(mean_length, max_steps))
    longest = min(float(max_steps), length * (1.0 + np.log(max(1, n_episodes))))
    slots = float(max_steps) * float(n_episodes)
    a, b = SAMPLER_STEP_SECONDS
    seconds = n_seeds * (longest * (a + b * n_episodes) + slots * SAMPLER_SLOT_SECONDS)
    memory = SAMPLER_BASE_BYTES + SAMPLER_SLOT_BYTES * slots + TRANSITION_BYTES * n_seeds * n_episodes * length
    return float(seconds), int(min(memory, 2.0**62))
