"""node2vec features and the skip-gram engine: determinism, fit quality, isolated states."""

import numpy as np
import pytest

from rlcore.approximation import least_squares_fit
from rlcore.environments import load_env
from rlcore.errors import InputError
from rlcore.representations import FeatureSpec, compute_features
from rlcore.skipgram import skipgram_embedding
from rlcore.solvers import state_values


def test_the_default_engine_is_the_count_engine_and_the_recorded_studies_pin_gensim():
    from rlcore.studies import _common, ch4_three_room

    assert FeatureSpec.of("node2vec", 4).kwargs["engine"] == "counts"
    assert _common.SECTION51_NODE2VEC["engine"] == ch4_three_room.GRPI_NODE2VEC["engine"] == "gensim"


class _Built(Exception):
    """Raised by the stand-ins below once a study has chosen node2vec's parameters."""


def test_the_grpi_and_multitask_studies_build_node2vec_with_gensim(monkeypatch):
    from rlcore.studies import ch4_grpi, ch5_multitask

    seen = []

    def stop(params):
        seen.append(params)
        raise _Built

    monkeypatch.setattr(ch4_grpi.GRPIConfig, "of", classmethod(lambda cls, method, dim, params, **kw: stop(params)))
    monkeypatch.setattr(ch5_multitask, "section54_config", lambda method, dim, params, **kw: stop(params))
    with pytest.raises(_Built):
        ch4_grpi.grpi_steps("two-room", "node2vec", 4, 0, params={"q": 1.0})
    with pytest.raises(_Built):
        ch5_multitask.multitask_returns("node2vec", 4, 0)
    # Each also names its node2vec corpus: fig4.8 / 4.10 the text's (the samples), fig5.8 the recorded graph walks.
    assert seen == [{"engine": "gensim", "corpus": "samples", "q": 1.0}, {"engine": "gensim", "corpus": "graph"}]


@pytest.mark.parametrize("engine", ["counts", "gensim"])
def test_same_seed_same_features_other_seed_other_features(engine):
    mdp = load_env("two-room-small")
    a = compute_features(mdp, FeatureSpec.of("node2vec", 8, seed=3, engine=engine))
    b = compute_features(mdp, FeatureSpec.of("node2vec", 8, seed=3, engine=engine))
    c = compute_features(mdp, FeatureSpec.of("node2vec", 8, seed=4, engine=engine))
    assert a.shape == (26, 8)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


@pytest.mark.parametrize("engine", ["counts", "gensim"])
@pytest.mark.parametrize("maze", ["two-room", "four-room"])
def test_node2vec_fits_values_better_than_random_features(maze, engine):
    mdp = load_env(maze)
    V = state_values(mdp, "random")
    d = mdp.n_states // 2
    for seed in range(2):
        node2vec = least_squares_fit(compute_features(mdp, FeatureSpec.of("node2vec", d, seed, engine=engine)), V).mse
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


def test_the_objective_equals_a_direct_sum_over_pairs_and_noise():
    from rlcore.skipgram import sgns_objective

    rng = np.random.default_rng(0)
    n, d, k = 4, 3, 2
    counts = rng.integers(0, 3, (n, n)).astype(float) + np.eye(n)
    counts[3] = 0                                      # a node without pairs is left out of the mean
    tokens = np.array([3.0, 1.0, 2.0, 5.0])
    W, C = rng.normal(size=(n, d)), rng.normal(size=(n, d))
    log_sigmoid = lambda x: np.log(1 / (1 + np.exp(-x)))  # noqa: E731
    noise = tokens ** 0.75 / np.sum(tokens ** 0.75)
    losses = []
    for i in range(3):
        positive = sum(counts[i, j] * log_sigmoid(W[i] @ C[j]) for j in range(n)) / counts[i].sum()
        negative = k * sum(noise[j] * log_sigmoid(-W[i] @ C[j]) for j in range(n))
        losses.append(-(positive + negative))
    assert sgns_objective(W, C, counts, tokens, k) == pytest.approx(np.mean(losses), rel=1e-12)


def test_the_count_engine_lowers_the_objective_and_has_converged_at_its_default_steps():
    """The default steps were chosen where doubling them lowers the objective by under 2 % at
    d >= 10 (REPRODUCTION.md); the trace is the exact objective, so this checks that claim."""
    from rlcore.graphs import ground_truth_graph
    from rlcore.representations import REGISTRY
    from rlcore.skipgram import cooccurrence_counts, sgns_from_counts
    from rlcore.walks import node2vec_walks

    mdp = load_env("two-room")
    p = REGISTRY["node2vec"].defaults()
    walks = node2vec_walks(ground_truth_graph(mdp), p["num_walks"], p["walk_length"], p["p"], p["q"],
                           np.random.default_rng(0))
    counts, tokens = cooccurrence_counts(walks, mdp.n_states, p["window"])
    final = []
    for steps in (p["steps"], 2 * p["steps"]):
        trace = []
        sgns_from_counts(counts, tokens, 10, p["negative"], steps, np.random.default_rng(1), trace=trace)
        assert len(trace) == steps + 1 and trace[-1] < 0.5 * trace[0]
        final.append(trace[-1])
    assert 0.98 < final[1] / final[0] <= 1.0, final
