"""struc2vec: DTW on compressed degree sequences, eq. 4.6 distances, multilayer walks, features."""

import networkx as nx
import numpy as np
import pytest

from rlcore.approximation import least_squares_fit
from rlcore.environments import load_env
from rlcore.errors import InputError
from rlcore.representations import FeatureSpec, compute_features
from rlcore.representations.struc2vec import dtw_compressed, multilayer_walks, structural_distances
from rlcore.solvers import state_values


def reference_dtw(a, b):
    """Textbook O(len a * len b) DTW on (degree, count) pairs, one pair of sequences."""
    D = np.full((len(a) + 1, len(b) + 1), np.inf)
    D[0, 0] = 0.0
    for i, (da, ca) in enumerate(a, 1):
        for j, (db, cb) in enumerate(b, 1):
            cost = (max(da, db) / min(da, db) - 1) * max(ca, cb)
            D[i, j] = cost + min(D[i - 1, j], D[i, j - 1], D[i - 1, j - 1])
    return D[-1, -1]


def pad(seqs, width):
    deg = np.zeros((len(seqs), width)); cnt = np.zeros((len(seqs), width))
    for r, s in enumerate(seqs):
        deg[r, :len(s)] = [d for d, _ in s]; cnt[r, :len(s)] = [c for _, c in s]
    return deg, cnt, np.array([len(s) for s in seqs])


def test_dtw_hand_values_and_agreement_with_a_textbook_dtw():
    # (2,3) vs (2,1),(4,2): cost 0 then (4/2 - 1) * max(3, 2) = 3.
    assert dtw_compressed(*pad([[(2, 3)]], 1), *pad([[(2, 1), (4, 2)]], 2))[0] == 3.0
    rng = np.random.default_rng(0)
    seqs_a, seqs_b = [], []
    for _ in range(200):
        for seqs in (seqs_a, seqs_b):
            k = rng.integers(1, 5)
            seqs.append(list(zip(np.sort(rng.choice(np.arange(1, 9), k, replace=False)), rng.integers(1, 6, k))))
    ours = dtw_compressed(*pad(seqs_a, 4), *pad(seqs_b, 4))
    assert np.allclose(ours, [reference_dtw(a, b) for a, b in zip(seqs_a, seqs_b)])


def test_path_distances_by_hand():
    # Path 0-1-2, degrees 1, 2, 1.  f_0(0, 1) = 2/1 - 1 = 1; ring 1: [2] vs two 1s -> 1 * 2, so f_1 = 3.
    f = structural_distances(nx.to_scipy_sparse_array(nx.path_graph(3)), layers=5)
    assert f.shape == (3, 3, 3)  # layers capped by the diameter, 2
    assert f[0, 0, 1] == 1.0 and f[1, 0, 1] == 3.0
    assert np.isinf(f[2, 0, 1])  # node 1 has no ring at distance 2
    assert f[0, 0, 2] == f[1, 0, 2] == f[2, 0, 2] == 0.0
    assert np.all(np.isinf(f[:, [0, 1, 2], [0, 1, 2]]))


@pytest.mark.parametrize("graph", [nx.cycle_graph(9), nx.hypercube_graph(3)])
def test_vertex_transitive_graphs_have_zero_structural_distance(graph):
    f = structural_distances(nx.to_scipy_sparse_array(graph), layers=4)
    off = ~np.eye(graph.number_of_nodes(), dtype=bool)
    assert np.all(f[:, off][np.isfinite(f[:, off])] == 0.0)
    assert np.isfinite(f[0][off]).all()


def test_symmetric_corners_of_a_grid_are_at_distance_zero_and_differ_from_the_centre():
    grid = nx.grid_2d_graph(5, 5)
    index = {v: i for i, v in enumerate(grid.nodes())}
    f = structural_distances(nx.to_scipy_sparse_array(grid), layers=4)
    corners = [index[c] for c in [(0, 0), (0, 4), (4, 0), (4, 4)]]
    for a in corners[1:]:
        assert np.all(f[:, corners[0], a] == 0.0)
    assert f[0, corners[0], index[(2, 2)]] > 0


