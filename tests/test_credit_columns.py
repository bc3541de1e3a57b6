"""ET's support step on the non-zero columns of z(S_t) only gives the full-row numbers bit for bit."""

import numpy as np
import pytest

from rlcore.credit import TraceLearner, constant, et, per_episode, per_visit, run_prediction, sample_streams
from rlcore.credit import learners
from rlcore.credit.engine import run_on_streams, seed_generators
from rlcore.environments import multichain_mdp, open_world_mdp

CONFIGS = [et(0.9, per_visit(0.8)), et(0.5, per_visit(0.3), trace="replacing"), et(0.7, constant(0.3), beta=constant(1.5)),
           et(0.9, per_episode())]


def _both(mdp, configs, **kwargs):
    fast = run_prediction(mdp, configs, [0, 1, 2], **kwargs)
    full = run_prediction(mdp, configs, [0, 1, 2], path="support", **kwargs)     # never restrict to columns
    return fast, full


@pytest.mark.parametrize("step_size", ["per-step", "per-weight"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_column_restricted_et_equals_full_rows_on_the_multichain(step_size, dtype):
    configs = [et(c.lam, c.alpha, beta=c.beta, trace=c.trace, step_size=step_size) for c in CONFIGS]
    mdp = multichain_mdp(64, 4)                                     # 259 states: the column path runs
    assert mdp.n_states >= learners.COLUMN_MIN_DIM
    fast, full = _both(mdp, configs, n_episodes=60, dtype=dtype, record_curves=True)
    np.testing.assert_array_equal(fast.values, full.values)
    assert np.array_equal(np.signbit(fast.values), np.signbit(full.values))
    np.testing.assert_array_equal(fast.curves, full.curves)
    assert np.abs(fast.values).max() > 0.1


def test_column_restricted_et_equals_full_rows_on_long_open_world_episodes():
    mdp = open_world_mdp(size=15)                                    # episodes outgrow the support
    assert mdp.n_states >= learners.COLUMN_MIN_DIM
    fast, full = _both(mdp, CONFIGS, n_episodes=8, max_steps=150)
    np.testing.assert_array_equal(fast.values, full.values)
    assert np.abs(fast.values).max() > 0.01


def test_trace_after_a_column_step_is_z_of_the_state():
    """y_t = z(S_t) (eta = 0) is read back from Theta, equal to the full-row learner's y_t."""
    mdp = multichain_mdp(64, 4)
    streams = sample_streams(mdp, 5, seed_generators([3]))
    a = TraceLearner([et(0.9, per_visit(0.5))], mdp.n_states, batched=True)     # one run, the batch's column step
    b = TraceLearner([et(0.9, per_visit(0.5))], mdp.n_states, path="support")      # the full-row path
    for t in range(streams.n_steps):
        cols = [np.array([getattr(streams, k)[0, t]]) for k in ("s", "r", "discount", "s_next")]
        for lrn in (a, b):
            if streams.first[0, t]:
                lrn.begin_episode()
            lrn.step(*cols)
        np.testing.assert_array_equal(a.trace(), b.trace())
        np.testing.assert_array_equal(a.trace()[0], a.expected_trace(int(cols[0][0]))[0])
    np.testing.assert_array_equal(a.w, b.w)
    np.testing.assert_array_equal(a.theta, b.theta)


def test_chain_states_take_the_per_run_support_columns(monkeypatch):
    """On the multi-chain every column ever seen in z(S_t) of a chain state is in the run's episode
    support, so those steps touch each run's own chain only (and still equal the full rows, above)."""
    calls = {"support": 0, "union": 0}
    for name, key in (("_support_column_step", "support"), ("_column_step", "union")):
        original = getattr(learners.TraceLearner, name)

        def counted(self, *args, _original=original, _key=key):
            calls[_key] += 1
            return _original(self, *args)
        monkeypatch.setattr(learners.TraceLearner, name, counted)
    mdp = multichain_mdp(64, 4)
    n_episodes = 30
    run_prediction(mdp, CONFIGS[:2], [0, 1, 2], n_episodes)     # two batches (accumulating, replacing)
    # Per episode: start, 4 chain states (own support), then the bottleneck (the chains of every seed).
    assert calls["support"] == 2 * 5 * n_episodes
    assert calls["union"] <= 2 * n_episodes


def test_column_restricted_et_equals_full_rows_when_episodes_revisit_states():
    """A revisit repeats a state in the episode support: the per-run support columns hold every
    column seen in z(S_t) only when S_t has as many columns seen as the support has distinct states
    (counting the repeats took steps without the columns of earlier episodes).  One run per batch:
    with several, every run must meet the condition at once, which hides the case."""
    from test_credit_reference import random_mdp
    for seed in (0, 1):
        mdp = random_mdp(np.random.default_rng(seed), 120)              # cyclic: episodes revisit states
        assert mdp.n_states >= learners.COLUMN_MIN_DIM
        streams = sample_streams(mdp, 12, seed_generators([seed + 1]), max_steps=60)
        for config in CONFIGS + [et(0.7, per_episode(), beta=per_visit(1.0))]:
            fast, rows = (TraceLearner([config], mdp.n_states, path=path, batched=True) for path in ("fast", "support"))
            for lrn in (fast, rows):
                run_on_streams(lrn, streams, np.zeros(1, int))
            np.testing.assert_array_equal(fast.values(), rows.values())
            assert np.abs(fast.values()).max() > 0.1


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_column_restricted_et_stepped_directly_equals_full_rows_bit_for_bit(dtype):
    """Stepped outside the engine (float64 rewards and step sizes into a float32 learner, as the
    credit page does), on revisiting episodes: the per-run column step rounds its update to the
    learner's type before adding it, as the full rows do."""
    from test_credit_reference import random_mdp
    mdp = random_mdp(np.random.default_rng(1), 120)
    streams = sample_streams(mdp, 12, seed_generators([2]), max_steps=60)
    config = et(0.7, per_episode(), beta=per_visit(1.0))
    a = TraceLearner([config], mdp.n_states, dtype=dtype, batched=True)        # one run, the batch's column step
    b = TraceLearner([config], mdp.n_states, dtype=dtype, path="support")
    for t in range(streams.n_steps):
        if not streams.active[0, t]:
            break
        cols = [np.array([getattr(streams, k)[0, t]]) for k in ("s", "r", "discount", "s_next")]
        for lrn in (a, b):
            if streams.first[0, t]:
                lrn.begin_episode()
            lrn.step(*cols)
        np.testing.assert_array_equal(a.w, b.w)
    np.testing.assert_array_equal(a.theta, b.theta)
    assert np.abs(a.w).max() > 0.1
