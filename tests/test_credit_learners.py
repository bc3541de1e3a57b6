"""Theory as tests for the prediction learners of Chapter 6 (TD(lambda), ET(lambda, eta))."""

import numpy as np
import pytest

from rlcore.credit import (
    TraceLearner, constant, et, expected_traces, per_episode, per_visit, reference, run_prediction,
    sample_streams, sparse_from_dense, td,
)
from rlcore.credit.engine import seed_generators, visit_counts
from rlcore.environments import multichain_mdp, open_world_mdp
from rlcore.sampling import episodes


def _stream(mdp, n_episodes, seed):
    return sample_streams(mdp, n_episodes, seed_generators([seed]))


def _replay(learners, streams, after_step=None):
    """Step every learner through stream 0 (each learner a batch of one run)."""
    for t in range(streams.n_steps):
        if not streams.active[0, t]:
            break
        tr = tuple(np.array([a[0, t]]) for a in (streams.s, streams.r, streams.discount, streams.s_next))
        for lrn in learners:
            if streams.first[0, t]:
                lrn.begin_episode()
            lrn.step(*tr)
        if after_step is not None:
            after_step(t)


@pytest.mark.parametrize("trace", ["accumulating", "replacing"])
def test_et_with_eta_one_is_td_lambda_update_for_update(trace):
    mdp = multichain_mdp(3, 3)
    streams = _stream(mdp, 60, seed=4)
    alpha = per_visit(0.8)
    tdl = TraceLearner([td(0.9, alpha, trace=trace)], mdp.n_states)
    et1 = TraceLearner([et(0.9, alpha, eta=1.0, trace=trace)], mdp.n_states)
    et_half = TraceLearner([et(0.9, alpha, eta=0.5, trace=trace)], mdp.n_states)
    gaps = []

    def check(t):
        np.testing.assert_array_equal(et1.w, tdl.w)
        gaps.append(np.abs(et_half.w - tdl.w).max())

    _replay([tdl, et1, et_half], streams, check)
    assert max(gaps) > 1e-3          # eta < 1 is a different algorithm on branching paths


def test_single_deterministic_path_makes_et_equal_td():
    """m = 1: every state is reached by one path, so z(s) = e_t from the first visit on."""
    mdp = multichain_mdp(1, 5)
    streams = _stream(mdp, 80, seed=1)
    alpha = per_visit(0.9)
    a = TraceLearner([td(0.8, alpha)], mdp.n_states)
    b = TraceLearner([et(0.8, alpha)], mdp.n_states)
    _replay([a, b], streams, lambda t: np.testing.assert_allclose(b.w, a.w, rtol=0, atol=1e-12))
    # With two chains the bottleneck has two pasts, and the algorithms part ways.
    mdp2 = multichain_mdp(2, 5)
    a2 = TraceLearner([td(0.8, alpha)], mdp2.n_states)
    b2 = TraceLearner([et(0.8, alpha)], mdp2.n_states)
    _replay([a2, b2], _stream(mdp2, 80, seed=1))
    assert np.abs(a2.w - b2.w).max() > 1e-3


def test_engine_matches_independent_reference_implementations():
    """The engine against Alg. 2's loop over the pure updates of rlcore.credit.reference: tabular
    TD(lambda) with alpha = n(s)^-d, ET(lambda, eta) with linear features, tabular ET."""
    mdp = multichain_mdp(3, 2)
    rng = np.random.default_rng(7)
    trans = episodes(mdp, 40, 100, rng)
    # Feed the learners exactly these transitions through a hand-built stream.
    from rlcore.credit.trajectories import EpisodeStreams
    first = np.r_[True, trans.episode[1:] != trans.episode[:-1]]
    last = np.r_[trans.episode[1:] != trans.episode[:-1], True]
    row = lambda a: np.asarray(a)[None, :]
    streams = EpisodeStreams(row(trans.s), row(trans.r), row(trans.s_next), row(trans.discount),
                             row(first), row(last), row(np.ones(len(trans), bool)), row(trans.episode))
    eps = reference.split_episodes(trans)
    reference_values = lambda config, X: X @ reference.run_episodes(config, eps, X).w
    config = td(0.7, per_visit(0.8))
    res = run_prediction(mdp, [config], [0], 40, streams=streams)
    np.testing.assert_allclose(res.values[0], reference_values(config, np.eye(mdp.n_states)), atol=1e-10)

    X = np.random.default_rng(3).integers(0, 2, size=(mdp.n_states, 4)).astype(float)
    X[:, 0] = 1.0
    X[-1] = 0.0
    sparse = sparse_from_dense(X)
    assert sparse.index.shape[1] > 1        # the general (non one-hot) path
    config = et(0.8, constant(0.02), eta=0.3, beta=constant(0.05))
    res = run_prediction(mdp, [config], [0], 40, features=sparse, streams=streams)
    np.testing.assert_allclose(res.values[0], reference_values(config, X), atol=1e-10)
    # Tabular ET against the reference with identity features.
    config = et(0.8, constant(0.1))
    res = run_prediction(mdp, [config], [0], 40, streams=streams)
    np.testing.assert_allclose(res.values[0], reference_values(config, np.eye(mdp.n_states)), atol=1e-10)


