"""Q-learning on a sample set: the model-free baseline of GRPI's phase 3 (thesis eq. 2.21, Alg. 1).

Alg. 1 allows "LSPI or Q-learning" to fit ``Q = Phi theta`` from ``D``.  Here
Q-learning replays the transitions of ``D`` (batch, off-policy: no new samples),
``epochs`` passes, each in an order shuffled by the Generator:

* tabular (eq. 2.21): ``Q(s, a) += alpha (r + discount max_a' Q(s', a') - Q(s, a))``;
* linear, on state-action features ``phi(s, a)`` (row ``s * A + a``, see
  :mod:`rlcore.control.features`):
  ``theta += alpha (r + discount max_a' phi(s', a') . theta - phi(s, a) . theta) phi(s, a)``.

``discount`` is ``gamma``, or 0 into a terminal state.  The step size ``alpha`` is
constant; linear Q-learning can diverge (it is not a contraction off-policy), which is
reported as an :class:`~rlcore.errors.InputError` suggesting a smaller ``alpha``.
With one-hot features ``e_a (x) e_s`` the linear update is the tabular one.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..sampling import Transitions

ALPHA = 0.1
EPOCHS = 20
#: |theta| beyond this is divergence.
DIVERGENCE_LIMIT = 1e12


def _check(alpha: float, epochs: int) -> None:
    if not 0.0 < alpha <= 1.0:
        raise InputError(f"alpha must be in (0, 1], got {alpha}.")
    if int(epochs) != epochs or epochs < 1:
        raise InputError(f"epochs must be a whole number of at least 1, got {epochs}.")


def tabular_q_learning(data: Transitions, n_states: int, n_actions: int, rng: np.random.Generator,
                       alpha: float = ALPHA, epochs: int = EPOCHS) -> np.ndarray:
    """``Q`` (``S x A``) after ``epochs`` shuffled passes of eq. 2.21 over ``data``."""
    _check(alpha, epochs)
    Q = np.zeros((n_states, n_actions))
    s, a, r, s2, disc = data.s, data.a, data.r, data.s_next, data.discount
    for _ in range(int(epochs)):
        for k in rng.permutation(len(data)):
            Q[s[k], a[k]] += alpha * (r[k] + disc[k] * Q[s2[k]].max() - Q[s[k], a[k]])
    return Q


def linear_q_learning(phi_sa: np.ndarray, data: Transitions, n_actions: int, rng: np.random.Generator,
                      alpha: float = ALPHA, epochs: int = EPOCHS) -> np.ndarray:
    """``theta`` after ``epochs`` shuffled passes of linear Q-learning over ``data``."""
    _check(alpha, epochs)
    phi_sa = np.asarray(phi_sa, dtype=float)
    S = phi_sa.shape[0] // n_actions
    by_state = phi_sa.reshape(S, n_actions, -1)
    theta = np.zeros(phi_sa.shape[1])
    sa = data.s * n_actions + data.a
    r, s2, disc = data.r, data.s_next, data.discount
    for _ in range(int(epochs)):
        for k in rng.permutation(len(data)):
            x = phi_sa[sa[k]]
            target = r[k] + disc[k] * np.max(by_state[s2[k]] @ theta)
            theta += alpha * (target - x @ theta) * x
        if not np.all(np.abs(theta) < DIVERGENCE_LIMIT):
            raise InputError(f"Linear Q-learning diverged at alpha = {alpha}; use a smaller step size.")
    return theta
