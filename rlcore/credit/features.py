"""Feature encodings for the credit-assignment learners, in a sparse row form.

Every learner of :mod:`rlcore.credit` is linear in features ``x(s)``:
``V_w(s) = w^T x(s)`` and, for expected traces, ``z_Theta(s) = Theta x(s)`` (§6.3).
Features are stored as :class:`SparseFeatures`: for each state the indices of its
non-zero features and their values (padded with value 0), so that one update costs
``O(nnz(x) * d)`` instead of ``O(d^2)``.  Tabular learning is the special case
``x(s) = one-hot(s)`` (one index per state, value 1), so tabular and linear learners
run the same update equations.

:func:`multichain_features` is the encoding of §6.4.2: "a binary indicator vector of
the branch, a binary indicator of the progress along the chain, a bias that always
equals one, and two binary features indicating when we are in the start (white) or
bottleneck (orange) state".  The thesis does not say what the branch and progress
indicators are in the start and bottleneck states; here they are zero there (those
states have their own flags), and the absorbing end state has ``x = 0`` (its value is
never used: transitions into it have discount 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True, eq=False)
class SparseFeatures:
    """``x(s)[index[s, k]] = value[s, k]``; unused slots have value 0. ``dim`` features."""

    index: np.ndarray
    value: np.ndarray
    dim: int

    @property
    def n_states(self) -> int:
        return int(self.index.shape[0])

    def dense(self) -> np.ndarray:
        """The ``S x dim`` feature matrix."""
        X = np.zeros((self.n_states, self.dim))
        rows = np.repeat(np.arange(self.n_states), self.index.shape[1])
        np.add.at(X, (rows, self.index.ravel()), self.value.ravel())
        return X


def tabular_features(n_states: int) -> SparseFeatures:
    """One-hot ``x(s) = e_s``: the tabular case."""
    return SparseFeatures(np.arange(n_states)[:, None], np.ones((n_states, 1)), n_states)


def sparse_from_dense(X: np.ndarray) -> SparseFeatures:
    """The sparse row form of a dense ``S x d`` feature matrix."""
    X = np.asarray(X, dtype=float)
    if X.ndim != 2 or not np.all(np.isfinite(X)):
        raise InputError("Features must be a finite S x d matrix.")
    nnz = np.count_nonzero(X, axis=1)
    width = max(1, int(nnz.max(initial=0)))
    index = np.zeros((X.shape[0], width), dtype=int)
    value = np.zeros((X.shape[0], width))
    for s in range(X.shape[0]):
        cols = np.flatnonzero(X[s])
        # Padding slots point at features absent from the row (value 0): indices in a
        # row stay distinct, so buffered fancy-index updates never collide.
        unused = np.setdiff1d(np.arange(X.shape[1]), cols)[: width - cols.size]
        index[s] = np.concatenate([cols, unused])
        value[s, : cols.size] = X[s, cols]
    return SparseFeatures(index, value, X.shape[1])


def multichain_features(m: int, n: int) -> np.ndarray:
    """Dense features of §6.4.2 for :func:`rlcore.environments.multichain_mdp` (m chains of n).

    Columns: ``m`` branch indicators, ``n`` progress indicators, bias, start flag,
    bottleneck flag (``d = m + n + 3``); state order as in ``multichain_mdp``.
    """
    if m < 1 or n < 1:
        raise InputError("The multi-chain needs m >= 1 chains of length n >= 1.")
    S = m * n + 3
    d = m + n + 3
    bias, start_flag, bottleneck_flag = m + n, m + n + 1, m + n + 2
    X = np.zeros((S, d))
    X[0, [bias, start_flag]] = 1.0
    for i in range(m):
        for j in range(n):
            X[1 + i * n + j, [i, m + j, bias]] = 1.0
    X[1 + m * n, [bias, bottleneck_flag]] = 1.0
    return X
