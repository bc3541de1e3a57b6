"""One sweep of dynamic programming at a time: the Bellman operators on explicit arrays.

The Maze & values page steps policy evaluation and value iteration live, one sweep per click
(as REINFORCEjs's GridWorld does), so a class sees the values spread from the goal.  Each sweep
is one application of a Bellman operator of thesis Ch. 2 on the arrays

* ``P[a, s, s']``: the transition probabilities (a sequence of ``S x S`` matrices, one per
  action: a dense ``A x S x S`` array or :attr:`rlcore.FiniteMDP.P`'s sparse matrices),
* ``R[s, a]``: the expected reward of taking ``a`` in ``s``,
* ``gamma`` and ``continuation[s'] = 1 - terminal[s']``: termination carried by the discount
  (dm_env's convention, :mod:`rlcore.mdp`), so a transition into a goal carries no value on.

Bellman expectation operator of a policy ``pi`` (eq. 2.13)::

    (T_pi V)(s) = sum_a pi(a|s) [ R(s, a) + gamma sum_s' P(s'|s, a) continuation(s') V(s') ]

Bellman optimality operator (eq. 2.10 and 2.12: value iteration)::

    (T V)(s) = max_a [ R(s, a) + gamma sum_s' P(s'|s, a) continuation(s') V(s') ]

Both are gamma-contractions in the max norm for gamma < 1, so ``k`` sweeps from ``V_0 = 0``
are within ``gamma^k max|V|`` of the fixed point (V_pi, V*).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _lazy as lazy
from .errors import InputError
from .mdp import FiniteMDP

sp = lazy.module("scipy.sparse")

#: The two live operators, as the page names them.
OPERATORS = ("policy evaluation", "value iteration")
#: Most sweeps one request computes (the page's bound: every value converged long before).
MAX_SWEEPS = 2000


@dataclass(frozen=True, eq=False)
class BellmanArrays:
    """``P[a]`` (``S x S`` each, dense or sparse), ``R`` (``S x A``), ``gamma`` and
    ``continuation`` (``S``) of one MDP: the operators' inputs (module docstring)."""

    P: tuple
    R: np.ndarray
    gamma: float
    continuation: np.ndarray

    def __post_init__(self):
        S, A = np.shape(self.R)
        if len(self.P) != A or any(np.shape(p) != (S, S) for p in self.P):
            raise InputError(f"P must hold {A} matrices of {S} x {S} (one per action of R).")
        if np.shape(self.continuation) != (S,):
            raise InputError(f"continuation must have one entry per state ({S}).")
        if not 0.0 < float(self.gamma) <= 1.0:
            raise InputError(f"gamma must be in (0, 1], got {self.gamma}.")

    @classmethod
    def of(cls, mdp: FiniteMDP) -> "BellmanArrays":
        return cls(tuple(mdp.P), mdp.R, float(mdp.gamma), mdp.continuation)

    def action_values(self, V: np.ndarray) -> np.ndarray:
        """``Q[s, a] = R[s, a] + gamma sum_s' P[a, s, s'] continuation[s'] V[s']`` (one backup)."""
        carried = self.continuation * np.asarray(V, dtype=float)
        return self.R + self.gamma * np.stack([np.asarray(p @ carried).ravel() for p in self.P], axis=1)


def expectation_sweep(arrays: BellmanArrays, pi: np.ndarray, V: np.ndarray) -> np.ndarray:
    """``T_pi V`` (eq. 2.13): one sweep of policy evaluation of ``pi`` (``S x A``, rows sum to 1)."""
    return np.sum(np.asarray(pi, dtype=float) * arrays.action_values(V), axis=1)


def optimality_sweep(arrays: BellmanArrays, V: np.ndarray) -> np.ndarray:
    """``T V = max_a Q(s, a)``: one sweep of value iteration."""
    return arrays.action_values(V).max(axis=1)


def sweeps(arrays: BellmanArrays, operator: str, k: int, pi: np.ndarray | None = None,
           V0: np.ndarray | None = None) -> np.ndarray:
    """``V_k``: ``k`` applications of ``operator`` (:data:`OPERATORS`) from ``V0`` (default 0);
    policy evaluation needs ``pi``."""
    if operator not in OPERATORS:
        raise InputError(f"operator must be one of {', '.join(OPERATORS)}; got {operator!r}.")
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 <= k <= MAX_SWEEPS:
        raise InputError(f"The number of sweeps must be a whole number from 0 to {MAX_SWEEPS}, not {k!r}.")
    if operator == OPERATORS[0] and pi is None:
        raise InputError("Policy evaluation needs the policy pi it evaluates.")
    V = np.zeros(len(arrays.continuation)) if V0 is None else np.asarray(V0, dtype=float).copy()
    for _ in range(int(k)):
        V = expectation_sweep(arrays, pi, V) if operator == OPERATORS[0] else optimality_sweep(arrays, V)
    return V


def greedy_actions(arrays: BellmanArrays, V: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """``S x A`` one-hot: the greedy policy of ``V`` (ties to the lowest action, as
    :func:`rlcore.greedy_policy`), the arrows the page draws after each sweep."""
    Q = arrays.action_values(V)
    best = np.argmax(Q >= Q.max(axis=1, keepdims=True) - tol, axis=1)
    out = np.zeros_like(Q)
    out[np.arange(Q.shape[0]), best] = 1.0
    return out


def dense_arrays(mdp: FiniteMDP) -> BellmanArrays:
    """The same arrays with a dense ``P[a, s, s']`` (small MDPs: tests, a textbook check)."""
    return BellmanArrays(tuple(np.asarray(sp.csr_matrix(p).toarray()) for p in mdp.P), mdp.R, float(mdp.gamma),
                         mdp.continuation)
