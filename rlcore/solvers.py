"""Exact dynamic programming on a :class:`~rlcore.mdp.FiniteMDP` (thesis Ch. 2).

With ``M_pi = P_pi diag(1 - terminal)`` (a transition into a terminal state is not
discounted onward, see :mod:`rlcore.mdp`):

* exact policy evaluation (eq. 2.13-2.14): ``V_pi = (I - gamma M_pi)^-1 r_pi``,
  a sparse linear solve;
* iterative policy evaluation: ``V <- r_pi + gamma M_pi V`` until the change is small;
* ``Q(s, a) = R(s, a) + gamma sum_s' P[a][s, s'] (1 - terminal(s')) V(s')``;
* value iteration: ``V <- max_a Q(s, a)``; policy iteration: evaluate exactly, act
  greedily, stop when the greedy policy is stable;
* the successor representation (eq. 5.13): ``Psi = (I - gamma M_pi)^-1``, so that
  ``V_pi = Psi r_pi``.

With ``gamma = 1`` these sums are finite only when the episodes end: a policy's values
need it to be *proper* (from every state a terminal state is reached with probability 1,
i.e. in the graph of ``P_pi`` every state has a path into a terminal state, the chain
being finite), and the optimal values need a terminal reachable from every state under
some policy (a path in the union of the ``P[a]``).  Otherwise ``I - M_pi`` is singular and
the solvers would return arbitrary numbers, so they raise :class:`~rlcore.errors.InputError`
(:func:`check_terminal_reachable`).
"""

from __future__ import annotations

import numpy as np

from . import _lazy as lazy
from .errors import InputError
from .mdp import FiniteMDP
from .threads import on_states

sp = lazy.module("scipy.sparse")
spla = lazy.module("scipy.sparse.linalg")
breadth_first_order = lazy.function("scipy.sparse.csgraph", "breadth_first_order")


def states_without_terminal(mdp: FiniteMDP, moves: sp.spmatrix) -> np.ndarray:
    """The states with no path into a terminal state in the graph of ``moves`` (an
    ``S x S`` matrix, ``s -> s'`` an edge where it is positive): a breadth-first search
    from the terminal states along reversed edges, through one extra source node."""
    n = mdp.n_states
    edges = sp.coo_matrix(moves)
    keep = edges.data > 0
    terminals = np.flatnonzero(mdp.terminal)
    # Reversed edges s' -> s, plus the source n -> every terminal state.
    rows = np.concatenate([edges.col[keep], np.full(terminals.shape[0], n)])
    cols = np.concatenate([edges.row[keep], terminals])
    graph = sp.csr_matrix((np.ones(rows.shape[0]), (rows, cols)), shape=(n + 1, n + 1))
    reached = np.zeros(n + 1, dtype=bool)
    reached[breadth_first_order(graph, n, directed=True, return_predecessors=False)] = True
    return np.flatnonzero(~reached[:n])


def _state_name(mdp: FiniteMDP, s: int) -> str:
    if mdp.coords is not None and mdp.coords[s][0] >= 0:
        return str(tuple(int(x) for x in mdp.coords[s]))
    return mdp.state_names()[s]


def check_terminal_reachable(mdp: FiniteMDP, pi: np.ndarray | None = None) -> None:
    """With ``gamma = 1``, raise InputError unless a terminal state is reached from every
    state: under ``pi`` (a proper policy), or with ``pi = None`` under some policy."""
    if mdp.gamma < 1.0:
        return
    moves = sum(mdp.P) if pi is None else mdp.policy_matrix(pi)
    stuck = states_without_terminal(mdp, moves)
    if stuck.size:
        whose = "under any policy" if pi is None else "under this policy"
        raise InputError(
            f"With gamma = 1 the values are infinite or undefined: no terminal state can be reached "
            f"{whose} from {stuck.size} of {mdp.n_states} states, e.g. {_state_name(mdp, int(stuck[0]))}; "
            f"use gamma < 1."
        )


def policy_evaluation(mdp: FiniteMDP, pi: np.ndarray) -> np.ndarray:
    """Exact ``V_pi`` by a sparse solve of ``(I - gamma M_pi) V = r_pi`` (eq. 2.14)."""
    check_terminal_reachable(mdp, pi)
    A = sp.identity(mdp.n_states, format="csc") - mdp.gamma * mdp.continuing_matrix(pi)
    return np.asarray(spla.spsolve(sp.csc_matrix(A), mdp.policy_reward(pi)), dtype=float).ravel()


