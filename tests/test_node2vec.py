"""node2vec features and the skip-gram engine: determinism, fit quality, isolated states."""

import numpy as np
import pytest

from rlcore.approximation import least_squares_fit
from rlcore.environments import load_env
from rlcore.errors import InputError
from rlcore.representations import FeatureSpec, compute_features
from rlcore.skipgram import skipgram_embedding
from rlcore.solvers import state_values


def test_same_seed_same_features_other_seed_other_features():
    mdp = load_env("two-room-small")
    a = compute_features(mdp, FeatureSpec.of("node2vec", 8, seed=3))
    b = compute_features(mdp, FeatureSpec.of("node2vec", 8, seed=3))
    c = compute_features(mdp, FeatureSpec.of("node2vec", 8, seed=4))
    assert a.shape == (26, 8)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


@pytest.mark.parametrize("maze", ["two-room", "four-room"])
def test_node2vec_fits_values_better_than_random_features(maze):
    mdp = load_env(maze)
    V = state_values(mdp, "random")
    d = mdp.n_states // 2
    for seed in range(2):
        node2vec = least_squares_fit(compute_features(mdp, FeatureSpec.of("node2vec", d, seed)), V).mse
        random = least_squares_fit(compute_features(mdp, FeatureSpec.of("random", d, seed)), V).mse
        assert node2vec < 0.75 * random


def test_unvisited_states_of_the_estimated_graph_get_zero_rows():
    mdp = load_env("four-room")
    spec = FeatureSpec.of("node2vec", 6, seed=0, graph="estimated", sample_walks=1, sample_steps=15)
    F = compute_features(mdp, spec)
    zero = np.all(F == 0, axis=1)
    assert 0 < zero.sum() < mdp.n_states - 1
    assert np.all(np.abs(F[~zero]).sum(axis=1) > 0)


@pytest.mark.parametrize("params", [dict(p=0.0), dict(q=-1.0), dict(walk_length=0), dict(window=0),
                                    dict(num_walks=0), dict(epochs=0), dict(negative=0)])
def test_bad_hyperparameters_raise_input_error(params):
    with pytest.raises(InputError):
        FeatureSpec.of("node2vec", 4, **params)


def test_skipgram_places_co_occurring_nodes_together_and_unseen_nodes_at_zero():
    # Walks that never leave {0, 1, 2} or {3, 4, 5}; node 6 appears in none.
    rng = np.random.default_rng(0)
    walks = np.concatenate([rng.integers(0, 3, (300, 10)), rng.integers(3, 6, (300, 10))])
    E = skipgram_embedding(walks, 7, 8, window=3, epochs=5, negative=5, rng=np.random.default_rng(1))
    assert np.all(E[6] == 0)
    unit = E[:6] / np.linalg.norm(E[:6], axis=1, keepdims=True)
    cos = unit @ unit.T
    same = np.equal.outer(np.arange(6) < 3, np.arange(6) < 3)
    off_diagonal = ~np.eye(6, dtype=bool)
    assert cos[same & off_diagonal].min() > cos[~same].max()


def test_pair_counts_weigh_distance_r_by_the_dynamic_window_and_count_both_directions():
    from rlcore.skipgram import cooccurrence_counts

    # One walk 0 1 2 3, window 2: distance 1 weighs 1, distance 2 weighs (2 - 2 + 1) / 2 = 1/2.
    counts, tokens = cooccurrence_counts(np.array([[0, 1, 2, 3]]), 5, 2, sample=0)
    expected = np.zeros((5, 5))
    for a, b in [(0, 1), (1, 2), (2, 3)]:
        expected[a, b] = expected[b, a] = 1.0
    for a, b in [(0, 2), (1, 3)]:
        expected[a, b] = expected[b, a] = 0.5
    np.testing.assert_allclose(counts.toarray(), expected)
    assert tokens.tolist() == [1, 1, 1, 1, 0]


def test_count_engine_same_seed_same_features_and_it_fits_values_better_than_random_features():
    mdp = load_env("four-room")
    V = state_values(mdp, "random")
    d = mdp.n_states // 2
    spec = FeatureSpec.of("node2vec", d, seed=0, engine="counts")
    F = compute_features(mdp, spec)
    np.testing.assert_array_equal(F, compute_features(mdp, spec))
    assert not np.allclose(F, compute_features(mdp, FeatureSpec.of("node2vec", d, seed=1, engine="counts")))
    random = least_squares_fit(compute_features(mdp, FeatureSpec.of("random", d, 0)), V).mse
    assert least_squares_fit(F, V).mse < 0.5 * random


def test_count_engine_places_co_occurring_nodes_together_and_unseen_nodes_at_zero():
    from rlcore.skipgram import cooccurrence_counts, sgns_from_counts

    rng = np.random.default_rng(0)
    walks = np.concatenate([rng.integers(0, 3, (300, 10)), rng.integers(3, 6, (300, 10))])
    counts, tokens = cooccurrence_counts(walks, 7, 3)
    E = sgns_from_counts(counts, tokens, 8, 5, 50, np.random.default_rng(1))
    assert np.all(E[6] == 0)
    unit = E[:6] / np.linalg.norm(E[:6], axis=1, keepdims=True)
    cos = unit @ unit.T
    same = np.equal.outer(np.arange(6) < 3, np.arange(6) < 3)
    assert cos[same & ~np.eye(6, dtype=bool)].min() > cos[~same].max()


def test_pair_counts_of_large_graphs_tallied_by_sorting_equal_the_dense_tally(monkeypatch):
    import rlcore.skipgram as skipgram

    walks = np.random.default_rng(0).integers(0, 30, (50, 12))
    dense, _ = skipgram.cooccurrence_counts(walks, 30, 4)
    monkeypatch.setattr(skipgram, "DENSE_COUNTS_LIMIT", 0)
    by_sorting, _ = skipgram.cooccurrence_counts(walks, 30, 4)
    np.testing.assert_allclose(by_sorting.toarray(), dense.toarray())
