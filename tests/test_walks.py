"""node2vec walks (eq. 4.5): transition law, edges only, determinism, dead ends, the CLI."""

import json

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.stats import chisquare

from rlcore.cli import main
from rlcore.environments import load_env
from rlcore.errors import InputError
from rlcore.graphs import ground_truth_graph
from rlcore.walks import WalkGraph, node2vec_walks

# t=0 -- v=1 with a triangle t-v-a (a=2) and two outward neighbours b=3, c=4 of v.
EDGES = {(0, 1): 1.0, (1, 2): 2.0, (0, 2): 1.0, (1, 3): 1.0, (1, 4): 3.0, (3, 4): 1.0}


def small_graph(n=5):
    rows, cols, w = [], [], []
    for (i, j), weight in EDGES.items():
        rows += [i, j]; cols += [j, i]; w += [weight, weight]
    return sp.csr_matrix((w, (rows, cols)), shape=(n, n))


def next_counts(walks, t, v, n):
    """How often each node follows the consecutive pair (t, v) in the walks."""
    prev, cur, nxt = walks[:, :-2].ravel(), walks[:, 1:-1].ravel(), walks[:, 2:].ravel()
    return np.bincount(nxt[(prev == t) & (cur == v)], minlength=n)


def eq45_law(A, t, v, p, q):
    """rho_vx = g_pq(t, x) A_vx, worked out node by node from eq. 4.5."""
    A = A.toarray()
    rho = np.zeros(A.shape[0])
    for x in np.flatnonzero(A[v]):
        g = 1 / p if x == t else (1.0 if A[t, x] > 0 else 1 / q)
        rho[x] = g * A[v, x]
    return rho / rho.sum()


@pytest.mark.parametrize("strategy", ["table", "rejection"])
@pytest.mark.parametrize("p, q", [(0.5, 2.0), (2.0, 0.25), (0.05, 20.0), (1.0, 1.0)])
def test_transition_frequencies_match_eq_4_5(strategy, p, q):
    A = small_graph()
    walks = node2vec_walks(A, 6000, 6, p, q, np.random.default_rng(1), strategy=strategy)
    for t, v in [(0, 1), (2, 1), (3, 1)]:
        counts = next_counts(walks, t, v, 5)
        law = eq45_law(A, t, v, p, q)
        assert counts[law == 0].sum() == 0
        assert counts.sum() > 500
        assert chisquare(counts[law > 0], counts.sum() * law[law > 0]).pvalue > 1e-3


def test_return_distance_one_and_outward_weights_are_one_over_p_one_one_over_q():
    # A node v whose four neighbours weigh 1 and sit at distances 0, 1, 2, 2 from t.
    A = small_graph().tolil()
    A[1, 2] = A[2, 1] = A[1, 4] = A[4, 1] = 1.0
    p, q = 0.5, 4.0
    walks = node2vec_walks(A.tocsr(), 8000, 8, p, q, np.random.default_rng(2))
    counts = next_counts(walks, 0, 1, 5)
    ret, one, out = counts[0], counts[2], counts[3] + counts[4]
    total = ret + one + out
    expected = np.array([1 / p, 1.0, 2 / q]) / (1 / p + 1.0 + 2 / q)
    assert np.allclose(np.array([ret, one, out]) / total, expected, atol=0.02)


def test_first_step_respects_edge_weights():
    A = small_graph()
    walks = node2vec_walks(A, 20000, 2, 1.0, 4.0, np.random.default_rng(3), starts=[1])
    counts = np.bincount(walks[:, 1], minlength=5)
    law = A.toarray()[1] / A.toarray()[1].sum()
    assert chisquare(counts[law > 0], counts.sum() * law[law > 0]).pvalue > 1e-3
    assert counts[1] == 0


def test_equal_weight_rows_step_uniformly_and_the_bias_still_applies():
    # Unit-weight square 0-1-2-3-0 plus the chord 0-2: every row has equal weights.
    A = sp.csr_matrix(square_with_chord())
    assert WalkGraph.from_adjacency(A).uniform_rows
    first = node2vec_walks(A, 20000, 2, 1.0, 1.0, np.random.default_rng(4), starts=[0])[:, 1]
    assert chisquare(np.bincount(first, minlength=4)[1:]).pvalue > 1e-3
    walks = node2vec_walks(A, 4000, 8, 0.5, 3.0, np.random.default_rng(5))
    counts = next_counts(walks, 1, 0, 4)  # from 0 after 1: back to 1, to 2 (next to 1), to 3 (outward)
    law = eq45_law(A, 1, 0, 0.5, 3.0)
    assert chisquare(counts[law > 0], counts.sum() * law[law > 0]).pvalue > 1e-3


