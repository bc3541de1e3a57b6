"""struc2vec state features (thesis §4.1.3.2, eq. 4.6; Ribeiro, Saverese & Figueiredo 2017).

1. Rings: ``R_k(u)`` is the set of states exactly ``k`` hops from ``u`` in the (unweighted,
   symmetrised) state graph, ``k = 0, 1, ..., K`` (``R_0(u) = {u}``); ``s(R_k(u))`` is the
   ordered sequence of their degrees (numbers of neighbours).
2. Structural distance (eq. 4.6): ``f_k(u, v) = f_{k-1}(u, v) + DTW(s(R_k(u)), s(R_k(v)))``
   with ``f_{-1} = 0`` (the thesis's ``w_0 = 0``), defined while both rings are non-empty.
   DTW uses the element cost ``(max(a, b) + c) / (min(a, b) + c) - 1`` (``cost_offset`` c:
   0 in the paper's formula, 0.5 in its reference code, the default).  Two readings of
   the sequences (``distance``):

   * ``"plain"`` (default): DTW on the ordered degree sequences themselves, element by
     element, as eq. 4.6's text says ("the ordered degree sequences ... computed via
     dynamic time warping") and as the reference code runs by default (OPT1 = False);
   * ``"compressed"``: OPT1 of the paper: each sequence compressed to ``(degree, count)``
     pairs, the cost of matching two pairs the element cost times
     ``max(count_a, count_b)``.  A speed-up, not the same distance: on four-room's
     ground-truth graph 24,157 of the 37,492 finite ``f_k(u, v)`` (``u < v``, ``k = 0..6``)
     differ (none at ``k = 0``, 2,288 of 5,356 at ``k = 1``), by up to 13.3 (``c = 0``).

   Identical rings give 0 under both.
3. Multilayer graph: layer ``k`` joins every pair with ``f_k`` defined by an edge of weight
   ``exp(-f_k(u, v))``; ``u_k`` links up to ``u_{k+1}`` with weight ``log(Gamma_k(u) + e)``,
   ``Gamma_k(u)`` the number of ``u``'s layer-``k`` edges heavier than the layer's mean
   edge weight, and down to ``u_{k-1}`` with weight 1.
4. Walks start in layer 0; at each step the walker, with probability ``stay`` (0.3 in the
   paper's code), moves inside its layer to ``v`` with probability proportional to
   ``exp(-f_k(u, v))`` and records ``v``; otherwise it moves up or down a layer in
   proportion to those weights (down from layer 0 and up past the last layer in which
   ``u`` has an edge leave it where it is) and records nothing.  ``walk_length`` counts
   recorded states.  Then skip-gram (:mod:`rlcore.skipgram`), as node2vec.

Choices: every pair of states is compared (no OPT2 candidate lists: the mazes of the
thesis are small, and OPT2 picks candidates by degree alone, which on grid mazes, where
most states have degree 4, would be arbitrary); OPT3 caps the layers at ``K = layers``
(default 6, fewer when the graph's diameter is smaller).  Graph size is capped at
``MAX_STATES`` connected states.  Walk defaults are the paper code's: 10 walks of 80
states per state, window 10, 5 epochs.  States without edges (unvisited on the estimated
graph) take no part and get zero feature rows.  Edge weights of the state graph are
ignored: the method's degree sequences count neighbours.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..errors import InputError
from ..mdp import FiniteMDP
from ..sampling import Transitions
from ..skipgram import skipgram_embedding
from .common import GRAPH_PARAMS, state_graph
from .registry import Method, Param, register

sp = lazy.module("scipy.sparse")
shortest_path = lazy.function("scipy.sparse.csgraph", "shortest_path")

#: Largest number of connected states struc2vec accepts (all pairs, every layer: memory ~ K |S|^2).
MAX_STATES = 1000
#: Pairs whose DTW tables are filled at once.
PAIR_CHUNK = 1 << 16


def compressed_rings(hops: np.ndarray, degree: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """OPT1 sequences of ring ``k``: ``counts[u, j]`` states of the ``j``-th smallest degree ``values[j]``."""
    values, column = np.unique(degree, return_inverse=True)
    onehot = np.zeros((degree.size, values.size))
    onehot[np.arange(degree.size), column] = 1.0
    return values.astype(float), (hops == k).astype(float) @ onehot


def plain_rings(hops: np.ndarray, degree: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ordered degree sequence of ring ``k`` of every state, padded with zeros:
    ``(degrees, counts = 1, lengths)`` in the layout :func:`dtw_compressed` reads."""
    ring = hops == k
    length = ring.sum(axis=1)
    width = max(int(length.max()), 1)
    # Ring members first, sorted by degree; padding (degree 0) after them.
    keyed = np.where(ring, degree[None, :], np.inf)
    deg = np.sort(keyed, axis=1)[:, :width]
    present = np.isfinite(deg)
    return np.where(present, deg, 0.0), present.astype(float), length


