"""Sampling transitions from a :class:`~rlcore.mdp.FiniteMDP` with an explicit Generator.

Every sampler here is vectorised over walkers: :class:`TransitionTable` moves a batch of
states one step with a few array operations, by inverse-CDF on uniform draws.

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


def _inverse_cdf(u: np.ndarray, cum: np.ndarray) -> np.ndarray:
    """Index ``k`` with ``cum[k-1] <= u < cum[k]`` for each row (``cum`` rows end at 1)."""
    return np.minimum((u[:, None] >= cum).sum(axis=1), cum.shape[1] - 1)


def _cumulative(p: np.ndarray) -> np.ndarray:
    cum = np.cumsum(p, axis=-1)
    total = cum[..., -1:]
    return np.divide(cum, total, out=np.ones_like(cum), where=total > 0)


@dataclass(frozen=True, eq=False)
class TransitionTable:
    """The successors of every ``(s, a)`` padded to a common width ``K``, for batch sampling.

    ``succ[s, a, k]`` is the ``k``-th successor of ``P[a][s]`` (padding repeats the last
    one), ``cum`` its cumulative probability (padding = 1) and ``reward`` the expected
    reward of that transition; states in ``mdp.reward_noise`` draw their reward from
    ``noise_values`` with cumulative probabilities ``noise_cum``.
    """

    succ: np.ndarray          # S x A x K
    cum: np.ndarray           # S x A x K
    reward: np.ndarray        # S x A x K
    noisy: np.ndarray         # S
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
            counts = np.diff(p.indptr)
            rows = np.repeat(np.arange(S), counts)
            pos = np.arange(p.nnz) - p.indptr[rows]
            succ[:, a, :] = p.indices[p.indptr[1:] - 1][:, None]  # padding: the last successor
            succ[rows, a, pos] = p.indices
            prob[rows, a, pos] = p.data
            reward[rows, a, pos] = np.asarray(r.tocsr()[rows, p.indices]).ravel()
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
        """``(s', r, discount)`` for walkers in ``s`` taking ``a``, from two uniform draws each;
        ``discount = gamma (1 - terminal(s'))``."""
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


def _draw(cum: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    return _inverse_cdf(rng.random(n), np.broadcast_to(cum, (n, cum.shape[0])))


def _transitions(flat: np.ndarray, episode: np.ndarray) -> Transitions:
    """Rows ``(s, a, r, s', discount)`` as a :class:`Transitions`."""
    return Transitions(s=flat[:, 0].astype(int), a=flat[:, 1].astype(int), r=flat[:, 2],
                       s_next=flat[:, 3].astype(int), discount=flat[:, 4], episode=episode)


def random_walks(mdp: FiniteMDP, n_walks: int, length: int, rng: np.random.Generator,
                 policy: np.ndarray | None = None) -> Transitions:
    """``n_walks`` walks of ``length`` steps under ``policy`` (default: the random policy).

    Each walk starts from the start distribution and restarts from it on reaching a
    terminal state; the transition into the terminal state is kept (discount 0).
    All walks advance together; the result lists walk 0's transitions first.
    """
    pi = mdp.uniform_policy() if policy is None else np.asarray(policy, float)
    table = TransitionTable.of(mdp)
    policy_cum = _cumulative(pi)
    start_cum = _cumulative(mdp.start_distribution())
    state = _draw(start_cum, n_walks, rng)
    steps = np.zeros((length, 5, n_walks))
    for t in range(length):
        u = rng.random((n_walks, 3))
        a = sample_actions(policy_cum, state, u[:, 0])
        s_next, r, disc = table.step(state, a, u[:, 1], u[:, 2])
        steps[t] = state, a, r, s_next, disc
        state = s_next.copy()
        ended = table.terminal[s_next]
        if ended.any():
            state[ended] = _draw(start_cum, int(ended.sum()), rng)
    flat = steps.transpose(2, 0, 1).reshape(n_walks * length, 5)
    return _transitions(flat, np.repeat(np.arange(n_walks), length))


def episodes(mdp: FiniteMDP, n_episodes: int, max_steps: int, rng: np.random.Generator,
             policy: np.ndarray | None = None) -> Transitions:
    """``n_episodes`` episodes from the start distribution, each ending at a terminal state
    or after ``max_steps`` (the sampling of Table 4.1 and §5.4); all run together and are
    listed episode by episode."""
    pi = mdp.uniform_policy() if policy is None else np.asarray(policy, float)
    table = TransitionTable.of(mdp)
    policy_cum = _cumulative(pi)
    state = _draw(_cumulative(mdp.start_distribution()), n_episodes, rng)
    alive = np.ones(n_episodes, dtype=bool)
    steps = np.zeros((max_steps, 5, n_episodes))
    live = np.zeros((max_steps, n_episodes), dtype=bool)
    for t in range(max_steps):
        if not alive.any():
            break
        u = rng.random((n_episodes, 3))
        a = sample_actions(policy_cum, state, u[:, 0])
        s_next, r, disc = table.step(state, a, u[:, 1], u[:, 2])
        steps[t] = state, a, r, s_next, disc
        live[t] = alive
        alive = alive & ~table.terminal[s_next]
        state = s_next
    mask = live.T  # episode-major order
    return _transitions(steps.transpose(2, 0, 1)[mask], np.repeat(np.arange(n_episodes), mask.sum(axis=1)))
