"""Exact solvers against MDPs solved on paper, and against each other."""

import numpy as np
import pytest

import rlcore
from rlcore import from_dense


def two_state_mdp(gamma=0.5):
    """State 0 --(a0: stay, r=1)--> 0; a1: go to terminal 1 with r=10.

    By hand: V*(0) = max(1 / (1 - gamma), 10) and, under the uniform policy,
    V(0) = 0.5 (1 + gamma V(0)) + 0.5 * 10  =>  V(0) = 5.5 / (1 - gamma / 2).
    """
    P = np.zeros((2, 2, 2))
    P[0, 0, 0] = 1.0
    P[1, 0, 1] = 1.0
    P[:, 1, 1] = 1.0
    R = np.zeros((2, 2, 2))
    R[0, 0, 0] = 1.0
    R[1, 0, 1] = 10.0
    return from_dense(P, R, terminal=[False, True], gamma=gamma)


@pytest.mark.parametrize("gamma", [0.5, 0.95])
def test_two_state_by_hand(gamma):
    mdp = two_state_mdp(gamma)
    v_random = rlcore.random_policy_values(mdp)
    assert v_random[0] == pytest.approx(5.5 / (1 - gamma / 2))
    assert v_random[1] == 0.0
    v_star = rlcore.optimal_values(mdp)
    assert v_star[0] == pytest.approx(max(1 / (1 - gamma), 10.0))
    assert rlcore.value_iteration(mdp)[0] == pytest.approx(v_star[0], abs=1e-8)


def three_state_chain():
    """0 -> 1 -> 2 (terminal), single action, rewards 1 then 2, gamma 0.9:
    V(1) = 2, V(0) = 1 + 0.9 * 2 = 2.8."""
    P = np.zeros((1, 3, 3))
    P[0, 0, 1] = P[0, 1, 2] = P[0, 2, 2] = 1.0
    R = np.zeros((1, 3, 3))
    R[0, 0, 1], R[0, 1, 2] = 1.0, 2.0
    return from_dense(P, R, terminal=[False, False, True], gamma=0.9)


def test_three_state_chain_by_hand():
    mdp = three_state_chain()
    np.testing.assert_allclose(rlcore.policy_evaluation(mdp, mdp.uniform_policy()), [2.8, 2.0, 0.0])


@pytest.mark.parametrize("name", ["two-room-small", "obstacle-room", "tree", "open-world", "multichain"])
def test_exact_and_iterative_evaluation_agree(name):
    mdp = rlcore.load_env(name)
    pi = mdp.uniform_policy()
    np.testing.assert_allclose(rlcore.policy_evaluation(mdp, pi),
                               rlcore.iterative_policy_evaluation(mdp, pi), atol=1e-7)


@pytest.mark.parametrize("name", ["two-room-small", "four-room", "obstacle-room"])
def test_policy_and_value_iteration_agree_and_satisfy_bellman_optimality(name):
    mdp = rlcore.load_env(name)
    v_pi, pi = rlcore.policy_iteration(mdp)
    v_vi = rlcore.value_iteration(mdp)
    np.testing.assert_allclose(v_pi, v_vi, atol=1e-6)
    np.testing.assert_allclose(rlcore.q_from_v(mdp, v_pi).max(axis=1), v_pi, atol=1e-8)
    # The optimal policy is at least as good as the random one everywhere.
    assert np.all(v_pi >= rlcore.random_policy_values(mdp) - 1e-9)


def test_successor_representation_gives_values():
    mdp = rlcore.load_env("two-room-small")
    psi = rlcore.successor_representation(mdp)
    pi = mdp.uniform_policy()
    np.testing.assert_allclose(psi @ mdp.policy_reward(pi), rlcore.policy_evaluation(mdp, pi), atol=1e-8)
    # Psi counts discounted visits: at least one visit to the state itself (non-terminal).
    assert np.all(np.diag(psi)[~mdp.terminal] >= 1.0)


def test_known_values_of_special_environments():
    # Open world, gamma 1: every path ends in the bottom-right, expected reward 0.2.
    ow = rlcore.load_env("open-world")
    v = rlcore.random_policy_values(ow)
    np.testing.assert_allclose(v[~ow.terminal], 0.2)
    # Multi-chain: n + 1 rewards of +1 then one of expectation 0.8, gamma 1.
    mc = rlcore.multichain_mdp(m=3, n=5)
    v = rlcore.random_policy_values(mc)
    assert v[0] == pytest.approx(5 + 1 + 0.8)
    assert v[mc.n_states - 2] == pytest.approx(0.8)


def test_bad_gamma_is_an_input_error():
    with pytest.raises(rlcore.InputError):
        two_state_mdp(gamma=1.5)
    with pytest.raises(rlcore.InputError):
        rlcore.load_env("two-room", gamma=0.0)


def test_policy_iteration_stops_on_a_large_maze_with_near_ties(monkeypatch):
    # Far from the three-room's goal the actions' values differ by less than round-off;
    # switching among such near-ties kept policy iteration going for all its 1,000 sweeps.
    from rlcore import solvers

    mdp = rlcore.load_env("three-room")
    calls = []
    evaluate = solvers.policy_evaluation
    monkeypatch.setattr(solvers, "policy_evaluation", lambda m, p: calls.append(1) or evaluate(m, p))
    V, pi = solvers.policy_iteration(mdp)
    assert len(calls) < 100
    np.testing.assert_allclose(V, solvers.value_iteration(mdp), atol=1e-8)
    Q = solvers.q_from_v(mdp, V)
    chosen = Q[np.arange(mdp.n_states), pi.argmax(axis=1)]
    assert np.all(chosen >= Q.max(axis=1) - 1e-8)          # greedy with respect to its own values
