"""Evaluating a learned policy: steps to the goal (§4.3.1 step 4) and cumulative reward (§5.4).

**Sampled, as the thesis does** (§4.3.1 step 4): one greedy rollout from every
accessible (non-terminal) state, at most ``horizon = 100`` steps, stopped when it enters
the goal (a terminal state); the figure is the average number of steps, a rollout that
never arrives counting ``horizon``.

**Exact**: the expectation of that figure under the known model.  With ``T`` the
number of steps a rollout from ``s`` takes to enter a terminal state,
``E[min(T, H)] = sum_(t < H) P(T > t)``, and ``h_k(s) = E[min(T, k)]`` satisfies

    h_0 = 0,    h_(k+1)(s) = 1 + sum_s' P_pi(s, s') (1 - terminal(s')) h_k(s'),

``H`` sparse products with ``M_pi = P_pi diag(1 - terminal)``.  A policy that loops
forever (never reaches the goal from ``s``) gets exactly ``h_H(s) = H``: bounded work, no
special case.  Averaged uniformly over the non-terminal states, it is the sampled
figure's mean, so a curve over ``d`` needs no sampling noise.

**Cumulative reward** (§5.4, Fig 5.6-5.8): the undiscounted sum of rewards of a
rollout of at most ``horizon`` steps from the start distribution (the agent "starts at
a random location"), sampled, and exactly
``g_(k+1)(s) = r_pi(s) + sum_s' M_pi(s, s') g_k(s')`` averaged over the start distribution.

Policies are one action per state (deterministic, as LSPI's greedy policies) or an
``S x A`` matrix of probabilities.  ``optimal_actions`` is the greedy policy of ``V*``
(the MDP's discounted optimum, :mod:`rlcore.solvers`), whose exact steps stand beside
the learned policy's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from ..sampling import TransitionTable, _cumulative, _draw, sample_actions
from ..solvers import greedy_policy, optimal_values
from .lstd import as_policy_matrix

#: §4.3.1: "episodes of a maximum of 100 steps".
HORIZON = 100
#: Largest horizon accepted (bounded work).
MAX_HORIZON = 100_000


def check_horizon(horizon: int) -> int:
    if isinstance(horizon, bool) or int(horizon) != horizon or not 1 <= horizon <= MAX_HORIZON:
        raise InputError(f"The horizon must be a whole number from 1 to {MAX_HORIZON}, got {horizon}.")
    return int(horizon)


def _check_goal(mdp: FiniteMDP) -> None:
    if not mdp.terminal.any():
        raise InputError("The environment has no goal (no terminal state): steps to the goal are undefined.")
    if mdp.terminal.all():
        raise InputError("Every state of the environment is a goal: there is no start state.")


def accessible_states(mdp: FiniteMDP) -> np.ndarray:
    """The non-terminal states: where §4.3.1's evaluation rollouts start."""
    return np.flatnonzero(~mdp.terminal)


def optimal_actions(mdp: FiniteMDP) -> np.ndarray:
    """The greedy policy of ``V*``, one action per state (ties to the lowest action)."""
    return np.argmax(greedy_policy(mdp, optimal_values(mdp)), axis=1)


def expected_steps(mdp: FiniteMDP, policy: np.ndarray, horizon: int = HORIZON) -> np.ndarray:
    """``E[min(T, horizon)]`` from every state (0 at terminal states; module docstring)."""
    _check_goal(mdp)
    horizon = check_horizon(horizon)
    M = mdp.continuing_matrix(as_policy_matrix(policy, mdp.n_states, mdp.n_actions))
    h = np.zeros(mdp.n_states)
    for _ in range(horizon):
        h = 1.0 + M @ h
    h[mdp.terminal] = 0.0
    return h


def expected_return(mdp: FiniteMDP, policy: np.ndarray, horizon: int = HORIZON) -> np.ndarray:
    """``E[sum of rewards over at most horizon steps]`` from every state (module docstring)."""
    horizon = check_horizon(horizon)
    pi = as_policy_matrix(policy, mdp.n_states, mdp.n_actions)
    M, r = mdp.continuing_matrix(pi), mdp.policy_reward(pi)
    g = np.zeros(mdp.n_states)
    for _ in range(horizon):
        g = r + M @ g
    g[mdp.terminal] = 0.0
    return g


