"""A single run (TraceLearner.single: the plain per-transition loop) gives the batched path's numbers,
to 1e-12, on random MDPs, for every learner the batch supports: TD(lambda), ET(lambda), ET(lambda, eta),
accumulating and replacing traces, both ET targets, both step-size readings, tabular and linear."""

import numpy as np
import pytest

from rlcore.credit import TraceLearner, run_prediction, sparse_from_dense

from test_credit_reference import KINDS, _configs, random_features, random_mdp

TOL = dict(rtol=1e-12, atol=1e-12)


def _single_and_batched(mdp, configs, seeds, n_episodes, features=None):
    batched = run_prediction(mdp, configs, seeds, n_episodes, features=features, record_curves=True, max_steps=80)
    for i, config in enumerate(configs):
        assert TraceLearner([config], mdp.n_states, features).single
        for j, seed in enumerate(seeds):
            alone = run_prediction(mdp, [config], [seed], n_episodes, features=features, record_curves=True,
                                   max_steps=80)
            row = i * len(seeds) + j
            np.testing.assert_allclose(alone.values[0], batched.values[row], **TOL)
            np.testing.assert_allclose(alone.curves[0], batched.curves[row], **TOL)
    return batched


@pytest.mark.parametrize("kind", KINDS, ids=lambda k: "-".join(str(v) for v in k))
def test_single_run_equals_the_batch_tabular(kind):
    mdp = random_mdp(np.random.default_rng(3), 120)
    batched = _single_and_batched(mdp, _configs(kind), [0, 1], 12)
    assert np.abs(batched.values).max() > 0.1


@pytest.mark.parametrize("kind", KINDS, ids=lambda k: "-".join(str(v) for v in k))
def test_single_run_equals_the_batch_linear(kind):
    rng = np.random.default_rng(7)
    mdp = random_mdp(rng, 15)
    X = sparse_from_dense(random_features(rng, mdp.n_states, 6))
    batched = _single_and_batched(mdp, _configs(kind, scale=0.2), [2, 3], 15, X)
    assert np.abs(batched.values).max() > 0.05


def test_the_single_path_is_not_the_batch():
    """The comparison above compares two code paths: a batch of one float64 run on the fast path is
    single, a batch of two or float32 is not."""
    config = _configs(KINDS[0])[0]
    assert TraceLearner([config], 5).single
    assert not TraceLearner([config, config], 5).single
    assert not TraceLearner([config], 5, dtype=np.float32).single
    assert not TraceLearner([config], 5, path="dense").single
