"""Q(lambda) (Alg. 3) and QET(lambda) (Alg. 4) on small mazes."""

import numpy as np

from rlcore.credit import ControlConfig, run_control
from rlcore.environments import load_env
from rlcore.solvers import optimal_values, policy_evaluation


def test_qet_with_eta_one_is_q_lambda_and_runs_are_independent_of_their_batch():
    mdp = load_env("two-room-small")
    q = ControlConfig(lam=0.9, eta=1.0, alpha=0.2)
    alone = run_control(mdp, [q], [3, 4], 30, max_steps=100)
    mixed = run_control(mdp, [q, ControlConfig(lam=0.9, eta=0.0, alpha=0.2)], [3, 4], 30, max_steps=100)
    np.testing.assert_array_equal(mixed.lengths[:2], alone.lengths)
    np.testing.assert_allclose(mixed.q[:2], alone.q, atol=1e-12)
    assert not np.array_equal(mixed.lengths[2:], alone.lengths)
    again = run_control(mdp, [q], [3, 4], 30, max_steps=100)
    np.testing.assert_array_equal(again.lengths, alone.lengths)


def test_q_lambda_and_qet_lambda_find_a_near_optimal_greedy_policy():
    mdp = load_env("two-room-small")
    configs = [ControlConfig(lam=0.9, eta=1.0, alpha=0.3), ControlConfig(lam=0.9, eta=0.0, alpha=0.3)]
    res = run_control(mdp, configs, [0, 1], 150, max_steps=200)
    v_star = optimal_values(mdp)
    live = ~mdp.terminal
    random_ratio = np.mean(policy_evaluation(mdp, mdp.uniform_policy())[live] / v_star[live])
    assert random_ratio < 0.3
    for q in res.q:
        greedy = np.eye(mdp.n_actions)[np.argmax(q, axis=1)]
        v = policy_evaluation(mdp, greedy)
        assert np.mean(v[live] / v_star[live]) > 0.7
    # Learning happened: late episodes are much shorter than the first ones.
    assert np.all(res.lengths[:, -30:].mean(axis=1) < res.lengths[:, :10].mean(axis=1) / 2)
