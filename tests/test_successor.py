"""Successor representation (eq. 5.13) and Theorem 1 (§3.4.3, §5.5)."""

import numpy as np
import pytest
from scipy.linalg import subspace_angles

import rlcore
from rlcore import FeatureSpec, InputError, compute_features, least_squares_fit
from rlcore.representations import successor


@pytest.mark.parametrize("env", ["tree", "torus"])
def test_theorem_1_pvfs_are_rescaled_sr_eigenvectors(env):
    # On these graphs the random policy is the random walk P = D^-1 A of Theorem 1.
    mdp = rlcore.load_env(env)
    W = rlcore.ground_truth_graph(mdp)
    np.testing.assert_allclose(mdp.policy_matrix(mdp.uniform_policy()).toarray(),
                               W.toarray() / W.toarray().sum(axis=1, keepdims=True))
    L_n = rlcore.laplacian(W, normalized=True).toarray()
    deg = W.toarray().sum(axis=1)
    gamma = mdp.gamma
    vals, vecs = np.linalg.eig(rlcore.successor_representation(mdp))
    assert np.abs(vals.imag).max() < 1e-10
    order = np.argsort(-vals.real)                       # i = 1 .. |S|, largest SR eigenvalue first
    lam_sr, e_sr = vals.real[order], vecs.real[:, order]
    lam_pvf = np.linalg.eigvalsh(L_n)                    # j = 1 .. |S|, smallest first
    # lambda_PVF,j = 1 - (1 - 1/lambda_SR,i) / gamma with i = j (largest SR <-> smoothest PVF),
    # i.e. the thesis's i + j = |S| + 1 when the SR eigenvalues are indexed in ascending order.
    np.testing.assert_allclose(1 - (1 - 1 / lam_sr) / gamma, lam_pvf, atol=1e-10)
    e_pvf = (deg ** 0.5)[:, None] * e_sr / gamma        # e_PVF = gamma^-1 D^1/2 e_SR
    np.testing.assert_allclose(L_n @ e_pvf, e_pvf * lam_pvf, atol=1e-10)


def test_eigen_reduction_spans_rescaled_normalised_pvfs():
    mdp = rlcore.load_env("tree")
    d = 6
    F = compute_features(mdp, FeatureSpec.of("sr", d, reduction="eigen"))
    W = rlcore.ground_truth_graph(mdp)
    deg = np.asarray(W.sum(axis=1)).ravel()
    pvf = compute_features(mdp, FeatureSpec.of("pvf", d, laplacian="normalized"))
    lam = np.linalg.eigvalsh(rlcore.laplacian(W, True).toarray())
    assert lam[d] - lam[d - 1] > 1e-6        # d ends an eigenspace: the subspaces are well defined
    assert subspace_angles(F, pvf / np.sqrt(deg)[:, None]).max() < 1e-8


def test_svd_reduction_is_the_top_singular_subspace():
    mdp = rlcore.load_env("two-room")
    P = mdp.policy_matrix(mdp.uniform_policy()).toarray() * mdp.continuation[None, :]
    Psi = np.linalg.inv(np.eye(mdp.n_states) - mdp.gamma * P)
    U = np.linalg.svd(Psi)[0][:, :8]
    F = compute_features(mdp, FeatureSpec.of("sr", 8))
    assert subspace_angles(F, U).max() < 1e-8
    np.testing.assert_allclose(F.T @ F, np.eye(8), atol=1e-10)


def test_batch_td_estimate_is_the_td0_fixed_point():
    mdp = rlcore.load_env("two-room-small")
    samples = rlcore.random_walks(mdp, 20, 50, np.random.default_rng(0))
    M = successor.td_discounted_transitions(mdp.n_states, samples).toarray()
    Psi = np.linalg.inv(np.eye(mdp.n_states) - M)
    # TD(0) fixed point: Psi(s) = e_s + mean over the transitions from s of discount * Psi(s').
    for s in np.unique(samples.s):
        mask = samples.s == s
        target = np.eye(mdp.n_states)[s] + np.mean(samples.discount[mask, None] * Psi[samples.s_next[mask]], axis=0)
        np.testing.assert_allclose(Psi[s], target, atol=1e-10)


@pytest.mark.parametrize("estimate", ["td", "mc"])
def test_estimates_approach_the_exact_sr(estimate):
    mdp = rlcore.load_env("two-room-small")
    exact = rlcore.successor_representation(mdp)
    rng = np.random.default_rng(1)
    Psi = successor.successor_matrix(mdp, estimate, rng, n_walks=100, steps=150)
    error = np.linalg.norm(Psi - exact) / np.linalg.norm(exact)
    assert error < 0.25
    few = successor.successor_matrix(mdp, estimate, rng, n_walks=2, steps=30)
    assert np.linalg.norm(few - exact) / np.linalg.norm(exact) > error   # more data, closer


def test_large_model_operator_path_matches_dense(monkeypatch):
    mdp = rlcore.load_env("two-room")
    dense = {red: compute_features(mdp, FeatureSpec.of("sr", 6, reduction=red)) for red in ("svd", "eigen")}
    monkeypatch.setattr(successor, "DENSE_LIMIT", 10)
    for red, F in dense.items():
        assert subspace_angles(compute_features(mdp, FeatureSpec.of("sr", 6, reduction=red)), F).max() < 1e-6
    with pytest.raises(InputError, match="Monte-Carlo"):
        compute_features(mdp, FeatureSpec.of("sr", 6, estimate="mc"))


@pytest.mark.parametrize("estimate", ["exact", "td", "mc"])
def test_features_fit_values_better_than_random(estimate):
    mdp = rlcore.load_env("two-room")
    V = rlcore.state_values(mdp, "random")
    d = 10
    ours = least_squares_fit(compute_features(mdp, FeatureSpec.of("sr", d, estimate=estimate)), V).mse
    random_mse = np.mean([least_squares_fit(compute_features(mdp, FeatureSpec.of("random", d, seed)), V).mse
                          for seed in range(5)])
    assert ours < 0.5 * random_mse


def test_same_seed_same_features_and_bad_input():
    mdp = rlcore.load_env("two-room-small")
    spec = FeatureSpec.of("sr", 5, seed=4, estimate="mc", sample_walks=10, sample_steps=30)
    np.testing.assert_array_equal(compute_features(mdp, spec), compute_features(mdp, spec))
    with pytest.raises(InputError, match="at most"):
        compute_features(mdp, FeatureSpec.of("sr", mdp.n_states + 1))
    with pytest.raises(InputError):
        FeatureSpec.of("sr", 4, estimate="bootstrap")
