"""Closed forms for the prediction learners of Chapter 6 (used by tests, studies and the app).

With ``M = P_pi diag(1 - terminal)`` (transitions into a terminal state do not
continue), ``r = r_pi`` and ``mu_0`` the start distribution:

* expected visits per episode (the on-policy weighting of episodic TD):
  ``d^T = mu_0^T (I - M)^-1``;
* the expected trace (eq. 6.6, predecessor features): with
  ``N = (I - gamma lambda M)^-1``, ``d(s) z(s) = sum_s' d(s') N[s', s] x(s')``,
  i.e. ``z(s) = X^T diag(d) N[:, s] / d(s)`` - the features of the possible pasts
  of ``s``, discounted by ``gamma lambda`` backwards in time;
* the TD(lambda) fixed point for linear values ``V = X w`` (forward view of
  ``E[delta_t e_t] = 0``): ``A w = b`` with
  ``A = X^T D N (I - gamma M) X`` and ``b = X^T D N r``, ``D = diag(d)``.
  By Proposition 4, ET(lambda, eta) has the fixed point of TD(lambda eta).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from ..threads import on_states


@on_states
def expected_visits(mdp: FiniteMDP, policy: np.ndarray | None = None) -> np.ndarray:
    """``d(s)``: expected number of visits to ``s`` per episode under ``policy``."""
    pi = mdp.uniform_policy() if policy is None else policy
    M = mdp.continuing_matrix(pi).toarray()
    try:
        return np.linalg.solve((np.eye(mdp.n_states) - M).T, mdp.start_distribution())
    except np.linalg.LinAlgError:
        raise InputError("The policy never terminates from some start state: episodic visits are infinite.") from None


@on_states
def expected_traces(mdp: FiniteMDP, lam: float, policy: np.ndarray | None = None,
                    features: np.ndarray | None = None) -> np.ndarray:
    """``Z[s] = z(s) = E[e_t | S_t = s]`` for accumulating traces (``S x d``; tabular by default)."""
    pi = mdp.uniform_policy() if policy is None else policy
    X = np.eye(mdp.n_states) if features is None else np.asarray(features, dtype=float)
    d = expected_visits(mdp, pi)
    N = np.linalg.inv(np.eye(mdp.n_states) - mdp.gamma * lam * mdp.continuing_matrix(pi).toarray())
    weighted = (X * d[:, None]).T @ N                            # d x S: sum_s' d(s') x(s') N[s', s]
    with np.errstate(divide="ignore", invalid="ignore"):
        Z = np.where(d[None, :] > 0, weighted / d[None, :], 0.0)
    return Z.T


@on_states
def td_fixed_point(mdp: FiniteMDP, features: np.ndarray, lam: float,
                   policy: np.ndarray | None = None) -> np.ndarray:
    """Weights ``w`` of the linear TD(lambda) fixed point (see the module docstring)."""
    pi = mdp.uniform_policy() if policy is None else policy
    X = np.asarray(features, dtype=float)
    M = mdp.continuing_matrix(pi).toarray()
    I = np.eye(mdp.n_states)
    d = expected_visits(mdp, pi)
    DN = d[:, None] * np.linalg.inv(I - mdp.gamma * lam * M)
    A = X.T @ DN @ (I - mdp.gamma * M) @ X
    b = X.T @ DN @ mdp.policy_reward(pi)
    return np.linalg.lstsq(A, b, rcond=None)[0]