def dtw_compressed(deg_a: np.ndarray, cnt_a: np.ndarray, len_a: np.ndarray,
                   deg_b: np.ndarray, cnt_b: np.ndarray, len_b: np.ndarray, cost_offset: float = 0.0) -> np.ndarray:
    """DTW distances of many pairs of compressed sequences at once.

    Row ``i`` of ``deg_a`` / ``cnt_a`` holds sequence ``a_i`` padded to a common width, of true
    length ``len_a[i] >= 1`` (same for ``b``).  ``D[i, j] = c(i, j) + min(D[i-1, j], D[i, j-1],
    D[i-1, j-1])`` with ``c = ((max + o)/(min + o) - 1) * max(count)`` (``o = cost_offset``); the
    answer is ``D[len_a - 1, len_b - 1]`` (padding never feeds a cell the answer depends on).
    Plain sequences are the case ``count = 1`` (:func:`plain_rings`).
    """
    P, Ma = deg_a.shape
    Mb = deg_b.shape[1]
    big, small = np.maximum(deg_a[:, :, None], deg_b[:, None, :]), np.minimum(deg_a[:, :, None], deg_b[:, None, :])
    with np.errstate(divide="ignore", invalid="ignore"):
        cost = np.where(small > 0, (big + cost_offset) / (small + cost_offset) - 1.0, 0.0) \
            * np.maximum(cnt_a[:, :, None], cnt_b[:, None, :])
    D = np.empty((P, Ma, Mb))
    D[:, 0, 0] = cost[:, 0, 0]
    for j in range(1, Mb):
        D[:, 0, j] = cost[:, 0, j] + D[:, 0, j - 1]
    for i in range(1, Ma):
        D[:, i, 0] = cost[:, i, 0] + D[:, i - 1, 0]
        for j in range(1, Mb):
            D[:, i, j] = cost[:, i, j] + np.minimum(np.minimum(D[:, i - 1, j], D[:, i, j - 1]), D[:, i - 1, j - 1])
    return D[np.arange(P), len_a - 1, len_b - 1]


