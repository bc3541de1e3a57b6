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

**Ties at the cut.** "The d smoothest eigenvectors" is one subspace only when
``lambda_d < lambda_(d+1)``.  When ``lambda_d = lambda_(d+1)`` (within
:data:`TIE_TOL`), the eigenspace of that eigenvalue straddles the cut and the solver's
``d`` vectors are one arbitrary choice among many: two LAPACK builds may pick orthogonal
vectors of the pair, and a policy learned on them can differ by tens of steps.
:func:`cut_tie` names the tied block; :func:`pvf_basis` either keeps the solver's pick
(``ties = "keep"``: ``d`` columns, not unique) or takes the whole tied eigenspace
(``ties = "eigenspace"``: ``d + extra`` columns, the unique span of every eigenvector with
``lambda <= lambda_d``).

The registry's ``laplacian`` default is the combinatorial ``L = D - W``: §3.3.1 defines PVFs as
"the first eigenvectors of a diffusion operator on the graph, such as the combinatorial graph
Laplacian", and §4.2's smoothness ``V^T L V = sum w_ij (V_i - V_j)^2`` (Table 4.1, Fig 4.6) is
that Laplacian's; it is the default of the value fits (the Representations page, Fig 4.6).  GRPI's PVFs default to the
normalised one, as Alg. 1 writes it (:data:`rlcore.control.grpi.TEXT_READINGS`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _lazy as lazy
from ..errors import InputError
from ..graphs import laplacian
from ..mdp import FiniteMDP
from ..sampling import Transitions
from .common import GRAPH_PARAMS, state_graph
from ..threads import blas_threads
from .registry import FeatureSpec, Method, Param, check_dimension, register

sp = lazy.module("scipy.sparse")
spla = lazy.module("scipy.sparse.linalg")

#: Graphs up to this many nodes use the dense solver (faster there than ARPACK).
DENSE_LIMIT = 600
#: Two eigenvalues closer than this are tied (solver round-off on these Laplacians is ~1e-13).
TIE_TOL = 1e-8
#: What to do with a tie at the cut: keep the solver's d vectors, or take the whole tied eigenspace.
TIE_READINGS = ("keep", "eigenspace")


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
        with blas_threads(n):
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


@dataclass(frozen=True)
class CutTie:
    """``lambda_d = lambda_(d+1)``: the eigenvalue ``value`` has the (1-based) eigenvectors
    ``first .. last`` with ``first <= d < last``, so ``last - d`` of its vectors fall
    beyond the cut (``extra``)."""

    dim: int
    value: float
    first: int
    last: int

    @property
    def extra(self) -> int:
        return self.last - self.dim

    def describe(self) -> str:
        return (f"lambda_{self.dim} = lambda_{self.dim + 1} = {self.value:.6g} (eigenvectors {self.first}-{self.last} "
                f"share it): the {self.dim} smoothest eigenvectors are not unique")

    def as_json(self) -> dict:
        return {"dim": self.dim, "value": self.value, "first": self.first, "last": self.last, "extra": self.extra}


def cut_tie(eigenvalues: np.ndarray, dim: int, tol: float = TIE_TOL) -> CutTie | None:
    """The tied block at the cut of ascending ``eigenvalues`` (at least ``dim + 1`` of them,
    or all), or None when ``lambda_d < lambda_(d+1) - tol``; ties chain (``|lambda_k -
    lambda_(k+1)| <= tol`` links ``k`` and ``k + 1``)."""
    vals = np.asarray(eigenvalues, dtype=float)
    if dim >= vals.size or vals[dim] - vals[dim - 1] > tol:
        return None
    first, last = dim, dim + 1                        # 1-based: lambda_first .. lambda_last tied
    while first > 1 and vals[first - 1] - vals[first - 2] <= tol:
        first -= 1
    while last < vals.size and vals[last] - vals[last - 1] <= tol:
        last += 1
    return CutTie(dim, float(vals[dim - 1]), first, last)


@dataclass(frozen=True, eq=False)
class PVFBasis:
    """The basis ``vectors`` (``S x k``, ``k = d`` or ``d + tie.extra``), the ``eigenvalues``
    of its columns and the ``tie`` at the cut (None without one)."""

    vectors: np.ndarray
    eigenvalues: np.ndarray
    tie: CutTie | None


def pvf_basis(W: sp.spmatrix, dim: int, normalized: bool, ties: str = "keep", tol: float = TIE_TOL) -> PVFBasis:
    """The ``dim`` smoothest eigenvectors of ``W``'s Laplacian and the tie at the cut (module
    docstring); ``ties = "eigenspace"`` adds the rest of a tied eigenspace."""
    if ties not in TIE_READINGS:
        raise InputError(f"ties must be one of {', '.join(TIE_READINGS)}; got {ties!r}.")
    L = laplacian(W, normalized)
    n = L.shape[0]
    vals, vecs = smallest_eigenpairs(L, dim)          # exactly the registry's PVFs
    k = min(dim + 1, n)
    while True:
        more_vals, more_vecs = smallest_eigenpairs(L, k)
        tie = cut_tie(more_vals, dim, tol)
        if tie is None or tie.last < k or k == n:    # the tied block ends inside what was computed
            break
        k = min(2 * k, n)
    if tie is None or ties == "keep":
        return PVFBasis(vecs, vals, tie)
    return PVFBasis(more_vecs[:, :tie.last], more_vals[:tie.last], tie)   # one solve: orthonormal


def pvf_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict,
                 data: Transitions | None = None) -> np.ndarray:
    """PVFs of the ground-truth or estimated graph (combinatorial or normalised Laplacian)."""
    W = state_graph(mdp, params, rng, data)
    return smallest_eigenpairs(laplacian(W, params["laplacian"] == "normalized"), dim)[1]


def pvf_basis_of(mdp: FiniteMDP, spec: FeatureSpec, data: Transitions | None = None, ties: str = "keep",
                 tol: float = TIE_TOL) -> PVFBasis:
    """:func:`pvf_basis` of ``spec``'s graph (the one :func:`~rlcore.compute_features` would
    build from ``data``, with the spec's seed): ``vectors[:, :d]`` are exactly ``spec``'s PVFs."""
    if spec.method != "pvf":
        raise InputError(f"pvf_basis_of needs a PVF spec, got {spec.method}.")
    check_dimension(mdp, spec)
    params = spec.kwargs
    W = state_graph(mdp, params, np.random.default_rng(spec.seed), data)
    return pvf_basis(W, spec.dim, params["laplacian"] == "normalized", ties, tol)


PVF = register(Method(
    name="pvf",
    label="Proto-value functions",
    description="The d smoothest eigenvectors of the graph Laplacian (§3.3.1, §4.1.2).",
    build=pvf_features,
    uses_data=True,
    nested=True,
    params=(Param("laplacian", "combinatorial", "Laplacian: 'combinatorial' L = D - W (§3.3.1, §4.2's V^T L V) or "
                  "'normalized' I - D^-1/2 W D^-1/2 (eq. 3.10; Alg. 1 in §4.2, GRPI's default).", str,
                  choices=("combinatorial", "normalized")),) + GRAPH_PARAMS,
))
