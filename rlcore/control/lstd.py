"""LSTD, LSTDQ and LSPI on a sample set (thesis §2.6.1, eq. 2.23-2.25; Lagoudakis & Parr 2003).

**LSTD** (eq. 2.24, Bradtke & Barto): for state features ``phi`` and samples
``(s_k, r_k, s'_k, discount_k)`` of one policy,

    b = sum_k r_k phi(s_k),
    M = sum_k phi(s_k) (phi(s_k) - discount_k phi(s'_k))^T + eps I,      theta = M^-1 b,

so ``V(s) = phi(s) . theta``.  ``discount_k`` is ``gamma`` or 0 into a terminal state
(:mod:`rlcore.mdp`), so a terminal state's features never enter.  With one-hot features
and ``eps = 0`` this is the value of the maximum-likelihood model of the samples, which
converges to exact policy evaluation as the data grow.

**LSTDQ** (Lagoudakis & Parr, Fig. 5): the same on state-action features
``phi(s, a)`` (:mod:`rlcore.control.features`, row ``s * A + a``) for a target policy
``pi``, with the next pair's features averaged over ``pi`` (off-policy: the samples may
come from any behaviour),

    M = sum_k phi(s_k, a_k) (phi(s_k, a_k) - discount_k sum_a' pi(a'|s'_k) phi(s'_k, a'))^T + eps I.

The sums run over the distinct ``(s, a, s', discount)`` rows of the samples with their
counts and summed rewards: the same matrix, in one pass over a few thousand rows
however many samples there are.

**LSPI**: ``pi_0`` (default the uniform random policy), then
``theta_k = LSTDQ(pi_(k-1))``, ``pi_k = greedy(Phi theta_k)`` (ties to the lowest
action), until ``||theta_k - theta_(k-1)||_2 < tol`` (Lagoudakis & Parr's criterion) or
``pi_k = pi_(k-1)`` (then ``theta`` cannot change again), at most ``max_iterations``
iterations; a greedy policy that comes back after others is a cycle, reported as such
(:func:`lspi`).  The regulariser ``eps I`` of eq. 2.24 keeps ``M`` invertible where some
feature direction has no sample (an action never tried in a state, a state never
seen); ``eps = 0`` with such a direction is a singular system and an
:class:`~rlcore.errors.InputError`.  ``M`` is a sum over samples, so ``eps`` is
negligible next to directions that have data.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..sampling import Transitions
from ..threads import blas_threads

#: Defaults: eps of eq. 2.24, Lagoudakis & Parr's stopping distance and iteration cap.
EPSILON = 1e-2
TOL = 1e-5
MAX_ITERATIONS = 20


def _solve(M: np.ndarray, b: np.ndarray, epsilon: float, what: str) -> np.ndarray:
    """``M^-1 b`` or an InputError naming the singular system."""
    hint = " (raise epsilon above 0)" if epsilon == 0 else " (raise epsilon)"
    try:
        theta = np.linalg.solve(M, b)
    except np.linalg.LinAlgError:
        raise InputError(f"The {what} system is singular: some feature direction has no sample{hint}.") from None
    if not np.all(np.isfinite(theta)) or (epsilon == 0 and np.linalg.matrix_rank(M) < M.shape[0]):
        raise InputError(f"The {what} system is singular: some feature direction has no sample{hint}.")
    return theta


def lstd(phi: np.ndarray, data: Transitions, epsilon: float = EPSILON) -> np.ndarray:
    """``theta`` of eq. 2.24 for state features ``phi`` (``S x d``): ``V = phi @ theta``."""
    if epsilon < 0:
        raise InputError(f"epsilon must be at least 0, got {epsilon}.")
    phi = np.asarray(phi, dtype=float)
    X = phi[data.s]
    M = X.T @ (X - data.discount[:, None] * phi[data.s_next]) + epsilon * np.eye(phi.shape[1])
    return _solve(M, X.T @ data.r, epsilon, "LSTD")


@dataclass(frozen=True, eq=False)
class SampleTable:
    """The distinct ``(s, a, s', discount)`` rows of a sample set: ``count`` times each,
    rewards summed in ``reward``; ``sa = s * A + a``."""

    sa: np.ndarray
    s_next: np.ndarray
    discount: np.ndarray
    count: np.ndarray
    reward: np.ndarray
    n_actions: int

    @classmethod
    def of(cls, data: Transitions, n_actions: int) -> "SampleTable":
        if len(data) == 0:
            raise InputError("The sample set is empty: collect at least one transition.")
        rows = np.stack([data.s * n_actions + data.a, data.s_next, data.discount], axis=1)
        unique, inverse, count = np.unique(rows, axis=0, return_inverse=True, return_counts=True)
        reward = np.bincount(inverse.ravel(), weights=data.r, minlength=unique.shape[0])
        return cls(unique[:, 0].astype(np.int64), unique[:, 1].astype(np.int64), unique[:, 2],
                   count.astype(float), reward, n_actions)


def as_policy_matrix(policy: np.ndarray, n_states: int, n_actions: int) -> np.ndarray:
    """``S x A`` action probabilities from a vector of actions (deterministic) or a matrix."""
    policy = np.asarray(policy)
    if policy.ndim == 1:
        out = np.zeros((n_states, n_actions))
        out[np.arange(n_states), policy.astype(int)] = 1.0
        return out
    return np.asarray(policy, dtype=float)


def lstdq(phi_sa: np.ndarray, samples: SampleTable, policy: np.ndarray, epsilon: float = EPSILON) -> np.ndarray:
    """``theta`` of LSTDQ for ``policy`` (actions or ``S x A`` probabilities; module docstring)."""
    if epsilon < 0:
        raise InputError(f"epsilon must be at least 0, got {epsilon}.")
    A = samples.n_actions
    S = phi_sa.shape[0] // A
    pi = as_policy_matrix(policy, S, A)
    next_phi = np.einsum("sa,sak->sk", pi, phi_sa.reshape(S, A, -1))          # sum_a' pi(a'|s') phi(s', a')
    X = phi_sa[samples.sa]
    Y = X - samples.discount[:, None] * next_phi[samples.s_next]
    with blas_threads(phi_sa.shape[1]):
        M = (X * samples.count[:, None]).T @ Y + epsilon * np.eye(phi_sa.shape[1])
        return _solve(M, X.T @ samples.reward, epsilon, "LSTDQ")


def q_values(phi_sa: np.ndarray, theta: np.ndarray, n_actions: int) -> np.ndarray:
    """``Q[s, a] = phi(s, a) . theta`` as an ``S x A`` array."""
    return (phi_sa @ theta).reshape(-1, n_actions)


def greedy_actions(q: np.ndarray) -> np.ndarray:
    """``argmax_a Q[s, a]`` per state, ties to the lowest action."""
    return np.argmax(q, axis=1)


#: How LSPI ended: the policy (or the weights) stopped changing, a cycle of policies, the cap.
ENDINGS = ("converged", "cycle", "cap")
#: LSPI's first policy: the uniform random policy, or the greedy policy of zero weights (action 0 everywhere).
STARTS = ("uniform", "zero")


@dataclass(frozen=True, eq=False)
class LSPIResult:
    """``theta``, its greedy ``policy`` (one action per state) and ``q`` (``S x A``);
    ``iterations`` LSPI iterations, ``ending`` one of :data:`ENDINGS` (``cycle_length`` the
    number of distinct policies of the cycle, 0 without one), and ``changes[k]`` the number
    of states whose greedy action changed at iteration ``k + 1``."""

    theta: np.ndarray
    policy: np.ndarray
    q: np.ndarray
    iterations: int
    ending: str
    cycle_length: int
    changes: tuple[int, ...]

    @property
    def converged(self) -> bool:
        return self.ending == "converged"


def initial_policy_of(start: str, n_states: int, n_actions: int) -> np.ndarray:
    """LSPI's ``pi_0`` for a :data:`STARTS` reading: ``S x A`` uniform, or the actions of ``w = 0``."""
    if start not in STARTS:
        raise InputError(f"The LSPI start must be one of {', '.join(STARTS)}; got {start!r}.")
    if start == "uniform":
        return np.full((n_states, n_actions), 1.0 / n_actions)
    return greedy_actions(np.zeros((n_states, n_actions)))


def lspi(phi_sa: np.ndarray, data: Transitions, n_actions: int, epsilon: float = EPSILON, tol: float = TOL,
         max_iterations: int = MAX_ITERATIONS, initial_policy: np.ndarray | None = None,
         progress=None) -> LSPIResult:
    """LSPI on the samples ``data`` with state-action features ``phi_sa`` (module docstring).

    ``initial_policy`` (actions, or ``S x A`` probabilities) defaults to the uniform random
    policy; ``progress(k, max_iterations)`` is called after each iteration.

    **Cycles.** ``theta_(k+1) = LSTDQ(pi_k)`` depends on ``pi_k`` alone, so once a greedy
    policy repeats (``pi_k = pi_j``, ``j < k - 1``; ``j = 0`` for a deterministic
    ``pi_0``) the iterates repeat with period ``c = k - j`` for ever: the weights never settle
    and only the cap stops it.  The cycle is reported (``ending = "cycle"``, ``cycle_length =
    c``) and the remaining iterations up to the cap are replayed from the stored ones
    (``theta_m = theta_(m - c)``, no LSTDQ solve), so the result is exactly the one the cap
    gives, cheaper: no phase of the cycle is better than another without a model.
    """
    phi_sa = np.asarray(phi_sa, dtype=float)
    if phi_sa.shape[0] % n_actions:
        raise InputError(f"State-action features need S * A rows; got {phi_sa.shape[0]} for {n_actions} actions.")
    if max_iterations < 1:
        raise InputError(f"max_iterations must be at least 1, got {max_iterations}.")
    samples = SampleTable.of(data, n_actions)
    S = phi_sa.shape[0] // n_actions
    policy = np.full((S, n_actions), 1.0 / n_actions) if initial_policy is None else np.asarray(initial_policy)
    seen = {policy.astype(np.int64).tobytes(): 0} if policy.ndim == 1 else {}   # greedy policy -> iteration
    theta = lstdq(phi_sa, samples, policy, epsilon)
    actions = greedy_actions(q_values(phi_sa, theta, n_actions))
    thetas, policies = [theta], [actions]                 # iterates 1, 2, ...: index k - 1
    changes: list[int] = []
    ending, cycle = "cap", 0
    iterations = 1
    if progress is not None:
        progress(iterations, max_iterations)
    while iterations < max_iterations:
        key = actions.astype(np.int64).tobytes()
        if not cycle and key in seen:
            cycle = iterations - seen[key]
        seen.setdefault(key, iterations)
        if cycle:                                         # replay: theta_(k+1) = theta_(k+1-c)
            new_theta, new_actions = thetas[iterations - cycle], policies[iterations - cycle]
        else:
            new_theta = lstdq(phi_sa, samples, actions, epsilon)
            new_actions = greedy_actions(q_values(phi_sa, new_theta, n_actions))
        iterations += 1
        thetas.append(new_theta)
        policies.append(new_actions)
        changes.append(int(np.count_nonzero(new_actions != actions)))
        distance = float(np.linalg.norm(new_theta - theta))
        theta, same = new_theta, np.array_equal(new_actions, actions)
        actions = new_actions
        if progress is not None:
            progress(iterations, max_iterations)
        if same or distance < tol:
            ending = "converged"
            break
    if ending != "converged" and not cycle:              # a repeat at the cap itself
        cycle = iterations - seen.get(actions.astype(np.int64).tobytes(), iterations)
    if ending != "converged" and cycle:
        ending = "cycle"
    return LSPIResult(theta, actions, q_values(phi_sa, theta, n_actions), iterations, ending,
                      cycle if ending == "cycle" else 0, tuple(changes))