def iterative_policy_evaluation(mdp: FiniteMDP, pi: np.ndarray, tol: float = 1e-10,
                                max_iter: int = 100_000) -> np.ndarray:
    """``V <- r_pi + gamma M_pi V`` from ``V = 0`` until ``max |dV| < tol`` (eq. 2.13)."""
    check_terminal_reachable(mdp, pi)
    M = mdp.continuing_matrix(pi)
    r = mdp.policy_reward(pi)
    V = np.zeros(mdp.n_states)
    for _ in range(max_iter):
        new = r + mdp.gamma * (M @ V)
        if np.max(np.abs(new - V)) < tol:
            return new
        V = new
    return V


def q_from_v(mdp: FiniteMDP, V: np.ndarray) -> np.ndarray:
    """``Q[s, a] = R[s, a] + gamma P[a] ((1 - terminal) * V)``."""
    cont = mdp.continuation * V
    return mdp.R + mdp.gamma * np.stack([p @ cont for p in mdp.P], axis=1)


def greedy_policy(mdp: FiniteMDP, V: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Deterministic greedy policy (``S x A`` one-hot); ties go to the lowest action."""
    Q = q_from_v(mdp, V)
    best = np.argmax(Q >= Q.max(axis=1, keepdims=True) - tol, axis=1)
    pi = np.zeros_like(Q)
    pi[np.arange(mdp.n_states), best] = 1.0
    return pi


def value_iteration(mdp: FiniteMDP, tol: float = 1e-10, max_iter: int = 100_000) -> np.ndarray:
    """Optimal ``V*`` by ``V <- max_a Q(s, a)`` until ``max |dV| < tol``.

    With ``gamma = 1`` a terminal must be reachable from every state, and a run that has not
    converged after ``max_iter`` sweeps (a loop that gains reward forever) raises InputError."""
    check_terminal_reachable(mdp)
    V = np.zeros(mdp.n_states)
    for _ in range(max_iter):
        new = q_from_v(mdp, V).max(axis=1)
        if np.max(np.abs(new - V)) < tol:
            return new
        V = new
    if mdp.gamma >= 1.0:
        raise InputError(f"With gamma = 1 value iteration did not converge in {max_iter} sweeps "
                         "(the optimal values may be infinite); use gamma < 1.")
    return V


def policy_iteration(mdp: FiniteMDP, max_iter: int = 1_000, tol: float = 1e-10) -> tuple[np.ndarray, np.ndarray]:
    """Policy iteration from the uniform policy; returns ``(V*, pi*)``.

    A state's action changes only where another is better by more than ``tol`` (relative
    to the largest ``|Q|``): far from the goal, actions' values differ by less than the
    solver's round-off, and switching between such near-ties made the iteration wander
    for its whole ``max_iter`` (the three-room: 1,000 evaluations, 100 s) without
    improving anything.  With strict improvement each step is a real one, so it stops.
    """
    pi = mdp.uniform_policy()
    V = policy_evaluation(mdp, pi)
    current = None
    for _ in range(max_iter):
        Q = q_from_v(mdp, V)
        best = np.argmax(Q, axis=1)
        if current is not None:
            margin = tol * max(1.0, float(np.abs(Q).max()))
            rows = np.arange(mdp.n_states)
            keep = Q[rows, best] <= Q[rows, current] + margin
            if keep.all():
                return V, pi
            best = np.where(keep, current, best)
        current = best
        pi = np.zeros_like(Q)
        pi[np.arange(mdp.n_states), best] = 1.0
        V = policy_evaluation(mdp, pi)
    return V, pi


def optimal_values(mdp: FiniteMDP) -> np.ndarray:
    """``V*``: policy iteration when ``gamma < 1``; value iteration when ``gamma = 1``,
    where an improper intermediate policy (one that never terminates) would make the
    exact evaluation singular."""
    if mdp.gamma < 1.0:
        return policy_iteration(mdp)[0]
    return value_iteration(mdp)


def random_policy_values(mdp: FiniteMDP) -> np.ndarray:
    """Values of the environment's random policy (uniform, or its ``default_policy``)."""
    return policy_evaluation(mdp, mdp.uniform_policy())


def state_values(mdp: FiniteMDP, policy: str) -> np.ndarray:
    """``V`` of the ``"random"`` or the ``"optimal"`` policy."""
    if policy == "random":
        return random_policy_values(mdp)
    if policy == "optimal":
        return optimal_values(mdp)
    raise ValueError(f"policy must be 'random' or 'optimal', got {policy!r}")


@on_states
def successor_representation(mdp: FiniteMDP, pi: np.ndarray | None = None) -> np.ndarray:
    """Dense ``Psi = (I - gamma M_pi)^-1`` (eq. 5.13); ``pi`` defaults to the random policy."""
    pi = mdp.uniform_policy() if pi is None else pi
    check_terminal_reachable(mdp, pi)
    M = mdp.continuing_matrix(pi).toarray()
    return np.linalg.solve(np.eye(mdp.n_states) - mdp.gamma * M, np.eye(mdp.n_states))
