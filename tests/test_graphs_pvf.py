"""State graphs, Laplacians, PVFs and the least-squares fit."""

import numpy as np
import pytest
import scipy.sparse as sp

import rlcore
from rlcore import FeatureSpec, InputError, compute_features, laplacian, least_squares_fit


def test_ground_truth_weights_follow_transition_probabilities():
    mdp = rlcore.maze_to_mdp(rlcore.parse_maze("######\n#..~G#\n######"))
    W = rlcore.ground_truth_graph(mdp).toarray()
    np.testing.assert_allclose(W, W.T)
    assert W[0, 1] == pytest.approx(0.9)       # ordinary cells
    assert W[1, 2] == pytest.approx(0.2)       # into a difficult cell: 0.2 (§4.2)
    assert W[2, 3] == pytest.approx(0.9)       # one-way into the terminal goal
    assert W[0, 2] == 0.0 and np.all(np.diag(W) == 0)


def test_estimated_graph_joins_consecutive_states():
    mdp = rlcore.load_env("two-room-small")
    samples = rlcore.random_walks(mdp, 3, 50, np.random.default_rng(1))
    A = rlcore.estimated_graph(mdp.n_states, samples).toarray()
    expected = np.zeros_like(A)
    for s, t in zip(samples.s, samples.s_next):
        if s != t:
            expected[s, t] = expected[t, s] = 1.0
    np.testing.assert_array_equal(A, expected)
    # Every estimated edge is a real one.
    assert np.all(rlcore.ground_truth_graph(mdp).toarray()[A > 0] > 0)


def test_smoothness_is_the_weighted_sum_over_edges():
    mdp = rlcore.load_env("obstacle-room")
    W = rlcore.ground_truth_graph(mdp)
    V = rlcore.optimal_values(mdp)
    i, j = sp.triu(W).nonzero()
    by_hand = float(np.sum(np.asarray(W[i, j]).ravel() * (V[i] - V[j]) ** 2))
    assert rlcore.smoothness(V, laplacian(W)) == pytest.approx(by_hand)


@pytest.mark.parametrize("normalized", [False, True])
def test_laplacian_first_eigenvector(normalized):
    mdp = rlcore.load_env("two-room")
    W = rlcore.ground_truth_graph(mdp)
    L = laplacian(W, normalized)
    vals, vecs = rlcore.smallest_eigenpairs(L, 4)
    assert vals[0] == pytest.approx(0.0, abs=1e-10)
    deg = np.asarray(W.sum(axis=1)).ravel()
    expected = np.sqrt(deg) if normalized else np.ones(mdp.n_states)
    expected /= np.linalg.norm(expected)
    assert abs(vecs[:, 0] @ expected) == pytest.approx(1.0)
    np.testing.assert_allclose(L @ vecs, vecs * vals, atol=1e-9)
    assert np.all(np.diff(vals) >= -1e-12)


def test_pvfs_orthonormal_and_sign_fixed():
    mdp = rlcore.load_env("four-room")
    phi = compute_features(mdp, FeatureSpec.of("pvf", 20))
    np.testing.assert_allclose(phi.T @ phi, np.eye(20), atol=1e-9)
    top = phi[np.argmax(np.abs(phi), axis=0), np.arange(20)]
    assert np.all(top > 0)
    np.testing.assert_array_equal(phi, compute_features(mdp, FeatureSpec.of("pvf", 20)))


def test_sparse_and_dense_eigensolvers_span_the_same_subspace():
    maze = rlcore.open_grid_maze(30, 30)
    L = laplacian(rlcore.ground_truth_graph(rlcore.maze_to_mdp(maze)))
    k = 12
    vals_sparse, vecs_sparse = rlcore.smallest_eigenpairs(L, k)   # 900 nodes: ARPACK
    vals_dense, vecs_dense = np.linalg.eigh(L.toarray())
    np.testing.assert_allclose(vals_sparse, vals_dense[:k], atol=1e-8)
    # Compare eigenspaces, not vectors (grid spectra are degenerate): take the k
    # vectors below a spectral gap and check the projectors agree.
    gap = k if vals_dense[k] - vals_dense[k - 1] > 1e-8 else int(np.sum(vals_dense < vals_dense[k - 1] - 1e-8))
    Ps = vecs_sparse[:, :gap] @ vecs_sparse[:, :gap].T
    Pd = vecs_dense[:, :gap] @ vecs_dense[:, :gap].T
    np.testing.assert_allclose(Ps, Pd, atol=1e-6)
    np.testing.assert_allclose(L @ vecs_sparse, vecs_sparse * vals_sparse, atol=1e-8)


