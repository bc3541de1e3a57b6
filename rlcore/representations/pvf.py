"""Proto-value functions (thesis §3.3.1, §4.1.2): the ``d`` smoothest Laplacian eigenvectors.

``L phi_k = lambda_k phi_k`` with ``0 = lambda_1 <= lambda_2 <= ...``; the PVF basis is
``[phi_1, ..., phi_d]``, orthonormal.  Small graphs use a dense symmetric
eigendecomposition; large ones scipy's ``eigsh`` in shift-invert mode around a small
negative shift (``L - sigma I`` is positive definite, so its sparse LU is stable and
Lanczos converges to the smallest eigenvalues in a few iterations).

Signs are fixed so plots do not flip between reruns: each eigenvector is scaled so
that its entry of largest magnitude is positive (scikit-learn's ``svd_flip`` rule).
Grid spectra are degenerate, so within an eigenspace the basis is whatever the
solver returns; compare subspaces, not vectors.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..graphs import laplacian
from ..mdp import FiniteMDP
from ..sampling import Transitions
from .common import GRAPH_PARAMS, state_graph
from .registry import Method, Param, register

#: Graphs up to this many nodes use the dense solver (faster there than ARPACK).
DENSE_LIMIT = 600


def fix_signs(vectors: np.ndarray) -> np.ndarray:
    """Flip each column so its largest-magnitude entry is positive."""
    idx = np.argmax(np.abs(vectors), axis=0)
    signs = np.sign(vectors[idx, np.arange(vectors.shape[1])])
    signs[signs == 0] = 1.0
    return vectors * signs


def smallest_eigenpairs(L: sp.spmatrix, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``k`` smallest eigenpairs of a symmetric PSD sparse matrix, ascending, sign-fixed."""
    n = L.shape[0]
    if n <= DENSE_LIMIT or k >= n - 1:
        vals, vecs = np.linalg.eigh(L.toarray())
        vals, vecs = vals[:k], vecs[:, :k]
    else:
        # A fixed start vector makes ARPACK deterministic; the constant vector would
        # be an eigenvector and stall Lanczos, so use a fixed pseudo-random one.
        v0 = np.random.default_rng(0).standard_normal(n)
        vals, vecs = spla.eigsh(sp.csc_matrix(L), k=k, sigma=-1e-3, which="LM", v0=v0)
        order = np.argsort(vals)
        vals, vecs = vals[order], vecs[:, order]
    return vals, fix_signs(vecs)


def pvf_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict,
                 data: Transitions | None = None) -> np.ndarray:
    """PVFs of the ground-truth or estimated graph (combinatorial or normalised Laplacian)."""
    W = state_graph(mdp, params, rng, data)
    return smallest_eigenpairs(laplacian(W, params["laplacian"] == "normalized"), dim)[1]


PVF = register(Method(
    name="pvf",
    label="Proto-value functions",
    description="The d smoothest eigenvectors of the graph Laplacian (§3.3.1, §4.1.2).",
    build=pvf_features,
    uses_data=True,
    nested=True,
    params=(Param("laplacian", "combinatorial", "Laplacian: 'combinatorial' L = D - W or "
                  "'normalized' I - D^-1/2 W D^-1/2 (eq. 3.10).", str,
                  choices=("combinatorial", "normalized")),) + GRAPH_PARAMS,
))
