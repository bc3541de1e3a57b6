"""Sample collection, phase 1 of GRPI (thesis Alg. 1 in §4.3, §4.3.1 step 1, §5.4).

The data set ``D`` is a :class:`~rlcore.sampling.Transitions`: rows
``(s, a, r, s', discount, episode)``, ``discount = gamma`` or 0 into a terminal state.
Two behaviours ``pi_0`` and two ways of treating the goal:

* ``sampling = "random"``: the uniform random policy over the four moves (§4.3.1: "the
  agent takes one of the four possible actions"; a move into a wall leaves it in place);
* ``sampling = "node2vec"``: node2vec's second-order biased walk of eq. 4.5 turned into
  actions (§4.3.1: "except in the case of node2vec, where we ... generate samples under
  a biased random walk defined by (4.5)").  The agent knows which moves are possible
  (where each action would take it if it succeeds) but not their probabilities: with
  ``t`` the last cell it left and ``x_a`` the cell action ``a`` aims at, it picks ``a``
  with probability proportional to

      g_pq(t, x_a) = 1/p if x_a = t,   1 if x_a is next to t,   1/q otherwise,

  over the actions that can move it (a bump into a wall is never chosen, as a walk on
  the graph never leaves the edges); before its first move, or after a reset, it picks
  uniformly among them.  The move then succeeds w.p. 0.9 as for every policy; a failed
  move keeps ``t`` (the walk's previous *node*), so the bias persists.  "Next to"
  means joined by a possible move (an edge of the ground-truth graph's support).

* ``on_goal = "reset"`` (§4.3.1: "If the agent reaches the goal state, it receives a
  reward of 100, and is randomly reset to an accessible interior state"): ``N`` walks of
  exactly ``T`` steps, restarted from the start distribution (uniform over non-terminal
  states) on reaching the goal, as :func:`rlcore.sampling.random_walks`;
* ``on_goal = "stop"`` (Alg. 1's "terminating earlier if it results in an absorbing goal
  state"; §5.4's 50 episodes of at most 200 steps): ``N`` episodes of at most ``T``
  steps, as :func:`rlcore.sampling.episodes`.

§4.3.1's text allows both readings ("each of length 100 (or terminating early when the
goal state was reached)" and "is randomly reset"); Alg. 1 (§4.2 and §4.3) says "terminating
earlier", so GRPI's default is ``"stop"`` (:class:`rlcore.control.GRPIConfig`).
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..errors import InputError
from ..mdp import FiniteMDP
from ..sampling import TransitionTable, Transitions, _cumulative, _draw, _inverse_cdf, episodes, random_walks

sp = lazy.module("scipy.sparse")

SAMPLINGS = ("random", "node2vec")
ON_GOAL = ("reset", "stop")


def intended_moves(mdp: FiniteMDP) -> np.ndarray:
    """``S x A``: the state action ``a`` moves to when it succeeds (its most likely other
    state), or -1 where it cannot leave ``s`` (a wall, the grid's edge, a terminal state)."""
    out = np.full((mdp.n_states, mdp.n_actions), -1, dtype=np.int64)
    for a, p in enumerate(mdp.P):
        moves = sp.csr_matrix(p, copy=True)
        moves.setdiag(0.0)
        moves.eliminate_zeros()
        has = np.diff(moves.indptr) > 0
        out[has, a] = np.asarray(moves.argmax(axis=1)).ravel()[has]
    return out


def _edge_keys(targets: np.ndarray) -> np.ndarray:
    """Sorted keys ``u * S + v`` of the undirected support of the possible moves."""
    S = targets.shape[0]
    src = np.repeat(np.arange(S), targets.shape[1])
    dst = targets.ravel()
    ok = dst >= 0
    keys = np.concatenate([src[ok] * S + dst[ok], dst[ok] * S + src[ok]])
    return np.unique(keys)


def _node2vec_action_cum(targets: np.ndarray, keys: np.ndarray, state: np.ndarray, prev: np.ndarray,
                         p: float, q: float) -> np.ndarray:
    """Cumulative action probabilities of the biased walk for walkers at ``state`` that last left ``prev``."""
    S = targets.shape[0]
    x = targets[state]                                   # n x A
    possible = x >= 0
    key = prev[:, None] * S + np.maximum(x, 0)
    pos = np.minimum(np.searchsorted(keys, key), keys.size - 1)
    adjacent = keys[pos] == key
    bias = np.where(x == prev[:, None], 1.0 / p, np.where(adjacent, 1.0, 1.0 / q))
    bias[prev < 0] = 1.0
    w = np.where(possible, bias, 0.0)
    stuck = ~possible.any(axis=1)
    w[stuck] = 1.0                                       # no possible move: any action (it stays)
    return _cumulative(w)


def node2vec_samples(mdp: FiniteMDP, n_walks: int, length: int, p: float, q: float,
                     rng: np.random.Generator, on_goal: str = "reset") -> Transitions:
    """``n_walks`` walks of ``length`` steps under the eq.-4.5 bias (module docstring);
    all walkers advance together and the result lists walk 0's transitions first."""
    if not (p > 0 and q > 0):
        raise InputError(f"p and q must be positive, got p = {p}, q = {q}.")
    table = TransitionTable.of(mdp)
    targets = intended_moves(mdp)
    keys = _edge_keys(targets)
    start_cum = _cumulative(mdp.start_distribution())
    state = _draw(start_cum, n_walks, rng)
    prev = np.full(n_walks, -1, dtype=np.int64)
    alive = np.ones(n_walks, dtype=bool)
    steps = np.zeros((length, 5, n_walks))
    live = np.zeros((length, n_walks), dtype=bool)
    for t in range(length):
        if not alive.any():
            break
        u = rng.random((n_walks, 3))
        a = _inverse_cdf(u[:, 0], _node2vec_action_cum(targets, keys, state, prev, p, q))
        s_next, r, disc = table.step(state, a, u[:, 1], u[:, 2])
        steps[t] = state, a, r, s_next, disc
        live[t] = alive
        prev = np.where(s_next != state, state, prev)
        state = s_next.copy()
        ended = table.terminal[s_next]
        if on_goal == "stop":
            alive &= ~ended
        elif ended.any():
            state[ended] = _draw(start_cum, int(ended.sum()), rng)
            prev[ended] = -1
    mask = live.T
    flat = steps.transpose(2, 0, 1)[mask]
    return Transitions(s=flat[:, 0].astype(int), a=flat[:, 1].astype(int), r=flat[:, 2],
                       s_next=flat[:, 3].astype(int), discount=flat[:, 4],
                       episode=np.repeat(np.arange(n_walks), mask.sum(axis=1)))


def collect(mdp: FiniteMDP, n_walks: int, length: int, rng: np.random.Generator, sampling: str = "random",
            on_goal: str = "reset", p: float = 1.0, q: float = 4.0) -> Transitions:
    """The sample set ``D`` of GRPI: ``n_walks`` walks of ``length`` steps (module docstring).

    ``sampling`` is ``"random"`` or ``"node2vec"`` (then ``p``, ``q`` bias the walk);
    ``on_goal`` is ``"reset"`` (walks of exactly ``length`` steps) or ``"stop"``
    (episodes that end at the goal).
    """
    if sampling not in SAMPLINGS:
        raise InputError(f"sampling must be one of {', '.join(SAMPLINGS)}; got {sampling!r}.")
    if on_goal not in ON_GOAL:
        raise InputError(f"on_goal must be one of {', '.join(ON_GOAL)}; got {on_goal!r}.")
    if sampling == "node2vec":
        return node2vec_samples(mdp, n_walks, length, p, q, rng, on_goal)
    if on_goal == "stop":
        return episodes(mdp, n_walks, length, rng)
    return random_walks(mdp, n_walks, length, rng)


def states_seen(data: Transitions) -> np.ndarray:
    """The distinct states of ``D`` (as ``s`` or ``s'``), sorted."""
    return np.union1d(data.s, data.s_next)
