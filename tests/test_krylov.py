"""Krylov and Bellman-error basis functions (§3.3.1, eq. 3.11)."""

import numpy as np
import pytest
from scipy.linalg import subspace_angles

import rlcore
from rlcore import FeatureSpec, InputError, compute_features, least_squares_fit
from rlcore.representations import krylov


def _model(name):
    mdp = rlcore.load_env(name)
    pi = mdp.uniform_policy()
    M = mdp.policy_matrix(pi).toarray() * mdp.continuation[None, :]
    return mdp, mdp.policy_reward(pi), M


def test_krylov_basis_spans_the_reward_powers():
    mdp, r, M = _model("two-room")
    d = 5
    powers = np.stack([np.linalg.matrix_power(M, k) @ r for k in range(d)], axis=1)
    F = compute_features(mdp, FeatureSpec.of("krylov", d))
    np.testing.assert_allclose(F.T @ F, np.eye(d), atol=1e-12)
    assert subspace_angles(F, powers).max() < 1e-8


def test_each_bebf_is_the_bellman_error_of_the_lstd_fixed_point():
    mdp, r, M = _model("four-room")
    F = compute_features(mdp, FeatureSpec.of("bebf", 6))
    np.testing.assert_allclose(F[:, 0], r / np.linalg.norm(r))
    g = mdp.gamma
    for k in range(1, 6):
        Phi = F[:, :k]
        w = np.linalg.solve(Phi.T @ (Phi - g * M @ Phi), Phi.T @ r)
        error = r + g * M @ Phi @ w - Phi @ w
        np.testing.assert_allclose(F[:, k], error / np.linalg.norm(error), atol=1e-10)


def test_bebfs_span_the_krylov_spaces():
    # Parr et al. (2008): BEBFs grown from an empty basis span the Krylov spaces.
    mdp = rlcore.load_env("two-room")
    for d in (3, 10, 20):
        K = compute_features(mdp, FeatureSpec.of("krylov", d))
        B = compute_features(mdp, FeatureSpec.of("bebf", d))
        assert subspace_angles(K, B).max() < 1e-6


@pytest.mark.parametrize("method", ["krylov", "bebf"])
def test_features_fit_values_better_than_random(method):
    mdp = rlcore.load_env("two-room")
    V = rlcore.state_values(mdp, "random")
    d = 4
    ours = least_squares_fit(compute_features(mdp, FeatureSpec.of(method, d)), V).mse
    random_mse = np.mean([least_squares_fit(compute_features(mdp, FeatureSpec.of("random", d, seed)), V).mse
                          for seed in range(5)])
    assert ours < 0.1 * random_mse
    assert least_squares_fit(compute_features(mdp, FeatureSpec.of(method, 30)), V).mse < 1e-8 * np.mean(V ** 2)


@pytest.mark.parametrize("method", ["krylov", "bebf"])
def test_same_seed_same_features_and_breakdown(method):
    mdp = rlcore.load_env("two-room-small")
    spec = FeatureSpec.of(method, 8, seed=1)
    np.testing.assert_array_equal(compute_features(mdp, spec), compute_features(mdp, FeatureSpec.of(method, 8, seed=9)))
    # The small two-room's Krylov space has 19 dimensions (see the next test).
    compute_features(mdp, FeatureSpec.of(method, 19))
    with pytest.raises(InputError, match="after 19 dimensions"):
        compute_features(mdp, FeatureSpec.of(method, 20))
    with pytest.raises(InputError, match="at most"):
        compute_features(mdp, FeatureSpec.of(method, mdp.n_states + 1))


def test_krylov_grade_counts_the_eigenvalues_the_reward_touches():
    # Independent check of the 19 above: the Krylov space of r has one dimension per
    # distinct eigenvalue of M on whose eigenspace r has a component.
    mdp, r, M = _model("two-room-small")
    vals, vecs = np.linalg.eig(M)
    assert np.abs(vals.imag).max() < 1e-12 and np.linalg.cond(vecs) < 10
    coeffs = np.linalg.solve(vecs, r)
    touched = {round(float(v), 8) for v, c in zip(vals.real, coeffs) if abs(c) > 1e-8 * np.linalg.norm(r)}
    assert len(touched) == 19


def test_no_reward_is_refused():
    P = np.array([[[0.5, 0.5], [0.5, 0.5]]])
    mdp = rlcore.from_dense(P, np.zeros_like(P), [False, False], 0.9)
    with pytest.raises(InputError, match="reward"):
        krylov.krylov_features(mdp, 1, np.random.default_rng(0), {})
