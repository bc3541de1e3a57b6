"""Sampling transitions from a :class:`~rlcore.mdp.FiniteMDP` with an explicit Generator.

``Transitions`` is a batch of ``(s, a, r, s', discount)`` arrays, the sample set ``D``
of GRPI (thesis Alg. 1 in §4.3): random walks of a given length, each started at a
state drawn from the start distribution and restarted there whenever it reaches a
terminal state (§4.3.1: "reset to a random accessible cell on reaching the goal").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mdp import FiniteMDP


@dataclass(frozen=True, eq=False)
class Transitions:
    """Arrays of equal length: ``s, a, r, s_next, discount`` and the walk each belongs to."""

    s: np.ndarray
    a: np.ndarray
    r: np.ndarray
    s_next: np.ndarray
    discount: np.ndarray
    episode: np.ndarray

    def __len__(self) -> int:
        return int(self.s.shape[0])


class Sampler:
    """Draws next states and rewards; precomputes cumulative rows of every ``P[a]``."""

    def __init__(self, mdp: FiniteMDP):
        self.mdp = mdp
        self._rows = [(p.indptr, p.indices, p.data, _aligned_rewards(p, r))
                      for p, r in zip(mdp.P, mdp.R_sas)]
        self.noise = {int(s): (np.asarray(v, float), np.asarray(q, float)) for s, v, q in mdp.reward_noise}

    def step(self, s: int, a: int, rng: np.random.Generator) -> tuple[int, float, float]:
        """One transition: ``(s', r, discount)`` with ``discount = gamma (1 - terminal(s'))``."""
        indptr, indices, data, rewards = self._rows[a]
        lo, hi = indptr[s], indptr[s + 1]
        k = lo + int(np.searchsorted(np.cumsum(data[lo:hi]), rng.random() * data[lo:hi].sum(), side="right"))
        k = min(k, hi - 1)
        s_next = int(indices[k])
        if s in self.noise:
            values, probs = self.noise[s]
            r = float(values[rng.choice(len(values), p=probs)])
        else:
            r = float(rewards[k])
        discount = 0.0 if self.mdp.terminal[s_next] else self.mdp.gamma
        return s_next, r, discount


def _aligned_rewards(p, r) -> np.ndarray:
    """``R_sas`` values at the stored entries of ``p``, in ``p``'s order (0 where absent)."""
    n = p.shape[1]
    p_keys = np.repeat(np.arange(p.shape[0]), np.diff(p.indptr)) * n + p.indices
    r = r.tocoo()
    r_keys = r.row.astype(np.int64) * n + r.col
    order = np.argsort(r_keys)
    r_keys, r_vals = r_keys[order], r.data[order]
    pos = np.clip(np.searchsorted(r_keys, p_keys), 0, max(len(r_keys) - 1, 0))
    found = (len(r_keys) > 0) & (r_keys[pos] == p_keys) if len(r_keys) else np.zeros(len(p_keys), bool)
    return np.where(found, r_vals[pos] if len(r_keys) else 0.0, 0.0)


def sample_action(pi_row: np.ndarray, rng: np.random.Generator) -> int:
    return int(rng.choice(pi_row.shape[0], p=pi_row))


def random_walks(mdp: FiniteMDP, n_walks: int, length: int, rng: np.random.Generator,
                 policy: np.ndarray | None = None) -> Transitions:
    """``n_walks`` walks of ``length`` steps under ``policy`` (default: the random policy).

    Each walk starts from the start distribution and restarts from it on reaching a
    terminal state; the transition into the terminal state is kept (discount 0).
    """
    pi = mdp.uniform_policy() if policy is None else np.asarray(policy, float)
    sampler = Sampler(mdp)
    start = mdp.start_distribution()
    cols = {k: [] for k in ("s", "a", "r", "s_next", "discount", "episode")}
    for w in range(n_walks):
        s = int(rng.choice(mdp.n_states, p=start))
        for _ in range(length):
            a = sample_action(pi[s], rng)
            s_next, r, disc = sampler.step(s, a, rng)
            for key, val in (("s", s), ("a", a), ("r", r), ("s_next", s_next), ("discount", disc), ("episode", w)):
                cols[key].append(val)
            s = int(rng.choice(mdp.n_states, p=start)) if mdp.terminal[s_next] else s_next
    return Transitions(
        s=np.array(cols["s"], dtype=int), a=np.array(cols["a"], dtype=int),
        r=np.array(cols["r"], dtype=float), s_next=np.array(cols["s_next"], dtype=int),
        discount=np.array(cols["discount"], dtype=float), episode=np.array(cols["episode"], dtype=int),
    )


def episodes(mdp: FiniteMDP, n_episodes: int, max_steps: int, rng: np.random.Generator,
             policy: np.ndarray | None = None) -> Transitions:
    """``n_episodes`` episodes from the start distribution, each ending at a terminal state
    or after ``max_steps`` (the sampling of Table 4.1 and §5.4)."""
    pi = mdp.uniform_policy() if policy is None else np.asarray(policy, float)
    sampler = Sampler(mdp)
    start = mdp.start_distribution()
    rows = []
    for e in range(n_episodes):
        s = int(rng.choice(mdp.n_states, p=start))
        for _ in range(max_steps):
            a = sample_action(pi[s], rng)
            s_next, r, disc = sampler.step(s, a, rng)
            rows.append((s, a, r, s_next, disc, e))
            if mdp.terminal[s_next]:
                break
            s = s_next
    arr = np.array(rows, dtype=float).reshape(-1, 6)
    return Transitions(
        s=arr[:, 0].astype(int), a=arr[:, 1].astype(int), r=arr[:, 2], s_next=arr[:, 3].astype(int),
        discount=arr[:, 4], episode=arr[:, 5].astype(int),
    )
