"""VGAE (§4.1.3.4, eq. 4.7-4.9): propagation matrix, analytic gradients, training, features."""

import numpy as np
import pytest
import scipy.sparse as sp

import rlcore
from rlcore import FeatureSpec, InputError, compute_features, least_squares_fit
from rlcore.representations import vgae


def test_propagation_matrix_by_hand():
    path = sp.csr_matrix(np.array([[0, 1, 0], [1, 0, 1], [0, 1, 0]], dtype=float))
    deg = np.array([2.0, 3.0, 2.0])   # degrees of A + I
    expected = (np.eye(3) + path.toarray()) / np.sqrt(np.outer(deg, deg))
    np.testing.assert_allclose(vgae.gcn_propagation(path).toarray(), expected)
    problem = vgae.vgae_problem(path)
    assert problem.pos_weight == pytest.approx((9 - 4) / 4)
    assert problem.norm == pytest.approx(9 / (2 * (9 - 4)))
    np.testing.assert_array_equal(problem.target, np.eye(3) + path.toarray())


def test_analytic_gradients_match_finite_differences():
    W = rlcore.ground_truth_graph(rlcore.load_env("two-room-small"))
    problem = vgae.vgae_problem(W)
    rng = np.random.default_rng(1)
    n = W.shape[0]
    params = {"W0": vgae.glorot(rng, n, 6), "W_mu": vgae.glorot(rng, 6, 3), "W_sigma": vgae.glorot(rng, 6, 3)}
    eps = rng.standard_normal((n, 3))
    _, grads = vgae.loss_and_gradients(problem, params, eps)
    h = 1e-6
    for name, value in params.items():
        numeric = np.zeros_like(value)
        for idx in np.ndindex(value.shape):
            shifted = {k: v.copy() for k, v in params.items()}
            shifted[name][idx] += h
            up = vgae.loss_and_gradients(problem, shifted, eps)[0]
            shifted[name][idx] -= 2 * h
            down = vgae.loss_and_gradients(problem, shifted, eps)[0]
            numeric[idx] = (up - down) / (2 * h)
        np.testing.assert_allclose(grads[name], numeric, atol=1e-8, rtol=1e-5)
        assert np.abs(grads[name]).max() > 1e-4   # a real check, not of zeros


def test_training_lowers_the_negative_elbo():
    W = rlcore.ground_truth_graph(rlcore.load_env("two-room"))
    _, history = vgae.train_vgae(W, 8, np.random.default_rng(0), epochs=100)
    assert np.mean(history[-10:]) < 0.6 * np.mean(history[:10])


def test_features_fit_values_better_than_random():
    mdp = rlcore.load_env("two-room")
    V = rlcore.state_values(mdp, "random")
    d = 10
    ours = least_squares_fit(compute_features(mdp, FeatureSpec.of("vgae", d)), V).mse
    random_mse = np.mean([least_squares_fit(compute_features(mdp, FeatureSpec.of("random", d, seed)), V).mse
                          for seed in range(5)])
    assert ours < 0.5 * random_mse


def test_same_seed_same_features():
    mdp = rlcore.load_env("two-room-small")
    spec = FeatureSpec.of("vgae", 4, seed=2, epochs=20)
    np.testing.assert_array_equal(compute_features(mdp, spec), compute_features(mdp, spec))
    assert not np.array_equal(compute_features(mdp, spec), compute_features(mdp, FeatureSpec.of("vgae", 4, seed=3, epochs=20)))


def test_bad_input():
    mdp = rlcore.load_env("two-room-small")
    with pytest.raises(InputError, match="at most"):
        compute_features(mdp, FeatureSpec.of("vgae", mdp.n_states + 1))
    for bad in ({"lr": 0}, {"epochs": 0}, {"hidden": 0}):
        with pytest.raises(InputError):
            FeatureSpec.of("vgae", 4, **bad)


def test_large_graphs_are_refused_with_a_clear_message():
    import pytest

    import rlcore
    from rlcore.representations.vgae import MAX_STATES

    mdp = rlcore.load_env("three-room")
    assert mdp.n_states > MAX_STATES
    with pytest.raises(rlcore.InputError, match="at most 1000 states"):
        rlcore.compute_features(mdp, rlcore.FeatureSpec.of("vgae", 8))


def test_unweighted_adjacency_is_binary_and_weighted_keeps_the_weights():
    """Path 0 -0.9- 1 -0.2- 2: unweighted A_hat from A = [[0,1,0],[1,0,1],[0,1,0]] (by hand:
    degrees of A + I are 2, 3, 2, so A_hat[0, 1] = 1/sqrt(6)); weighted keeps 0.9 and 0.2."""
    W = sp.csr_matrix(np.array([[0, 0.9, 0], [0.9, 0, 0.2], [0, 0.2, 0]]))
    A = vgae.propagation_adjacency(W, "unweighted")
    assert set(np.unique(A.toarray())) == {0.0, 1.0}
    np.testing.assert_array_equal(A.toarray(), [[0, 1, 0], [1, 0, 1], [0, 1, 0]])
    np.testing.assert_allclose(vgae.vgae_problem(W).A_hat.toarray()[0, 1], 1 / np.sqrt(6))
    np.testing.assert_array_equal(vgae.propagation_adjacency(W, "weighted").toarray(), W.toarray())
    weighted = vgae.vgae_problem(W, "weighted").A_hat.toarray()
    np.testing.assert_allclose(weighted[0, 1], 0.9 / np.sqrt(1.9 * 2.1))
    # The reconstruction target is the binary edge set under both readings.
    np.testing.assert_array_equal(vgae.vgae_problem(W, "weighted").target, vgae.vgae_problem(W).target)
    mdp = rlcore.load_env("obstacle-room")
    a = compute_features(mdp, FeatureSpec.of("vgae", 4, epochs=5))
    b = compute_features(mdp, FeatureSpec.of("vgae", 4, epochs=5, adjacency="weighted"))
    assert not np.allclose(a, b)
    with pytest.raises(InputError, match="adjacency"):
        FeatureSpec.of("vgae", 4, adjacency="binary")
