"""NetMF: the matrix that node2vec's skip-gram factorises, computed exactly, then a truncated SVD.

Skip-gram with negative sampling (thesis eq. 4.2-4.4, :mod:`rlcore.skipgram`) trained to
its optimum on a corpus of pair counts ``#(i, j)`` sets, for every pair that co-occurs,
(Levy & Goldberg 2014; Qiu et al. 2018, "Network Embedding as Matrix Factorization")

    w_i . c_j = log( #(i, j) / (k #(i) P_n(j)) ),    P_n(j) ~ #(j)^0.75,

with ``k`` negative samples and ``#(i) = sum_j #(i, j)``.  Instead of sampling walks and
training, this method computes the *expected* counts of node2vec's walks exactly from the
second-order chain of eq. 4.5, and factorises

    M = max(log( #(i, j) / (k #(i) P_n(j)) ), 0)       (the shifted positive PMI of NetMF)

by a truncated SVD ``M ~ U_d S_d V_d^T``: the features are ``U_d S_d^(1/2)``.

Exact expected counts.  node2vec's walk is a first-order Markov chain on *edges*: a
walker that just traversed ``e = (t, v)`` moves to ``e' = (v, x)`` with the probability of
eq. 4.5, the matrix ``T`` (``nnz x nnz``, from :meth:`rlcore.walks.WalkGraph.transition_table`).
With ``H`` the edge-to-head-node map (``nnz x n``), ``F`` the first, first-order step from a
start node (``n x nnz``), ``c`` the walks started per node, ``pi_1 = c^T F`` and
``pi_{i+1} = pi_i T`` the expected edge occupancy at position ``i`` of a walk of ``L``
nodes, and ``omega_r = (window - r + 1) / window`` word2vec's dynamic-window weight
(:func:`rlcore.skipgram.window_weights`), the expected count of ``j`` ``r`` steps after ``i`` is

    C_r = diag(c) F T^(r-1) H  +  H^T diag(Pi_r) T^r H,     Pi_r = sum_{i=1}^{L-1-r} pi_i,

and ``#(i, j) = sum_r omega_r (C_r + C_r^T)_ij`` (contexts before and after).  The number of
walks per node scales every count alike and cancels in ``M``, so it is no parameter.
Down-sampling (gensim's ``sample``) is left out: it removes nothing on mazes of more than
about a thousand states, where no state's frequency exceeds 1e-3.

States that start no walk (no edge) get zero rows, as in node2vec.  On the ground-truth
graph only ARPACK's start vector is drawn from the seed's Generator (signs are fixed: each
column's largest entry is positive), so seeds agree up to rotations within subspaces of
tied singular values; on the estimated graph the samples follow the seed too.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..errors import InputError
from ..mdp import FiniteMDP
from ..sampling import Transitions
from ..skipgram import window_weights
from ..walks import WalkGraph
from .common import GRAPH_PARAMS, state_graph
from .node2vec import SKIPGRAM_PARAMS, WALK_PARAMS
from .registry import Method, Param, register

scipy = lazy.module("scipy")
sp = lazy.module("scipy.sparse")
spla = lazy.module("scipy.sparse.linalg")
threadpool_limits = lazy.function("threadpoolctl", "threadpool_limits")

#: Largest state count: the PMI matrix and its SVD are ``n x n``.
MAX_STATES = 6000

NETMF_PARAMS = (
    tuple(p for p in WALK_PARAMS if p.name in ("p", "q", "walk_length"))
    + (Param("window", 3, "Skip-gram context window whose counts are factorised (§5.1: 3).", int,
             low=1, high=20),)
    + tuple(p for p in SKIPGRAM_PARAMS if p.name == "negative")
)


def edge_chain(graph: WalkGraph, p: float, q: float) -> tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix]:
    """``(T, H, F)``: the eq.-4.5 transition matrix between edges, edge -> head node, first step.

    ``T[e, e']`` is the probability that a walker having traversed ``e = (t, v)`` next
    traverses ``e' = (v, x)``; ``F[s, e]`` the first-order probability ``A_sx / sum_y A_sy``.
    """
    n, nnz = graph.n_nodes, graph.indices.size
    head = graph.indices
    if nnz == 0:
        empty = sp.csr_matrix((0, 0))
        return empty, sp.csr_matrix((0, n)), sp.csr_matrix((n, 0))
    cdf = graph.transition_table(p, q)
    D = cdf.shape[1]
    k = np.arange(D)
    valid = k[None, :] < graph.degree[head][:, None]
    prob = np.diff(cdf, axis=1, prepend=0.0)
    source = np.broadcast_to(np.arange(nnz)[:, None], valid.shape)[valid]
    target = (graph.indptr[head][:, None] + k[None, :])[valid]
    T = sp.csr_matrix((prob[valid], (source, target)), shape=(nnz, nnz))
    H = sp.csr_matrix((np.ones(nnz), (np.arange(nnz), head)), shape=(nnz, n))
    rows = np.repeat(np.arange(n), graph.degree)
    first = graph.weights / np.bincount(rows, weights=graph.weights, minlength=n)[rows]
    F = sp.csr_matrix((first, (rows, np.arange(nnz))), shape=(n, nnz))
    return T, H, F


def expected_pair_counts(graph: WalkGraph, starts: np.ndarray, walk_length: int, window: int,
                         p: float, q: float) -> tuple[sp.csr_matrix, np.ndarray]:
    """Expected skip-gram pair counts ``#(i, j)`` (sparse, symmetric) and token counts of one walk
    of ``walk_length`` nodes from every node in ``starts`` (the formula of the module docstring)."""
    n = graph.n_nodes
    c = np.bincount(np.asarray(starts, dtype=np.int64), minlength=n).astype(float)
    T, H, F = edge_chain(graph, p, q)
    steps = walk_length - 1
    # Edge occupancy pi_i at positions i = 1..L-1 (expected walkers that just traversed e).
    occupancy = []
    pi = F.T @ c
    for _ in range(steps):
        occupancy.append(pi)
        pi = T.T @ pi
    tokens = c + sum((H.T @ o for o in occupancy), np.zeros(n))
    counts = sp.csr_matrix((n, n))
    left_start = sp.csr_matrix(sp.diags(c) @ F)
    reach = H  # T^(r-1) H, then T^r H
    for r, weight in enumerate(window_weights(window)[:steps], start=1):
        later = T @ reach
        tail = sum(occupancy[: steps - r], np.zeros(T.shape[0]))
        C_r = left_start @ reach + sp.csr_matrix(H.T @ sp.diags(tail)) @ later
        counts = counts + weight * C_r
        reach = sp.csr_matrix(later)
    counts = sp.csr_matrix(counts + counts.T)
    counts.eliminate_zeros()
    return counts, tokens


def shifted_ppmi(counts: sp.csr_matrix, tokens: np.ndarray, negative: int) -> sp.csr_matrix:
    """``max(log(#(i, j) / (k #(i) P_n(j))), 0)`` with ``P_n ~ tokens^0.75``; 0 where ``#(i, j) = 0``."""
    C = sp.coo_matrix(counts)
    row = np.asarray(counts.sum(axis=1)).ravel()
    noise = tokens ** 0.75
    noise = noise / noise.sum()
    value = np.maximum(np.log(C.data / (negative * row[C.row] * noise[C.col])), 0.0)
    M = sp.csr_matrix((value, (C.row, C.col)), shape=C.shape)
    M.eliminate_zeros()
    return M


def truncated_svd_features(M: sp.csr_matrix, dim: int, rng: np.random.Generator) -> np.ndarray:
    """``U_d S_d^(1/2)`` of the top ``dim`` singular triplets of ``M``, signs fixed (largest entry > 0).

    One BLAS thread: ARPACK's many small products slow down by an order of magnitude when
    OpenBLAS threads contend for busy cores, and one thread's results are the same on any machine.
    """
    with threadpool_limits(limits=1):
        return _truncated_svd_features(M, dim, rng)


def _truncated_svd_features(M: sp.csr_matrix, dim: int, rng: np.random.Generator) -> np.ndarray:
    n = M.shape[0]
    U = None
    if dim < n // 3:
        try:  # ARPACK from a start vector drawn from the Generator: deterministic
            U, s, _ = spla.svds(M, k=dim, v0=rng.standard_normal(n), solver="arpack")
            order = np.argsort(-s)
            U, s = U[:, order], s[order]
        except spla.ArpackError:  # e.g. a matrix of rank far below dim: the dense SVD is exact
            U = None
    if U is None:
        U, s, _ = scipy.linalg.svd(M.toarray(), full_matrices=False)
        U, s = U[:, :dim], s[:dim]
    peak = U[np.argmax(np.abs(U), axis=0), np.arange(U.shape[1])]
    U = U * np.where(peak < 0, -1.0, 1.0)
    return U * np.sqrt(np.maximum(s, 0.0))


def netmf_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict,
                   data: Transitions | None = None) -> np.ndarray:
    """Truncated SVD of the exact shifted PPMI of node2vec's walk co-occurrences; zero rows for isolated states."""
    if mdp.n_states > MAX_STATES:
        raise InputError(f"NetMF builds an n x n matrix: at most {MAX_STATES} states, got {mdp.n_states}.")
    W = state_graph(mdp, params, rng, data)
    connected = np.flatnonzero(np.diff(W.tocsr().indptr) > 0)
    features = np.zeros((mdp.n_states, dim))
    if connected.size == 0:
        return features
    graph = WalkGraph.from_adjacency(W)
    counts, tokens = expected_pair_counts(graph, connected, params["walk_length"], params["window"],
                                          params["p"], params["q"])
    if counts.nnz == 0:  # walks of one node: no pairs, nothing to factorise
        return features
    M = shifted_ppmi(counts[connected][:, connected], tokens[connected], params["negative"])
    width = min(dim, connected.size)
    features[connected, :width] = truncated_svd_features(M, width, rng)
    return features


NETMF = register(Method(
    name="netmf",
    label="NetMF (node2vec's matrix)",
    description="The shifted PPMI matrix that node2vec's skip-gram factorises, computed exactly from "
                "the eq.-4.5 walk, then a truncated SVD (Qiu et al. 2018).",
    build=netmf_features,
    uses_data=True,
    nested=True,  # the top-d singular triplets are the first d of the top D
    params=NETMF_PARAMS + GRAPH_PARAMS,
))
