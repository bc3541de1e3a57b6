"""State graphs and their Laplacians (thesis §3.4.3, §4.2, eq. 3.10).

* Ground-truth graph ``G``: nodes are states; the weight of edge ``{i, j}`` is the
  probability of moving between them, taken as
  ``w_ij = min(max_a P[a][i, j], max_a P[a][j, i])``: the probability of the harder
  direction, so that an edge into a difficult-access cell weighs 0.2, as in §4.2
  ("edges between an accessible or difficult access state and a difficult access
  state have weight 0.2").  Ordinary edges weigh the move's success probability
  (0.9 under §4.3.1's dynamics; the thesis writes 1).  One-way transitions (into a
  terminal state) count once: ``w_ij = max(...)`` when one direction is 0.
* Estimated graph ``G^``: states joined by a unit edge when a sampled transition
  went from one to the other (Alg. 1); self-transitions add nothing; states never
  visited stay isolated (a zero row of the Laplacian).  ``chain_episodes`` (option)
  reads the samples as one sequence, episodes one after another, so the last state of
  each episode is also joined to the first state of the next: spurious edges that no
  transition made (Alg. 1 speaks of "sample transitions", hence the default False,
  each episode on its own; chaining is one way the thesis's Table 4.1 gap could arise).
* Laplacians: combinatorial ``L = D - W`` and normalised
  ``L_n = I - D^-1/2 W D^-1/2`` (isolated nodes get ``L_n[i, i] = 0``).
* Smoothness ``V^T L V = sum_{(i,j)} w_ij (V_i - V_j)^2`` (§4.2, Table 4.1).
"""

from __future__ import annotations

import numpy as np

from . import _lazy as lazy
from .mdp import FiniteMDP
from .sampling import Transitions

sp = lazy.module("scipy.sparse")


def ground_truth_graph(mdp: FiniteMDP) -> sp.csr_matrix:
    """Symmetric weighted adjacency ``W`` of the ground-truth state graph (no self-loops)."""
    best = mdp.P[0].copy()
    for p in mdp.P[1:]:
        best = best.maximum(p)
    best = sp.csr_matrix(best)
    best.setdiag(0.0)
    best.eliminate_zeros()
    both = best.minimum(best.T)
    one_way = best.maximum(best.T) - best.maximum(best.T).multiply(both > 0)
    W = sp.csr_matrix(both + one_way)
    W.eliminate_zeros()
    return W


def episode_boundaries(transitions: Transitions) -> tuple[np.ndarray, np.ndarray]:
    """``(end, start)``: the last state of each episode and the first state of the next one."""
    change = np.flatnonzero(transitions.episode[1:] != transitions.episode[:-1])
    return transitions.s_next[change], transitions.s[change + 1]


def estimated_graph(n_states: int, transitions: Transitions, chain_episodes: bool = False) -> sp.csr_matrix:
    """Unit-weight adjacency joining consecutive distinct states of the samples (Alg. 1);
    with ``chain_episodes`` also each episode's last state and the next episode's first."""
    s, t = transitions.s, transitions.s_next
    if chain_episodes:
        end, start = episode_boundaries(transitions)
        s, t = np.r_[s, end], np.r_[t, start]
    keep = s != t
    A = sp.coo_matrix((np.ones(int(keep.sum())), (s[keep], t[keep])), shape=(n_states, n_states))
    A = sp.csr_matrix(A + A.T)
    A.data[:] = 1.0
    return A


def laplacian(W: sp.spmatrix, normalized: bool = False) -> sp.csr_matrix:
    """``L = D - W`` or ``I - D^-1/2 W D^-1/2`` (eq. 3.10) as a sparse matrix."""
    W = sp.csr_matrix(W, dtype=float)
    deg = np.asarray(W.sum(axis=1)).ravel()
    if not normalized:
        return sp.csr_matrix(sp.diags(deg) - W)
    inv_sqrt = np.zeros_like(deg)
    nz = deg > 0
    inv_sqrt[nz] = 1.0 / np.sqrt(deg[nz])
    Dm = sp.diags(inv_sqrt)
    return sp.csr_matrix(sp.diags(nz.astype(float)) - Dm @ W @ Dm)


def smoothness(V: np.ndarray, L: sp.spmatrix) -> float:
    """``V^T L V`` (§4.2, Table 4.1)."""
    V = np.asarray(V, dtype=float)
    return float(V @ (L @ V))
