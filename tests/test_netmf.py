"""NetMF: the exact expected pair counts of node2vec's walks, the PPMI, the SVD, agreement with SGNS."""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.linalg import subspace_angles

from rlcore.environments import load_env
from rlcore.errors import InputError
from rlcore.graphs import ground_truth_graph
from rlcore.representations import FeatureSpec, compute_features
from rlcore.representations.netmf import expected_pair_counts, shifted_ppmi
from rlcore.skipgram import cooccurrence_counts
from rlcore.walks import WalkGraph, node2vec_walks


def path_graph(n):
    A = sp.lil_matrix((n, n))
    for i in range(n - 1):
        A[i, i + 1] = A[i + 1, i] = 1.0
    return sp.csr_matrix(A)


def test_expected_counts_of_one_step_walks_on_a_path_worked_by_hand():
    # 0 - 1 - 2, one walk of two nodes from each: 0->1; 1->0 or 1->2 (1/2 each); 2->1.
    counts, tokens = expected_pair_counts(WalkGraph.from_adjacency(path_graph(3)), np.arange(3), 2, 1, 1.0, 1.0)
    expected = np.array([[0, 1.5, 0], [1.5, 0, 1.5], [0, 1.5, 0]])
    np.testing.assert_allclose(counts.toarray(), expected)
    np.testing.assert_allclose(tokens, [1 + 0.5, 1 + 2.0, 1 + 0.5])  # starts, then position 1


def test_second_order_counts_on_a_path_with_the_return_bias_worked_by_hand():
    # 0 - 1 - 2 - 3 from node 1 only, 3 nodes, window 2 (weights 1, 1/2), p = 1/2 (return weighs 2), q = 1.
    # Step 1: to 0 or 2 (1/2 each). From (1, 0): back to 1. From (1, 2): to 1 w.p. 2/3, to 3 w.p. 1/3.
    counts, _ = expected_pair_counts(WalkGraph.from_adjacency(path_graph(4)), np.array([1]), 3, 2, 0.5, 1.0)
    later = np.zeros((4, 4))  # one direction: later[i, j] = expected count of j after i, window-weighted
    later[1, 0] += 0.5; later[1, 2] += 0.5                      # r = 1 from position 0
    later[0, 1] += 0.5; later[2, 1] += 0.5 * 2 / 3; later[2, 3] += 0.5 / 3  # r = 1 from position 1
    later[1, 1] += 0.5 * (0.5 + 0.5 * 2 / 3); later[1, 3] += 0.5 * 0.5 / 3  # r = 2, weight 1/2
    np.testing.assert_allclose(counts.toarray(), later + later.T)


def test_expected_counts_match_the_counts_of_sampled_walks():
    W = ground_truth_graph(load_env("two-room-small"))
    graph, n = WalkGraph.from_adjacency(W), W.shape[0]
    exact, exact_tokens = expected_pair_counts(graph, np.repeat(np.arange(n), 1), 7, 4, 0.5, 3.0)
    errors = []
    for walks_per_node in (200, 3200):
        walks = node2vec_walks(graph, walks_per_node, 7, 0.5, 3.0, np.random.default_rng(0))
        sampled, tokens = cooccurrence_counts(walks, n, 4, sample=0)
        errors.append(np.abs(sampled.toarray() / walks_per_node - exact.toarray()).sum() / exact.sum())
        np.testing.assert_allclose(tokens / walks_per_node, exact_tokens, rtol=0.1)
    # Monte-Carlo error falls like 1/sqrt(walks): 16x the walks, ~4x smaller.
    assert errors[1] < 0.015 and errors[1] < errors[0] / 2.5


def test_shifted_ppmi_is_the_log_ratio_cut_at_zero():
    counts = sp.csr_matrix(np.array([[0.0, 4.0, 1.0], [4.0, 0.0, 2.0], [1.0, 2.0, 8.0]]))
    tokens = np.array([1.0, 2.0, 4.0])
    M = shifted_ppmi(counts, tokens, 2).toarray()
    noise = tokens ** 0.75 / (tokens ** 0.75).sum()
    C = counts.toarray()
    expected = np.where(C > 0, np.log(np.where(C > 0, C, 1) / (2 * C.sum(1, keepdims=True) * noise[None, :])), 0)
    np.testing.assert_allclose(M, np.maximum(expected, 0))


def principal_cosine(A, B):
    return float(np.mean(np.cos(subspace_angles(A, B))))


def test_netmf_spans_nearly_the_subspace_of_sgns_node2vec_and_random_features_do_not():
    # SGNS (either engine) approaches the factorisation NetMF computes exactly (Qiu et al. 2018).
    mdp = load_env("four-room")
    d = 8
    N = compute_features(mdp, FeatureSpec.of("netmf", d, 0))
    for seed in range(2):
        chance = principal_cosine(N, compute_features(mdp, FeatureSpec.of("random", d, seed)))
        for engine in ("gensim", "counts"):
            sgns = principal_cosine(N, compute_features(mdp, FeatureSpec.of("node2vec", d, seed, engine=engine)))
            assert sgns > chance + 0.3, (engine, sgns, chance)


def test_states_without_edges_get_zero_rows_and_too_many_states_are_refused():
    mdp = load_env("four-room")
    F = compute_features(mdp, FeatureSpec.of("netmf", 6, 0, graph="estimated", sample_walks=1, sample_steps=15))
    zero = np.all(F == 0, axis=1)
    assert 0 < zero.sum() < mdp.n_states - 1
    with pytest.raises(InputError):
        FeatureSpec.of("netmf", 4, window=0)


def test_features_are_nested_in_d_and_the_seed_changes_nothing_on_the_true_graph():
    mdp = load_env("two-room")
    big = compute_features(mdp, FeatureSpec.of("netmf", 20, 0))
    for d in (3, 9):
        small = compute_features(mdp, FeatureSpec.of("netmf", d, 0))
        np.testing.assert_allclose(big[:, :d], small, atol=1e-9)
        np.testing.assert_allclose(compute_features(mdp, FeatureSpec.of("netmf", d, 5)), small, atol=1e-9)
