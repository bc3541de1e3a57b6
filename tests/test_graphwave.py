"""GraphWave (§4.1.3.3): the paper's formula, automorphic nodes, the thesis's Fig 4.8/4.9 finding."""

import numpy as np
import pytest
import scipy.linalg

import rlcore
from rlcore import FeatureSpec, InputError, compute_features, least_squares_fit
from rlcore.representations import graphwave


def _cell(mdp, row, col):
    return int(np.flatnonzero((mdp.coords[:, 0] == row) & (mdp.coords[:, 1] == col))[0])


def test_features_follow_the_paper_formula():
    mdp = rlcore.load_env("two-room-small")
    W = rlcore.ground_truth_graph(mdp)
    L = rlcore.laplacian(W).toarray()
    lam = np.linalg.eigvalsh(L)
    positive = lam[lam > 1e-9]
    s = 0.5 * (-np.log(0.95) - np.log(0.80)) / np.sqrt(positive.min() * positive.max())
    heat = scipy.linalg.expm(-s * L)
    t = 100.0 * np.arange(1, 6) / 5
    phi = np.exp(1j * t[None, None, :] * heat[:, :, None]).mean(axis=0)  # (u, t): mean over m
    expected = np.hstack([phi.real, phi.imag])
    got = compute_features(mdp, FeatureSpec.of("graphwave", 10))
    np.testing.assert_allclose(got, expected, atol=1e-10)
    assert graphwave.auto_scale(rlcore.laplacian(W)) == pytest.approx(s)


def test_chebyshev_path_matches_dense(monkeypatch):
    mdp = rlcore.load_env("two-room")
    dense = compute_features(mdp, FeatureSpec.of("graphwave", 8))
    monkeypatch.setattr(graphwave, "DENSE_LIMIT", 10)
    monkeypatch.setattr(graphwave, "BLOCK", 16)
    np.testing.assert_allclose(compute_features(mdp, FeatureSpec.of("graphwave", 8)), dense, atol=1e-9)


def test_automorphic_nodes_get_equal_embeddings():
    grid = rlcore.maze_to_mdp(rlcore.open_grid_maze(5, 6))
    F = compute_features(grid, FeatureSpec.of("graphwave", 20))
    corners = [_cell(grid, r, c) for r in (0, 4) for c in (0, 5)]
    for k in corners[1:]:
        np.testing.assert_allclose(F[k], F[corners[0]], atol=1e-10)
    assert np.abs(F[_cell(grid, 2, 2)] - F[corners[0]]).max() > 1e-3   # not all equal
    ring = rlcore.torus_mdp(12)
    R = compute_features(ring, FeatureSpec.of("graphwave", 12))
    np.testing.assert_allclose(R, np.broadcast_to(R[0], R.shape), atol=1e-10)


def test_symmetric_corners_of_the_small_two_room_are_equal():
    # Fig 4.9: the reflection top <-> bottom maps the small two-room's graph onto itself.
    mdp = rlcore.load_env("two-room-small")
    F = compute_features(mdp, FeatureSpec.of("graphwave", 20))
    np.testing.assert_allclose(F[_cell(mdp, 1, 1)], F[_cell(mdp, 5, 1)], atol=1e-10)
    np.testing.assert_allclose(F[_cell(mdp, 1, 6)], F[_cell(mdp, 5, 6)], atol=1e-10)


def test_thesis_finding_graphwave_fits_values_poorly():
    # The thesis (Fig 4.8, §4.3.2) finds GraphWave poor at every d on the two-room.  We
    # measure it far behind PVFs at every d, and, at d = 40, behind random features too:
    # structurally equivalent states share features, so its rank saturates below d.
    # (At d <= 20 it is slightly ahead of random features on this measure.)
    mdp = rlcore.load_env("two-room")
    V = rlcore.state_values(mdp, "random")
    for d in (10, 20, 40):
        gw = least_squares_fit(compute_features(mdp, FeatureSpec.of("graphwave", d)), V).mse
        pvf = least_squares_fit(compute_features(mdp, FeatureSpec.of("pvf", d)), V).mse
        assert gw > 2 * pvf
    F = compute_features(mdp, FeatureSpec.of("graphwave", 40))
    random_mse = np.mean([least_squares_fit(compute_features(mdp, FeatureSpec.of("random", 40, seed)), V).mse
                          for seed in range(5)])
    assert least_squares_fit(F, V).mse > random_mse
    assert np.linalg.matrix_rank(F) < 40


def test_same_seed_same_features_on_the_estimated_graph():
    mdp = rlcore.load_env("two-room-small")
    spec = FeatureSpec.of("graphwave", 6, seed=3, graph="estimated", sample_walks=5, sample_steps=30)
    np.testing.assert_array_equal(compute_features(mdp, spec), compute_features(mdp, spec))
    other = FeatureSpec.of("graphwave", 6, seed=4, graph="estimated", sample_walks=5, sample_steps=30)
    assert not np.array_equal(compute_features(mdp, spec), compute_features(mdp, other))


def test_bad_input():
    mdp = rlcore.load_env("two-room-small")
    with pytest.raises(InputError, match="even"):
        compute_features(mdp, FeatureSpec.of("graphwave", 7))
    with pytest.raises(InputError, match="at most"):
        compute_features(mdp, FeatureSpec.of("graphwave", 2 * mdp.n_states + 2))
    with pytest.raises(InputError):
        FeatureSpec.of("graphwave", 4, t_max=0)
    with pytest.raises(InputError):
        FeatureSpec.of("graphwave", 4, scale=-1)
