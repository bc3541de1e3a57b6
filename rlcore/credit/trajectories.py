"""Vectorised sampling of transitions for the credit-assignment learners.

:class:`TransitionTable` stores, for every ``(s, a)``, the successors of ``P[a][s]``
padded to a common width with their cumulative probabilities and expected rewards,
and the reward distributions of ``mdp.reward_noise``; :meth:`TransitionTable.step`
then moves a whole batch of walkers with a few array operations (the same dynamics as
:class:`rlcore.sampling.Sampler`: next state by inverse-CDF on a uniform draw,
``discount = gamma (1 - terminal(s'))``, a noisy state's reward drawn from its
distribution).

:func:`sample_streams` draws, for each seed, ``K`` consecutive episodes of a fixed
policy (prediction: the trajectories do not depend on the learner, so every learner
and hyperparameter of a seed sees the same episodes - common random numbers).
Episodes start from ``mdp.start_distribution()`` and end on reaching a terminal state
or after ``max_steps`` transitions (then truncated: the last transition bootstraps as
usual and the next episode resets the traces).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP


def _inverse_cdf(u: np.ndarray, cum: np.ndarray) -> np.ndarray:
    """Index ``k`` with ``cum[k-1] <= u < cum[k]`` for each row (``cum`` rows end at 1)."""
    return np.minimum((u[:, None] >= cum).sum(axis=1), cum.shape[1] - 1)


def _cumulative(p: np.ndarray) -> np.ndarray:
    cum = np.cumsum(p, axis=-1)
    total = cum[..., -1:]
    return np.divide(cum, total, out=np.ones_like(cum), where=total > 0)


@dataclass(frozen=True, eq=False)
class TransitionTable:
    """Padded successor table of an MDP; see the module docstring."""

    succ: np.ndarray          # S x A x K
    cum: np.ndarray           # S x A x K, cumulative probabilities (padding = 1)
    reward: np.ndarray        # S x A x K expected reward of s -a-> succ
    noisy: np.ndarray         # S, states whose reward is drawn from a distribution
    noise_values: np.ndarray  # S x J
    noise_cum: np.ndarray     # S x J
    terminal: np.ndarray
    gamma: float

    @classmethod
    def of(cls, mdp: FiniteMDP) -> "TransitionTable":
        S, A = mdp.n_states, mdp.n_actions
        width = max(int(np.diff(p.indptr).max(initial=1)) for p in mdp.P)
        succ = np.zeros((S, A, width), dtype=int)
        prob = np.zeros((S, A, width))
        reward = np.zeros((S, A, width))
        for a, (p, r) in enumerate(zip(mdp.P, mdp.R_sas)):
            r = r.tocsr()
            for s in range(S):
                lo, hi = p.indptr[s], p.indptr[s + 1]
                cols = p.indices[lo:hi]
                succ[s, a, : cols.size] = cols
                succ[s, a, cols.size:] = cols[-1] if cols.size else s
                prob[s, a, : cols.size] = p.data[lo:hi]
                reward[s, a, : cols.size] = np.asarray(r[s, cols].todense()).ravel()
        n_values = max([len(v) for _, v, _ in mdp.reward_noise], default=1)
        noisy = np.zeros(S, dtype=bool)
        values = np.zeros((S, n_values))
        probs = np.zeros((S, n_values))
        probs[:, 0] = 1.0
        for s, v, q in mdp.reward_noise:
            noisy[s] = True
            values[s, : len(v)] = v
            probs[s] = 0.0
            probs[s, : len(q)] = q
        return cls(succ, _cumulative(prob), reward, noisy, values, _cumulative(probs),
                   mdp.terminal.copy(), float(mdp.gamma))

    def step(self, s: np.ndarray, a: np.ndarray, u_next: np.ndarray, u_reward: np.ndarray):
        """``(s', r, discount)`` for walkers in ``s`` taking ``a``, from two uniform draws each."""
        k = _inverse_cdf(u_next, self.cum[s, a])
        s_next = self.succ[s, a, k]
        r = self.reward[s, a, k]
        noisy = self.noisy[s]
        if noisy.any():
            j = _inverse_cdf(u_reward[noisy], self.noise_cum[s[noisy]])
            r = r.copy()
            r[noisy] = self.noise_values[s[noisy], j]
        discount = np.where(self.terminal[s_next], 0.0, self.gamma)
        return s_next, r, discount


def sample_actions(policy_cum: np.ndarray, s: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Actions drawn from the rows ``s`` of a cumulative policy (``S x A``)."""
    return _inverse_cdf(u, policy_cum[s])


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


def _episodes_of_one_seed(table: TransitionTable, policy_cum: np.ndarray, start_cum: np.ndarray,
                          n_episodes: int, max_steps: int, rng: np.random.Generator):
    """All ``n_episodes`` in parallel; returns the concatenated stream of one seed."""
    state = _inverse_cdf(rng.random(n_episodes), start_cum[None, :].repeat(n_episodes, 0))
    alive = np.ones(n_episodes, dtype=bool)
    cols = []
    for _ in range(max_steps):
        if not alive.any():
            break
        live = np.flatnonzero(alive)
        u = rng.random((live.size, 3))
        s = state[live]
        a = sample_actions(policy_cum, s, u[:, 0])
        s_next, r, disc = table.step(s, a, u[:, 1], u[:, 2])
        step = np.zeros((n_episodes, 4))
        step[live] = np.stack([s, r, s_next, disc], axis=1)
        cols.append((alive.copy(), step))
        state[live] = s_next
        alive[live] = ~table.terminal[s_next]
    mask = np.stack([m for m, _ in cols], axis=1)              # E x T
    data = np.stack([d for _, d in cols], axis=1)              # E x T x 4
    lengths = mask.sum(axis=1)
    flat = data[mask]                                          # episodes in order
    ends = np.cumsum(lengths)
    first = np.zeros(flat.shape[0], dtype=bool)
    first[ends - lengths] = True
    last = np.zeros(flat.shape[0], dtype=bool)
    last[ends - 1] = True
    episode = np.repeat(np.arange(n_episodes), lengths)
    return flat, first, last, episode


def sample_streams(mdp: FiniteMDP, n_episodes: int, rngs: list[np.random.Generator],
                   policy: np.ndarray | None = None, max_steps: int = 1000) -> EpisodeStreams:
    """``n_episodes`` episodes of ``policy`` (default: the random policy) for each Generator."""
    if n_episodes < 1:
        raise InputError(f"The number of episodes must be at least 1, got {n_episodes}.")
    if max_steps < 1:
        raise InputError(f"The episode length cap must be at least 1, got {max_steps}.")
    pi = mdp.uniform_policy() if policy is None else np.asarray(policy, dtype=float)
    table = TransitionTable.of(mdp)
    policy_cum = _cumulative(pi)
    start_cum = _cumulative(mdp.start_distribution())
    per_seed = [_episodes_of_one_seed(table, policy_cum, start_cum, n_episodes, max_steps, rng) for rng in rngs]
    N = max(flat.shape[0] for flat, *_ in per_seed)
    n = len(per_seed)
    out = {k: np.zeros((n, N)) for k in ("s", "r", "s_next", "discount")}
    flags = {k: np.zeros((n, N), dtype=bool) for k in ("first", "last", "active")}
    episode = np.full((n, N), n_episodes - 1, dtype=int)
    for i, (flat, first, last, ep) in enumerate(per_seed):
        L = flat.shape[0]
        for j, key in enumerate(("s", "r", "s_next", "discount")):
            out[key][i, :L] = flat[:, j]
        flags["first"][i, :L], flags["last"][i, :L], flags["active"][i, :L] = first, last, True
        episode[i, :L] = ep
        # Padding repeats a harmless self-transition of the last state with step size 0.
        out["s"][i, L:] = out["s_next"][i, L:] = flat[-1, 2]
    return EpisodeStreams(out["s"].astype(int), out["r"], out["s_next"].astype(int), out["discount"],
                          flags["first"], flags["last"], flags["active"], episode)