def test_visit_counts_count_the_current_visit():
    np.testing.assert_array_equal(visit_counts(np.array([[3, 1, 3, 3, 1, 0]])), [[1, 1, 2, 3, 2, 1]])
    learner = TraceLearner([td(0.0, per_visit(1.0))], 3)
    alpha, _ = learner.step_sizes(np.array([2]))
    assert alpha[0] == 1.0                      # first visit: step 1
    alpha, _ = learner.step_sizes(np.array([2]))
    assert alpha[0] == 0.5


def test_tabular_td_and_et_converge_to_exact_values():
    mdp = multichain_mdp(2, 2)
    configs = [td(0.9, per_visit(0.9)), et(0.9, per_visit(0.9))]
    early = run_prediction(mdp, configs, range(4), 30).rmse
    late = run_prediction(mdp, configs, range(4), 3000)
    assert np.all(late.rmse < 0.05)
    assert np.all(late.by_config(late.rmse).mean(axis=1) < early.reshape(2, 4).mean(axis=1) / 3)


def test_open_world_td_lambda_converges_with_decaying_steps():
    mdp = open_world_mdp(size=3)
    res = run_prediction(mdp, [td(0.9, per_episode()), et(0.9, per_episode())], range(3), 3000)
    assert np.all(res.rmse < 0.05), res.rmse


def test_learned_expected_trace_matches_closed_form_and_lowers_update_variance():
    """Proposition 1-2: E[delta z | s] = E[delta e | s] and V[delta z | s] <= V[delta e | s]."""
    mdp = multichain_mdp(4, 2)
    bottleneck = 1 + 4 * 2
    lam = 0.9
    # alpha tiny: the values stay ~0, so delta at the bottleneck is the +-1 reward.
    learner = TraceLearner([et(lam, constant(1e-9), beta=per_visit(1.0))], mdp.n_states)
    streams = _stream(mdp, 3000, seed=2)
    td_updates, et_updates = [], []

    def collect(t):
        if streams.s[0, t] == bottleneck:
            td_updates.append(learner.delta[0] * learner.e[0].copy())
            et_updates.append(learner.delta[0] * learner.y[0].copy())

    _replay([learner], streams, collect)
    exact = expected_traces(mdp, lam)
    np.testing.assert_allclose(learner.expected_trace(bottleneck)[0], exact[bottleneck], atol=0.03)
    td_u, et_u = np.array(td_updates), np.array(et_updates)
    # Expected trace of the bottleneck: the last state of each chain w.p. 1/4.
    chain_ends = [1 + i * 2 + 1 for i in range(4)]
    np.testing.assert_allclose(exact[bottleneck, chain_ends], lam / 4, atol=1e-12)
    stderr = td_u.std(axis=0) / np.sqrt(len(td_u))
    assert np.all(np.abs(td_u.mean(axis=0) - et_u.mean(axis=0)) <= 4 * stderr + 1e-3)
    assert np.all(et_u.var(axis=0)[chain_ends] < 0.5 * td_u.var(axis=0)[chain_ends])
    assert np.all(et_u.var(axis=0) <= td_u.var(axis=0) + 1e-3)


def test_same_seed_same_curves_and_other_seed_other_curves():
    mdp = multichain_mdp(4, 3)
    configs = [td(0.5, per_visit(0.8)), et(0.5, per_visit(0.8))]
    a = run_prediction(mdp, configs, [5, 6], 50, record_curves=True)
    b = run_prediction(mdp, configs, [5, 6], 50, record_curves=True)
    c = run_prediction(mdp, configs, [7, 8], 50, record_curves=True)
    np.testing.assert_array_equal(a.curves, b.curves)
    assert not np.allclose(a.curves, c.curves)
    # A run's numbers do not depend on which other runs share its batch.
    alone = run_prediction(mdp, configs[1:], [6], 50, record_curves=True)
    np.testing.assert_allclose(alone.curves[0], a.by_config(a.curves)[1, 1], atol=1e-12)


@pytest.mark.parametrize("env", ["multichain", "open-world", "maze"])
def test_episode_support_path_matches_dense_updates(env):
    """The tabular update restricted to the episode's states equals the dense update."""
    from rlcore.environments import load_env
    mdp = {"multichain": lambda: multichain_mdp(20, 3), "open-world": lambda: open_world_mdp(size=6),
           "maze": lambda: load_env("two-room-small")}[env]()
    configs = [td(0.9, per_visit(0.8)), td(0.5, per_visit(0.5), trace="replacing"), et(0.9, per_visit(0.8)),
               et(0.8, per_episode(), trace="replacing")]
    fast = run_prediction(mdp, configs, [0, 1], 30, max_steps=200)
    dense = run_prediction(mdp, configs, [0, 1], 30, max_steps=200, path="dense")
    np.testing.assert_allclose(fast.values, dense.values, rtol=0, atol=1e-9)
    assert np.abs(fast.values).max() > 0.1