def square_with_chord():
    A = np.zeros((4, 4))
    for i, j in [(0, 1), (1, 2), (2, 3), (3, 0), (0, 2)]:
        A[i, j] = A[j, i] = 1.0
    return A


def test_a_graph_without_edges_gives_walks_that_stay_put_and_no_start_gives_no_walk():
    empty = sp.csr_matrix((3, 3))
    walks = node2vec_walks(empty, 2, 4, 0.5, 2.0, np.random.default_rng(0))
    assert np.array_equal(walks, np.repeat(walks[:, :1], 4, axis=1))
    assert node2vec_walks(empty, 2, 4, 0.5, 2.0, np.random.default_rng(0), starts=[]).shape == (0, 4)


@pytest.mark.parametrize("strategy", ["table", "rejection"])
def test_walks_follow_edges_of_the_maze_graph(strategy):
    W = ground_truth_graph(load_env("four-room"))
    walks = node2vec_walks(W, 3, 20, 1.0, 4.0, np.random.default_rng(0), strategy=strategy)
    assert walks.shape == (3 * W.shape[0], 20)
    assert np.all(np.asarray(W[walks[:, :-1].ravel(), walks[:, 1:].ravel()]).ravel() > 0)


def test_each_round_starts_once_from_every_node():
    W = ground_truth_graph(load_env("two-room-small"))
    walks = node2vec_walks(W, 4, 1, 1.0, 1.0, np.random.default_rng(0))
    n = W.shape[0]
    for r in range(4):
        assert sorted(walks[r * n:(r + 1) * n, 0]) == list(range(n))


def test_same_seed_same_walks_other_seed_other_walks():
    W = ground_truth_graph(load_env("four-room"))
    a = node2vec_walks(W, 2, 10, 0.5, 2.0, np.random.default_rng(7))
    b = node2vec_walks(W, 2, 10, 0.5, 2.0, np.random.default_rng(7))
    c = node2vec_walks(W, 2, 10, 0.5, 2.0, np.random.default_rng(8))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_walker_at_an_isolated_node_stays_there():
    A = small_graph(n=6)  # node 5 has no edge
    walks = node2vec_walks(A, 3, 7, 0.5, 2.0, np.random.default_rng(0), starts=[5, 0])
    assert np.all(walks[walks[:, 0] == 5] == 5)
    assert not np.any(walks[walks[:, 0] == 0] == 5)
    assert WalkGraph.from_adjacency(A).dead_ends.tolist() == [5]


@pytest.mark.parametrize("kwargs", [dict(p=0.0), dict(q=-1.0), dict(walk_length=0), dict(num_walks=0),
                                    dict(p=float("nan"))])
def test_bad_parameters_raise_input_error(kwargs):
    args = dict(num_walks=1, walk_length=5, p=1.0, q=1.0) | kwargs
    with pytest.raises(InputError):
        node2vec_walks(small_graph(), rng=np.random.default_rng(0), **args)


def test_cli_walks_prints_states_and_walks_along_grid_edges(capsys):
    assert main(["walks", "--maze", "two-room-small", "--p", "1", "--q", "4",
                 "--num-walks", "2", "--walk-length", "6", "--seed", "5"]) == 0
    out = json.loads(capsys.readouterr().out)
    states = np.array(out["states"])
    walks = np.array(out["walks"])
    assert states.shape == (26, 2) and walks.shape == (52, 6)
    steps = np.abs(states[walks[:, 1:]] - states[walks[:, :-1]]).sum(axis=2)
    assert np.all(steps == 1)
    assert main(["walks", "--maze", "two-room-small", "--p", "1", "--q", "4",
                 "--num-walks", "2", "--walk-length", "6", "--seed", "5"]) == 0
    assert json.loads(capsys.readouterr().out)["walks"] == walks.tolist()


@pytest.mark.parametrize("bad", [["--p", "0"], ["--q", "-2"], ["--walk-length", "0"], ["--num-walks", "0"],
                                 ["--seed", "-1"], ["--p", "abc"]])
def test_cli_walks_bad_input_exits_2(bad, capsys):
    assert main(["walks", "--maze", "two-room-small"] + bad) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and err.count("\n") == 1