def _rollouts(mdp: FiniteMDP, policy: np.ndarray, starts: np.ndarray, horizon: int,
              rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(steps, total reward, arrived)`` of rollouts from ``starts``, cut at ``horizon`` steps."""
    table = TransitionTable.of(mdp)
    policy_cum = _cumulative(as_policy_matrix(policy, mdp.n_states, mdp.n_actions))
    state = np.asarray(starts, dtype=np.int64).copy()
    alive = ~mdp.terminal[state]
    steps = np.zeros(state.shape[0], dtype=np.int64)
    total = np.zeros(state.shape[0])
    for _ in range(horizon):
        if not alive.any():
            break
        u = rng.random((state.shape[0], 3))
        a = sample_actions(policy_cum, state, u[:, 0])
        s_next, r, _ = table.step(state, a, u[:, 1], u[:, 2])
        steps += alive
        total += np.where(alive, r, 0.0)
        state = np.where(alive, s_next, state)
        alive &= ~mdp.terminal[s_next]
    return steps, total, ~alive


def rollout_steps(mdp: FiniteMDP, policy: np.ndarray, rng: np.random.Generator, horizon: int = HORIZON,
                  starts: np.ndarray | None = None) -> np.ndarray:
    """Steps to the goal of one rollout from each start (default: every accessible state),
    ``horizon`` for a rollout that does not arrive (§4.3.1 step 4)."""
    _check_goal(mdp)
    horizon = check_horizon(horizon)
    starts = accessible_states(mdp) if starts is None else starts
    return _rollouts(mdp, policy, starts, horizon, rng)[0]


def rollout_returns(mdp: FiniteMDP, policy: np.ndarray, rng: np.random.Generator, n_episodes: int,
                    horizon: int = HORIZON) -> np.ndarray:
    """Undiscounted cumulative reward of ``n_episodes`` rollouts from the start distribution (§5.4)."""
    horizon = check_horizon(horizon)
    if int(n_episodes) != n_episodes or n_episodes < 1:
        raise InputError(f"n_episodes must be a whole number of at least 1, got {n_episodes}.")
    starts = _draw(_cumulative(mdp.start_distribution()), int(n_episodes), rng)
    return _rollouts(mdp, policy, starts, horizon, rng)[1]


@dataclass(frozen=True)
class StepsReport:
    """§4.3.1's figure for a policy: ``avg_steps`` (sampled rollouts, one per accessible
    state), ``exact_avg_steps`` (its expectation), ``optimal_avg_steps`` (the optimal
    policy's expectation) and ``success`` (fraction of the sampled rollouts that arrived)."""

    avg_steps: float
    exact_avg_steps: float
    optimal_avg_steps: float
    success: float
    horizon: int


def steps_to_goal(mdp: FiniteMDP, policy: np.ndarray, rng: np.random.Generator,
                  horizon: int = HORIZON, optimal_policy: np.ndarray | None = None) -> StepsReport:
    """The :class:`StepsReport` of ``policy`` on ``mdp``; ``optimal_policy`` (default
    :func:`optimal_actions`, which solves the MDP) is the one it is compared with."""
    _check_goal(mdp)
    horizon = check_horizon(horizon)
    starts = accessible_states(mdp)
    steps, _, arrived = _rollouts(mdp, policy, starts, horizon, rng)
    exact = expected_steps(mdp, policy, horizon)[starts].mean()
    optimal_policy = optimal_actions(mdp) if optimal_policy is None else optimal_policy
    optimal = expected_steps(mdp, optimal_policy, horizon)[starts].mean()
    return StepsReport(float(steps.mean()), float(exact), float(optimal), float(arrived.mean()), horizon)


def average_return(mdp: FiniteMDP, policy: np.ndarray, horizon: int = HORIZON) -> float:
    """The exact expected cumulative reward from the start distribution (§5.4's figure, no noise)."""
    return float(mdp.start_distribution() @ expected_return(mdp, policy, horizon))