def test_mse_non_increasing_in_d_and_zero_at_full_dimension():
    mdp = rlcore.load_env("two-room-small")
    V = rlcore.optimal_values(mdp)
    phi = compute_features(mdp, FeatureSpec.of("pvf", mdp.n_states))
    mses = rlcore.mse_by_dimension(phi, V, range(1, mdp.n_states + 1))
    assert np.all(np.diff(mses) <= 1e-9)
    assert mses[-1] == pytest.approx(0.0, abs=1e-12)
    assert mses[0] == pytest.approx(np.var(V))  # the constant PVF fits the mean


def test_least_squares_is_the_orthogonal_projection():
    rng = np.random.default_rng(3)
    Phi = rng.standard_normal((30, 5))
    V = rng.standard_normal(30)
    fit = least_squares_fit(Phi, V)
    np.testing.assert_allclose(Phi.T @ (V - fit.fitted), 0.0, atol=1e-10)


def test_pvfs_of_the_estimated_graph_and_their_seed():
    mdp = rlcore.load_env("two-room")
    spec = FeatureSpec.of("pvf", 8, seed=3, graph="estimated", sample_walks=20, sample_steps=50)
    a = compute_features(mdp, spec)
    np.testing.assert_array_equal(a, compute_features(mdp, spec))
    assert not np.allclose(a, compute_features(mdp, FeatureSpec.of("pvf", 8, seed=4, graph="estimated",
                                                                   sample_walks=20, sample_steps=50)))


def test_onehot_fits_exactly_and_random_baseline():
    mdp = rlcore.load_env("two-room-small")
    V = rlcore.random_policy_values(mdp)
    assert least_squares_fit(compute_features(mdp, FeatureSpec.of("onehot", mdp.n_states)), V).mse < 1e-20
    with pytest.raises(InputError):
        compute_features(mdp, FeatureSpec.of("onehot", 5))
    r1 = compute_features(mdp, FeatureSpec.of("random", 5, seed=1))
    np.testing.assert_array_equal(r1, compute_features(mdp, FeatureSpec.of("random", 5, seed=1)))


def test_pvfs_beat_random_features():
    mdp = rlcore.load_env("two-room")
    V = rlcore.optimal_values(mdp)
    pvf = least_squares_fit(compute_features(mdp, FeatureSpec.of("pvf", 15)), V).mse
    rnd = np.mean([least_squares_fit(compute_features(mdp, FeatureSpec.of("random", 15, seed=s)), V).mse
                   for s in range(5)])
    assert pvf < rnd


@pytest.mark.parametrize("kwargs, message", [
    (dict(method="pvf", dim=0), "at least 1"),
    (dict(method="nope", dim=3), "Unknown method"),
    (dict(method="pvf", dim=3, params=(("laplacian", "weird"),)), "one of"),
    (dict(method="pvf", dim=3, params=(("q", 2.0),)), "no parameter"),
])
def test_bad_specs(kwargs, message):
    with pytest.raises(InputError, match=message):
        FeatureSpec(**kwargs)


def test_dimension_above_states_is_an_error():
    mdp = rlcore.load_env("two-room-small")
    with pytest.raises(InputError, match="at most 26"):
        compute_features(mdp, FeatureSpec.of("pvf", 27))


def test_specs_hash_equal_with_defaults_filled():
    assert FeatureSpec.of("pvf", 5) == FeatureSpec.of("pvf", 5, laplacian="combinatorial")
    assert hash(FeatureSpec.of("pvf", 5)) == hash(FeatureSpec.of("pvf", 5, graph="true"))


def test_chaining_episodes_adds_exactly_the_boundary_edges():
    """Episodes 0-1-2 | 5-4 | 2-3 (hand-made): chaining adds 2-5 and 4-2, nothing else."""
    from rlcore.graphs import estimated_graph
    from rlcore.sampling import Transitions
    s = np.array([0, 1, 5, 2])
    t = np.array([1, 2, 4, 3])
    ep = np.array([0, 0, 1, 2])
    tr = Transitions(s, np.zeros(4, int), np.zeros(4), t, np.ones(4), ep)
    apart = estimated_graph(6, tr).toarray()
    chained = estimated_graph(6, tr, chain_episodes=True).toarray()
    added = {tuple(sorted(e)) for e in zip(*np.nonzero(chained - apart))}
    assert added == {(2, 5), (2, 4)}
    assert set(np.unique(chained)) == {0.0, 1.0} and np.array_equal(chained, chained.T)
    # An episode that ends where the next one starts adds no edge (no self-loops).
    same = Transitions(np.array([0, 1]), np.zeros(2, int), np.zeros(2), np.array([1, 0]), np.ones(2), np.array([0, 1]))
    np.testing.assert_array_equal(estimated_graph(2, same, True).toarray(), estimated_graph(2, same).toarray())
