"""The two readings of a visit-count step size in Chapter 6 (``step_size``): per step, per weight."""

import numpy as np
import pytest

from rlcore.credit import TraceLearner, constant, et, per_episode, per_visit, run_prediction, sparse_from_dense, td
from rlcore.credit import ControlConfig, run_control
from rlcore.environments import load_env, multichain_mdp
from rlcore.errors import InputError

from test_credit_learners import _replay, _stream


@pytest.mark.parametrize("make", [td, et])
def test_lambda_zero_one_hot_trace_makes_the_readings_coincide_update_for_update(make):
    """lambda = 0: the trace is x_t = one-hot(S_t), and the only weight updated has n_t(S_t) visits."""
    mdp = multichain_mdp(4, 3)
    streams = _stream(mdp, 80, seed=3)
    a = TraceLearner([make(0.0, per_visit(0.8))], mdp.n_states)
    b = TraceLearner([make(0.0, per_visit(0.8), step_size="per-weight")], mdp.n_states)
    _replay([a, b], streams, lambda t: np.testing.assert_allclose(b.w, a.w, rtol=0, atol=1e-14))
    assert np.abs(a.w).max() > 0.1
    # lambda > 0: they part ways (the readings are different algorithms).
    c = TraceLearner([make(0.9, per_visit(0.8))], mdp.n_states)
    d = TraceLearner([make(0.9, per_visit(0.8), step_size="per-weight")], mdp.n_states)
    _replay([c, d], streams)
    assert np.abs(c.w - d.w).max() > 1e-2


def _two_episodes(learner):
    """Episode 1: 0 -> 0 -> 1 -> end (+1); episode 2: 0 -> 1 -> end (+2); gamma 1, state 2 terminal."""
    for episode in ([(0, 0.0, 1.0, 0), (0, 0.0, 1.0, 1), (1, 1.0, 0.0, 2)], [(0, 0.0, 1.0, 1), (1, 2.0, 0.0, 2)]):
        learner.begin_episode()
        for s, r, g, s2 in episode:
            learner.step(np.array([s]), np.array([r]), np.array([g]), np.array([s2]))
    return learner.w[0]


def test_per_weight_tabular_td_lambda_against_hand_computed_weights():
    """TD(0.5), alpha = n^-1.  Per weight (worked by hand): episode 1 ends with
    w0 = 0.75 * 1/2 (w0's trace 0.75, n(0) = 2), w1 = 1; episode 2: delta = w1 - w0 = 0.625,
    w0 += 0.625 / 3; then delta = 1, w0 += 0.5 / 3, w1 += 1/2: w = (0.75, 1.5, 0).
    Per step the last step's alpha_t = n(S_t)^-1 multiplies the whole trace: (13/12, 1.5, 0)."""
    per_weight = _two_episodes(TraceLearner([td(0.5, per_visit(1.0), step_size="per-weight")], 3))
    np.testing.assert_allclose(per_weight, [0.75, 1.5, 0.0], rtol=0, atol=1e-12)
    per_step = _two_episodes(TraceLearner([td(0.5, per_visit(1.0))], 3))
    np.testing.assert_allclose(per_step, [13 / 12, 1.5, 0.0], rtol=0, atol=1e-12)


@pytest.mark.parametrize("schedule", [constant(0.1), per_episode()])
def test_readings_coincide_when_the_schedule_does_not_count_visits(schedule):
    mdp = multichain_mdp(4, 3)
    configs = [td(0.9, schedule), et(0.9, schedule)]
    a = run_prediction(mdp, configs, [0, 1], 40)
    b = run_prediction(mdp, [td(0.9, schedule, step_size="per-weight"), et(0.9, schedule, step_size="per-weight")],
                       [0, 1], 40)
    np.testing.assert_allclose(a.values, b.values, rtol=0, atol=1e-12)


def test_engine_support_and_dense_paths_and_learner_replay_agree_per_weight():
    mdp = multichain_mdp(20, 3)
    configs = [td(0.9, per_visit(0.8), step_size="per-weight"), et(0.9, per_visit(0.8), step_size="per-weight"),
               et(0.8, per_visit(0.5), eta=0.5, step_size="per-weight")]
    fast = run_prediction(mdp, configs, [0, 1], 30)
    dense = run_prediction(mdp, configs, [0, 1], 30, path="dense")
    np.testing.assert_allclose(fast.values, dense.values, rtol=0, atol=1e-9)
    # The engine (precomputed per-step alphas) against the learner counting for itself.
    streams = _stream(mdp, 30, seed=fast.seeds[0])
    lone = [TraceLearner([c], mdp.n_states) for c in configs]
    _replay(lone, streams)
    for i, lrn in enumerate(lone):
        np.testing.assert_allclose(lrn.values()[0], fast.by_config(fast.values)[i, 0], atol=1e-9)


def test_per_weight_linear_counts_feature_activations():
    """Linear features: n_t(i) counts the steps at which feature i was active (a bias: every step)."""
    X = np.array([[1.0, 1.0, 0.0], [1.0, 0.0, 2.0], [0.0, 0.0, 0.0]])
    learner = TraceLearner([td(0.0, per_visit(1.0), step_size="per-weight")], 3, sparse_from_dense(X))
    for s in (0, 1, 1):
        learner.begin_episode()
        learner.step(np.array([s]), np.array([1.0]), np.array([0.0]), np.array([2]))
    np.testing.assert_array_equal(learner.weight_visits[0], [3, 1, 2])
    np.testing.assert_allclose(learner.weight_alpha[0], [1 / 3, 1.0, 1 / 2])


def test_bad_step_size_reading_is_an_input_error():
    with pytest.raises(InputError, match="step-size reading"):
        td(0.5, per_visit(1.0), step_size="per-state")
    with pytest.raises(InputError, match="step-size reading"):
        ControlConfig(step_size="sometimes")


def test_control_readings_coincide_for_constant_steps_and_differ_for_decaying_ones():
    mdp = load_env("two-room-small", gamma=0.95)
    base = [ControlConfig(0.9, eta, 0.3, 0.1, 0.1) for eta in (1.0, 0.0)]
    weight = [ControlConfig(0.9, eta, 0.3, 0.1, 0.1, step_size="per-weight") for eta in (1.0, 0.0)]
    a, b = run_control(mdp, base, [0], 10), run_control(mdp, weight, [0], 10)
    np.testing.assert_array_equal(a.q, b.q)
    decay = lambda ss: [ControlConfig(0.9, eta, 1.0, 0.1, 0.1, alpha_exponent=0.8, step_size=ss) for eta in (1.0, 0.0)]
    c, d = run_control(mdp, decay("per-step"), [0], 10), run_control(mdp, decay("per-weight"), [0], 10)
    assert np.abs(c.q - d.q).max() > 1e-3