def _packed(values: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each row's non-zero ``(degree, count)`` pairs moved to the front, in degree order."""
    present = counts > 0
    length = present.sum(axis=1)
    order = np.argsort(~present, axis=1, kind="stable")
    deg = np.where(np.take_along_axis(present, order, 1), values[order], 0.0)
    cnt = np.take_along_axis(counts, order, 1)
    width = max(int(length.max()), 1)
    return deg[:, :width], cnt[:, :width], length


DISTANCES = ("plain", "compressed")


def structural_distances(adjacency: sp.spmatrix, layers: int, distance: str = "compressed",
                         cost_offset: float = 0.0) -> np.ndarray:
    """``f_k(u, v)`` for ``k = 0..K``: array ``(K + 1) x n x n``, ``inf`` where undefined (and on the diagonal).

    ``distance``: DTW on the ``"plain"`` ordered degree sequences or on their OPT1
    ``"compressed"`` form (module docstring); ``cost_offset`` the element cost's ``c``.
    """
    if distance not in DISTANCES:
        raise InputError(f"The struc2vec distance must be one of {', '.join(DISTANCES)}; got {distance!r}.")
    B = sp.csr_matrix(adjacency, dtype=float)
    B = ((B + B.T) > 0).astype(float)
    B.setdiag(0.0)
    B.eliminate_zeros()
    n = B.shape[0]
    hops = shortest_path(B, unweighted=True, directed=False)
    eccentricity = np.where(np.isfinite(hops), hops, -1).max(axis=1)
    K = int(min(layers, eccentricity.max()))
    degree = np.diff(B.indptr)
    i, j = np.triu_indices(n, 1)
    total = np.zeros(i.size)
    f = np.full((K + 1, n, n), np.inf)
    for k in range(K + 1):
        alive = np.minimum(eccentricity[i], eccentricity[j]) >= k
        i, j, total = i[alive], j[alive], total[alive]
        if distance == "plain":
            deg, cnt, length = plain_rings(hops, degree, k)
        else:
            deg, cnt, length = _packed(*compressed_rings(hops, degree, k))
        chunk = max(1, PAIR_CHUNK * 16 // max(deg.shape[1] ** 2, 16))       # DTW tables of bounded size
        for lo in range(0, i.size, chunk):
            a, b = i[lo:lo + chunk], j[lo:lo + chunk]
            total[lo:lo + a.size] += dtw_compressed(deg[a], cnt[a], length[a], deg[b], cnt[b], length[b],
                                                    cost_offset)
        f[k, i, j] = f[k, j, i] = total
    return f


def multilayer_walks(f: np.ndarray, num_walks: int, walk_length: int, stay: float,
                     rng: np.random.Generator) -> np.ndarray:
    """Walks on the multilayer graph of ``f`` (module docstring, step 4), all walkers at once."""
    K1, n, _ = f.shape
    weight = np.exp(-f)  # exp(-inf) = 0: no edge
    has_edge = weight > 0
    n_edges = has_edge.sum(axis=(1, 2))
    mean = weight.sum(axis=(1, 2)) / np.maximum(n_edges, 1)
    gamma = (weight > mean[:, None, None]).sum(axis=2)
    up = np.log(gamma + np.e)
    p_up = up / (up + 1.0)
    present = has_edge.any(axis=2)
    can_up = np.zeros_like(present)
    can_up[:-1] = present[1:]
    # Row r = k * n + u of `cum` is r + the cumulative transition law of u in layer k: one
    # global sorted array, so a single searchsorted serves every walker.
    row_sum = weight.sum(axis=2, keepdims=True)
    cum = np.cumsum(np.divide(weight, row_sum, out=np.zeros_like(weight), where=row_sum > 0), axis=2)
    cum[..., -1] = 1.0
    cum = (cum + np.arange(K1 * n).reshape(K1, n, 1)).ravel()

    starts = np.concatenate([rng.permutation(n) for _ in range(num_walks)])
    walks = np.empty((starts.size, walk_length), dtype=np.int64)
    walks[:, 0] = starts
    node, layer = starts.copy(), np.zeros_like(starts)
    filled = np.ones(starts.size, dtype=np.int64)
    active = np.flatnonzero(filled < walk_length)
    while active.size:
        v, k = node[active], layer[active]
        move = rng.random(active.size) < stay
        mv, rows = active[move], k[move] * n + v[move]
        pos = np.searchsorted(cum, rows + rng.random(mv.size), side="right")
        node[mv] = np.clip(pos - rows * n, 0, n - 1)
        walks[mv, filled[mv]] = node[mv]
        filled[mv] += 1
        sw, ks, vs = active[~move], k[~move], v[~move]
        going_up = rng.random(sw.size) < p_up[ks, vs]
        layer[sw] = np.where(going_up, np.where(can_up[ks, vs], ks + 1, ks), np.maximum(ks - 1, 0))
        active = active[filled[active] < walk_length]
    return walks


def struc2vec_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict,
                       data: Transitions | None = None) -> np.ndarray:
    """Skip-gram embeddings of multilayer structural walks; zero rows for isolated states."""
    W = sp.csr_matrix(state_graph(mdp, params, rng, data))
    connected = np.flatnonzero(np.diff(((W + W.T) > 0).tocsr().indptr) > 0)
    if connected.size > MAX_STATES:
        raise InputError(f"struc2vec compares every pair of states and handles at most {MAX_STATES} "
                         f"connected states; this graph has {connected.size}.")
    features = np.zeros((mdp.n_states, dim))
    if connected.size < 2:
        return features
    f = structural_distances(W[connected][:, connected], params["layers"], params["distance"], params["cost_offset"])
    walks = multilayer_walks(f, params["num_walks"], params["walk_length"], params["stay"], rng)
    features[connected] = skipgram_embedding(walks, connected.size, dim, params["window"],
                                             params["epochs"], params["negative"], rng)
    return features


STRUC2VEC = register(Method(
    name="struc2vec",
    label="struc2vec",
    description="Skip-gram embeddings of walks on a multilayer graph of structural (degree-sequence "
                "DTW) similarity (§4.1.3.2, eq. 4.6).",
    build=struc2vec_features,
    uses_data=True,
    params=(
        Param("distance", "plain", "DTW on the plain ordered degree sequences (eq. 4.6's text, the reference "
              "code's default) or on OPT1's compressed (degree, count) pairs.", str, choices=DISTANCES),
        Param("cost_offset", 0.5, "c in the DTW element cost (max + c) / (min + c) - 1 (reference code: 0.5; "
              "the paper's formula: 0).", float, low=0.0, high=1e6),
        Param("layers", 6, "Deepest ring compared, K (OPT3 of struc2vec; capped by the graph's diameter).",
              int, low=0, high=50),
        Param("stay", 0.3, "Probability that a walk step moves inside its layer rather than "
              "switching layer (struc2vec's code: 0.3; at least 0.01, since a walk takes about "
              "walk_length / stay steps).", float, low=0.01, high=1.0),
        Param("num_walks", 10, "Walks started from every state.", int, low=1, high=100),
        Param("walk_length", 80, "States recorded per walk (struc2vec's code: 80).", int, low=1, high=1000),
        Param("window", 10, "Skip-gram context window (struc2vec's code: 10).", int, low=1, high=50),
        Param("epochs", 5, "Passes of skip-gram over the walks (struc2vec's code: 5).", int, low=1, high=100),
        Param("negative", 5, "Negative samples per positive pair.", int, low=1, high=50),
    ) + GRAPH_PARAMS,
))
