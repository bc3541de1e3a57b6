"""node2vec's second-order biased random walks (thesis §4.1.3.1, eq. 4.5; §5.1, eq. 5.1).

A walk that just traversed edge ``(t, v)`` moves to a neighbour ``x`` of ``v`` with the
unnormalised probability ``rho_vx = g_pq(t, x) * A_vx`` where

    g_pq(t, x) = 1/p  if d_tx = 0   (x = t: return),
                 1    if d_tx = 1   (x is a neighbour of t),
                 1/q  if d_tx = 2   (x moves outward).

The first step of a walk, which has no ``t``, is the first-order weighted step
``P(x | v) = A_vx / sum_y A_vy`` (as in Grover & Leskovec's reference code).
``d_tx = 1`` means that ``A`` has the edge ``(t, x)``; the adjacency is taken as given
(rows are out-edges), so a symmetric ``A`` is an undirected graph.

Conventions (those of the node2vec reference code):

* ``walk_length`` counts nodes, start included: a walk makes ``walk_length - 1`` steps.
* ``num_walks`` rounds; each round starts one walk from every start node, in an order
  shuffled by the Generator (the reference code shuffles the nodes every round).
* A walker at a node without out-edges (an isolated node, e.g. a state the samples of
  an estimated graph never reached) stays there: its walk repeats that node.  This is
  implemented as a unit self-loop on such nodes only.  node2vec's features give
  isolated nodes zero rows (see :mod:`rlcore.representations.node2vec`).

Algorithm: all walkers of a chunk move at once, one vectorised numpy step per position
in the walk, so there is no compiled code and no start-up cost.  Two exact samplers:

* ``"table"`` (default when it fits in memory): a walker's state is the CSR index ``e``
  of the edge ``(t, v)`` it just traversed.  For every edge the cumulative distribution
  of ``rho`` over the ``deg(v)`` slots of row ``v`` is tabulated once per ``(p, q)``
  (padded to the maximum degree ``D``: ``nnz x D`` numbers, PecanPy's "PreComp" idea);
  a step is then a gather of one table row and ``D`` comparisons.  Grid mazes have
  ``D <= 4``.
* ``"rejection"`` (graphs whose table would be too large): propose ``x`` from the
  first-order distribution (an O(log E) search in the cumulative edge weights, or an
  O(1) slot pick where every row has equal weights) and accept it with probability
  ``g_pq(t, x) / max(1/p, 1, 1/q)`` (KnightKing, Yang et al. 2019); ``d_tx = 1`` is a
  binary search for the key ``t * n + x`` among the sorted edge keys.  Walkers still
  rejected after ``REJECTION_ROUNDS`` proposals (extreme p or q) draw exactly by
  scanning the CSR rows of their nodes, which keeps the law exact and bounds the work.

For ``p = q = 1`` both reduce to the first-order walk.  Same Generator state, same
walks: the chunk size is a constant, not a machine setting.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _lazy as lazy
from .errors import InputError

sp = lazy.module("scipy.sparse")

#: Walkers moved together; bounds memory and keeps the per-step arrays in cache.
CHUNK = 1 << 16
#: Rejection rounds before the remaining walkers switch to the exact CSR scan.
REJECTION_ROUNDS = 4
#: Largest transition table (``nnz x max degree`` entries, 8 bytes each) the table sampler builds.
TABLE_LIMIT = 1 << 23
STRATEGIES = ("auto", "table", "rejection")


@dataclass(frozen=True, eq=False)
class WalkGraph:
    """A weighted adjacency prepared for vectorised sampling (CSR arrays, cumulative weights)."""

    indptr: np.ndarray
    indices: np.ndarray
    weights: np.ndarray
    cumulative: np.ndarray  # cumulative[k] = sum of weights[:k], length nnz + 1
    degree: np.ndarray  # out-edges of each node (>= 1: dead ends carry a self-loop)
    edge_keys: np.ndarray  # row * n + col, sorted
    uniform_rows: bool  # every row's weights are equal: an O(1) proposal suffices
    dead_ends: np.ndarray  # nodes that had no out-edges
    _tables: dict = field(default_factory=dict, repr=False)

    @property
    def n_nodes(self) -> int:
        return self.indptr.size - 1

    @classmethod
    def from_adjacency(cls, adjacency: sp.spmatrix) -> "WalkGraph":
        A = sp.csr_matrix(adjacency, dtype=float, copy=True)
        if A.ndim != 2 or A.shape[0] != A.shape[1]:
            raise InputError(f"The adjacency matrix must be square, got shape {A.shape}.")
        if A.nnz and (not np.all(np.isfinite(A.data)) or A.data.min() < 0):
            raise InputError("Edge weights must be finite and non-negative.")
        A.eliminate_zeros()
        n = A.shape[0]
        dead = np.flatnonzero(np.diff(A.indptr) == 0)
        if dead.size:
            A = sp.csr_matrix(A + sp.csr_matrix((np.ones(dead.size), (dead, dead)), shape=(n, n)))
        A.sort_indices()
        indptr = A.indptr.astype(np.int64)
        degree = np.diff(indptr)
        rows = np.repeat(np.arange(n, dtype=np.int64), degree)
        return cls(
            indptr=indptr,
            indices=A.indices.astype(np.int64),
            weights=A.data,
            cumulative=np.concatenate([[0.0], np.cumsum(A.data)]),
            degree=degree,
            edge_keys=rows * n + A.indices,
            uniform_rows=bool(np.array_equal(A.data[np.repeat(indptr[:-1], degree)], A.data)),
            dead_ends=dead,
        )

    def first_order_edge(self, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        """CSR index of an out-edge of each ``v``, drawn with probability ``A_vx / sum_y A_vy``."""
        start, deg = self.indptr[v], self.degree[v]
        if self.uniform_rows:
            slot = start + (u * deg).astype(np.int64)
        else:
            low = self.cumulative[start]
            target = low + u * (self.cumulative[start + deg] - low)
            slot = np.searchsorted(self.cumulative, target, side="right") - 1
        # Rounding can land one outside the row; clip back into it.
        return np.clip(slot, start, start + deg - 1)

    def has_edge(self, t: np.ndarray, x: np.ndarray) -> np.ndarray:
        """Whether ``A_tx > 0``, elementwise."""
        keys = t * self.n_nodes + x
        pos = np.minimum(np.searchsorted(self.edge_keys, keys), self.edge_keys.size - 1)
        return self.edge_keys[pos] == keys

    def bias(self, t: np.ndarray, x: np.ndarray, p: float, q: float) -> np.ndarray:
        """``g_pq(t, x)`` of eq. 4.5."""
        return np.where(x == t, 1.0 / p, np.where(self.has_edge(t, x), 1.0, 1.0 / q))

    def table_size(self) -> int:
        return int(self.indices.size * self.degree.max())

    def transition_table(self, p: float, q: float) -> np.ndarray:
        """``cdf[e, k]``: cumulative ``rho`` over the first ``k + 1`` out-edges of ``v`` after edge ``e = (t, v)``.

        Columns at and beyond ``deg(v) - 1`` hold 1, so counting ``u > cdf[e]`` gives a slot in the row.
        """
        key = (p, q)
        if key not in self._tables:
            D = int(self.degree.max())
            t = np.repeat(np.arange(self.n_nodes, dtype=np.int64), self.degree)
            v = self.indices
            k = np.arange(D)
            valid = k[None, :] < self.degree[v][:, None]
            slot = np.where(valid, self.indptr[v][:, None] + k[None, :], 0)
            rho = np.where(valid, self.weights[slot], 0.0)
            rho[valid] *= self.bias(np.broadcast_to(t[:, None], slot.shape)[valid], self.indices[slot[valid]], p, q)
            cdf = np.cumsum(rho, axis=1)
            cdf /= cdf[:, -1:]
            cdf[k[None, :] >= self.degree[v][:, None] - 1] = 1.0
            self._tables[key] = cdf
        return self._tables[key]


def check_walk_params(p: float, q: float, num_walks: int, walk_length: int) -> None:
    """InputError unless ``p, q > 0`` and ``num_walks, walk_length >= 1``."""
    for name, value in (("p", p), ("q", q)):
        if not (np.isfinite(value) and value > 0):
            raise InputError(f"{name} must be a positive number, got {value}.")
    for name, value in (("num_walks", num_walks), ("walk_length", walk_length)):
        if int(value) != value or value < 1:
            raise InputError(f"{name} must be a whole number of at least 1, got {value}.")


def _exact_scan(graph: WalkGraph, t: np.ndarray, v: np.ndarray, u: np.ndarray, p: float, q: float) -> np.ndarray:
    """Next nodes drawn from ``rho_vx = g_pq(t, x) A_vx`` by scanning the CSR rows of ``v``."""
    deg = graph.degree[v]
    ends = np.cumsum(deg)
    owner = np.repeat(np.arange(v.size), deg)
    slot = np.repeat(graph.indptr[v] - (ends - deg), deg) + np.arange(ends[-1])
    x = graph.indices[slot]
    cum = np.concatenate([[0.0], np.cumsum(graph.weights[slot] * graph.bias(t[owner], x, p, q))])
    low = cum[ends - deg]
    pick = np.searchsorted(cum, low + u * (cum[ends] - low), side="right") - 1
    return x[np.clip(pick, ends - deg, ends - 1)]


def _rejection_step(graph: WalkGraph, t: np.ndarray, v: np.ndarray, p: float, q: float,
                    rng: np.random.Generator) -> np.ndarray:
    """One biased step of every walker at ``v`` having come from ``t`` (rejection, then exact scan)."""
    top = max(1.0 / p, 1.0, 1.0 / q)
    nxt = np.empty_like(v)
    pending = np.arange(v.size)
    for _ in range(REJECTION_ROUNDS):
        tp = t[pending]
        x = graph.indices[graph.first_order_edge(v[pending], rng.random(pending.size))]
        accept = rng.random(pending.size) * top < graph.bias(tp, x, p, q)
        nxt[pending[accept]] = x[accept]
        pending = pending[~accept]
        if pending.size == 0:
            return nxt
    nxt[pending] = _exact_scan(graph, t[pending], v[pending], rng.random(pending.size), p, q)
    return nxt


def _chunk_by_rejection(graph, rows, p, q, rng):
    first_order = p == 1.0 and q == 1.0
    for j in range(1, rows.shape[0]):
        if first_order or j == 1:
            rows[j] = graph.indices[graph.first_order_edge(rows[j - 1], rng.random(rows.shape[1]))]
        else:
            rows[j] = _rejection_step(graph, rows[j - 2], rows[j - 1], p, q, rng)


def _chunk_by_table(graph, rows, p, q, rng):
    cdf = graph.transition_table(p, q)
    edge = graph.first_order_edge(rows[0], rng.random(rows.shape[1]))
    rows[1] = graph.indices[edge]
    for j in range(2, rows.shape[0]):
        u = rng.random(rows.shape[1])
        cdf_rows = cdf.take(edge, axis=0)
        # slot = #{k : u > cdf[e, k]}; the last column is 1 and never counts.
        slot = (u > cdf_rows[:, 0]).astype(np.int64)
        for k in range(1, cdf.shape[1] - 1):
            slot += u > cdf_rows[:, k]
        edge = graph.indptr[rows[j - 1]] + slot
        rows[j] = graph.indices[edge]


def walks_from(graph: WalkGraph, starts: np.ndarray, walk_length: int, p: float, q: float,
               rng: np.random.Generator, strategy: str = "auto") -> np.ndarray:
    """One walk of ``walk_length`` nodes from each entry of ``starts``: an int array ``len(starts) x walk_length``."""
    if strategy not in STRATEGIES:
        raise InputError(f"strategy must be one of {', '.join(STRATEGIES)}, got {strategy!r}.")
    if strategy == "auto":
        strategy = "table" if graph.table_size() <= TABLE_LIMIT else "rejection"
    # p = q = 1 is the first-order walk, which the rejection sampler does without a test.
    first_order = p == 1.0 and q == 1.0
    walk_chunk = _chunk_by_table if strategy == "table" and not first_order else _chunk_by_rejection
    starts = np.asarray(starts, dtype=np.int64)
    out = np.empty((starts.size, walk_length), dtype=np.int32 if graph.n_nodes < 2**31 else np.int64)
    for lo in range(0, starts.size, CHUNK):
        rows = np.empty((walk_length, min(CHUNK, starts.size - lo)), dtype=np.int64)
        rows[0] = starts[lo:lo + CHUNK]
        if walk_length > 1:
            walk_chunk(graph, rows, p, q, rng)
        out[lo:lo + rows.shape[1]] = rows.T
    return out


def node2vec_walks(adjacency: sp.spmatrix | WalkGraph, num_walks: int, walk_length: int,
                   p: float, q: float, rng: np.random.Generator, starts: np.ndarray | None = None,
                   strategy: str = "auto") -> np.ndarray:
    """``num_walks`` rounds of one eq.-4.5 walk from every start node (default: every node).

    Returns an int array of shape ``(num_walks * len(starts), walk_length)``; row ``k`` is a
    walk of node indices.  Each round visits the start nodes in a fresh random order.
    """
    check_walk_params(p, q, num_walks, walk_length)
    graph = adjacency if isinstance(adjacency, WalkGraph) else WalkGraph.from_adjacency(adjacency)
    nodes = np.arange(graph.n_nodes) if starts is None else np.asarray(starts, dtype=np.int64).ravel()
    if nodes.size and (nodes.min() < 0 or nodes.max() >= graph.n_nodes):
        raise InputError(f"Start nodes must be between 0 and {graph.n_nodes - 1}.")
    order = np.concatenate([rng.permutation(nodes) for _ in range(int(num_walks))])
    return walks_from(graph, order, int(walk_length), float(p), float(q), rng, strategy)