def test_multilayer_walks_are_deterministic_and_stay_in_the_graph():
    f = structural_distances(nx.to_scipy_sparse_array(nx.grid_2d_graph(4, 4)), layers=3)
    a = multilayer_walks(f, 3, 12, 0.3, np.random.default_rng(0))
    b = multilayer_walks(f, 3, 12, 0.3, np.random.default_rng(0))
    assert a.shape == (48, 12) and np.array_equal(a, b)
    assert a.min() >= 0 and a.max() < 16
    assert not np.any(a[:, 1:] == a[:, :-1])  # no self-loops in a layer


def test_in_layer_moves_prefer_structurally_similar_nodes():
    # A star: the leaves are equivalent, the hub is not; from a leaf, walks go to leaves.
    f = structural_distances(nx.to_scipy_sparse_array(nx.star_graph(6)), layers=2)
    walks = multilayer_walks(f, 20, 10, 1.0, np.random.default_rng(0))
    from_leaf = walks[:, 1:][walks[:, :-1] != 0]
    assert np.mean(from_leaf != 0) > 0.9


def test_same_seed_same_features_and_better_fit_than_random():
    mdp = load_env("obstacle-room")
    V = state_values(mdp, "random")
    d = mdp.n_states // 2
    a = compute_features(mdp, FeatureSpec.of("struc2vec", d, seed=1))
    b = compute_features(mdp, FeatureSpec.of("struc2vec", d, seed=1))
    assert np.array_equal(a, b)
    random = least_squares_fit(compute_features(mdp, FeatureSpec.of("random", d, seed=1)), V).mse
    assert least_squares_fit(a, V).mse < 0.75 * random


def test_isolated_states_get_zero_rows_and_large_graphs_are_refused():
    mdp = load_env("four-room")
    spec = FeatureSpec.of("struc2vec", 4, seed=0, graph="estimated", sample_walks=1, sample_steps=15,
                          walk_length=10, epochs=1)
    F = compute_features(mdp, spec)
    zero = np.all(F == 0, axis=1)
    assert 0 < zero.sum() < mdp.n_states - 1
    with pytest.raises(InputError):
        compute_features(load_env("three-room"), FeatureSpec.of("struc2vec", 4))


def test_plain_sequence_dtw_by_hand_and_against_compressed():
    """[1, 2, 4] vs [2, 2], cost max/min - 1: costs rows (1, 1), (0, 0), (1, 1); the cheapest warping
    path 1 -> 0 -> 1 (matching 2 with both 2s) gives 2.  OPT1 compresses [2, 2] to (2, x2):
    costs 2, 0, 2 along one column, 4.  With c = 0.5: 2/3 + 0 + 0.8 = 1.4667."""
    from rlcore.representations.struc2vec import plain_rings
    plain = lambda *seqs: pad([[(d, 1) for d in s] for s in seqs], max(map(len, seqs)))
    a, b = plain([1, 2, 4]), plain([2, 2])
    assert dtw_compressed(*a, *b)[0] == 2.0
    assert dtw_compressed(*pad([[(1, 1), (2, 1), (4, 1)]], 3), *pad([[(2, 2)]], 1))[0] == 4.0
    np.testing.assert_allclose(dtw_compressed(*a, *b, cost_offset=0.5)[0], 2 / 3 + 0.8)
    # plain_rings builds the sorted, padded sequences: star 0-(1, 2, 3) with a tail 3-4.
    g = nx.Graph([(0, 1), (0, 2), (0, 3), (3, 4)])
    hops = nx.floyd_warshall_numpy(g, nodelist=range(5))
    deg, cnt, length = plain_rings(hops, np.array([3, 1, 1, 2, 1]), 1)
    np.testing.assert_array_equal(deg[0], [1, 1, 2]) and np.testing.assert_array_equal(length, [3, 1, 1, 2, 1])
    np.testing.assert_array_equal(deg[3], [1, 3, 0]) and np.testing.assert_array_equal(cnt[3], [1, 1, 0])
    # In a graph: f_1(0, 3) plain = DTW([1, 1, 2], [1, 3]) = 0 + 0 + (3/2 - 1) = 0.5 (+ f_0 = 3/2 - 1).
    f = structural_distances(nx.to_scipy_sparse_array(g, nodelist=range(5)), 1, "plain")
    assert f[1, 0, 3] == 0.5 + 0.5
    with pytest.raises(InputError, match="distance"):
        structural_distances(nx.to_scipy_sparse_array(g), 1, "opt2")
