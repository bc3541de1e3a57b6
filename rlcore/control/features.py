"""State-action features for LSTDQ / LSPI (thesis eq. 2.25, eq. 5.12).

Every state-action feature matrix here is ``(S * A) x k`` with row ``s * A + a`` for the
pair ``(s, a)`` (the token order of :mod:`rlcore.representations.state2vec`), so
``Q(s, a) = Phi[s * A + a] @ theta`` and ``Q = (Phi @ theta).reshape(S, A)``.

Two constructions:

* ``"block"``, from state features ``phi(s)`` in ``R^d`` (any registered
  representation): one block of ``d`` weights per action, as in Lagoudakis & Parr
  (2003) and Mahadevan & Maggioni's RPI,

      phi(s, a) = e_a (x) phi(s)  in R^(A d):  phi(s) in block a, zeros elsewhere,

  so ``Q(s, a) = theta_a . phi(s)``: each action has its own linear value function on
  the shared state features;
* ``"embedding"``, the method's own state-action embeddings ``Phi(s, a)`` in ``R^d``
  (state2vec, eq. 5.12: ``Q(s, a) = Phi(s, a)^T theta``): ``d`` weights in all.

``"auto"`` takes ``"embedding"`` for methods that learn state-action embeddings
(state2vec) and ``"block"`` otherwise.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from ..representations import FeatureSpec, compute_features
from ..representations.registry import check_dimension
from ..representations.state2vec import state_action_embeddings
from ..sampling import Transitions

CONSTRUCTIONS = ("auto", "block", "embedding")

#: Methods with their own state-action embeddings: ``(mdp, dim, rng, params, data) -> (S*A) x dim``.
STATE_ACTION_BUILDERS = {"state2vec": state_action_embeddings}


def block_features(phi: np.ndarray, n_actions: int) -> np.ndarray:
    """``phi(s, a) = e_a (x) phi(s)``: ``(S * A) x (A * d)``, row ``s * A + a`` (module docstring)."""
    phi = np.asarray(phi, dtype=float)
    S, d = phi.shape
    out = np.zeros((S, n_actions, n_actions, d))
    for a in range(n_actions):
        out[:, a, a, :] = phi
    return out.reshape(S * n_actions, n_actions * d)


def resolve_construction(method: str, construction: str) -> str:
    """``"block"`` or ``"embedding"`` for ``method`` (``"auto"``: embedding where the method has one)."""
    if construction not in CONSTRUCTIONS:
        raise InputError(f"construction must be one of {', '.join(CONSTRUCTIONS)}; got {construction!r}.")
    if construction == "auto":
        return "embedding" if method in STATE_ACTION_BUILDERS else "block"
    if construction == "embedding" and method not in STATE_ACTION_BUILDERS:
        raise InputError(f"{method} has no state-action embedding; use construction 'block' "
                         f"(methods with one: {', '.join(sorted(STATE_ACTION_BUILDERS))}).")
    return construction


def state_action_features(mdp: FiniteMDP, spec: FeatureSpec, data: Transitions | None = None,
                          construction: str = "auto") -> np.ndarray:
    """The ``(S * A) x k`` features of ``spec``, learned from ``data`` when given (``embed(D, d)``).

    ``k = A * d`` for ``"block"``, ``d`` for ``"embedding"``; same spec and data, same numbers.
    """
    kind = resolve_construction(spec.method, construction)
    if kind == "block":
        return block_features(compute_features(mdp, spec, data), mdp.n_actions)
    check_dimension(mdp, spec)
    rng = np.random.default_rng(spec.seed)
    return np.asarray(STATE_ACTION_BUILDERS[spec.method](mdp, spec.dim, rng, spec.kwargs, data), dtype=float)
