"""GraphWave (thesis §4.1.3.3; Donnat, Zitnik, Hallac & Leskovec, KDD 2018).

Heat-kernel wavelets of the combinatorial Laplacian ``L = D - W = U Lambda U^T``:

    Psi = U diag(exp(-s lambda_1), ..., exp(-s lambda_N)) U^T,   psi_u = Psi delta_u,

then, for every node ``u``, the empirical characteristic function of the wavelet
coefficients of column ``u``,

    phi_u(t) = (1/N) sum_m exp(i t Psi_mu),

sampled at ``n`` evenly spaced points and stacked as
``f(u) = [Re phi_u(t_1..t_n), Im phi_u(t_1..t_n)]``: ``2n`` features.

Two readings of the dimension ``d``: the method's ``d`` is the number of *features*
(``n = d/2`` points, :func:`graphwave_embedding`), so that ``d`` means the same for
every method (a basis of ``d`` functions for LSPI); the thesis (§4.1.3.3, "sampled at
``d`` evenly spaced points") counts *points*, ``2d`` features, so its ``d = 70`` is 140
features here.  :func:`graphwave_points` takes the point count; the Fig 4.9 study
reports both readings.  The imaginary part is
``(1/N) sum_m sin(t Psi_mu)``, with ``t`` inside the sine as the formula says (the public
reference code drops it there).  Because ``phi_u`` only depends on the multiset of
coefficients ``{Psi_mu}_m``, nodes related by a graph automorphism get identical
embeddings: that is the "structural" property of Fig 4.9 (symmetric corners).

Choices where the thesis is silent, each configurable:

* sample points ``t_k = k t_max / n``, ``k = 1..n``, ``t_max = 100`` (the paper samples
  ``[0, 100]``); ``t = 0`` is left out because there every node has ``phi = 1 + 0i``
  (a constant and an all-zero column, no information);
* scale ``s``: given, or (``scale = 0``, default) chosen as in the paper from the
  spectrum: ``s_min = -log(0.95) / sqrt(lambda_2 lambda_N)``,
  ``s_max = -log(0.80) / sqrt(lambda_2 lambda_N)`` (the paper's gamma and eta bounds,
  the reference code's 0.95 and 0.80), and the single scale of §4.1.3.3 is their
  midpoint; ``lambda_2`` is the smallest non-zero eigenvalue (so disconnected graphs,
  like estimated graphs with unvisited states, still get a scale);
* odd ``d`` is refused (features come in ``[Re, Im]`` pairs): InputError;
* ``d`` up to ``2 |S|`` (``|S|`` sample points): the thesis uses ``d = 70`` on the
  57-state two-room (Fig 4.9), although the rank never exceeds ``|S|``.

Isolated states (unvisited in an estimated graph) have ``Psi delta_u = delta_u``, so
they all share one embedding.  Small graphs use a dense eigendecomposition; larger
ones apply ``exp(-s L)`` to blocks of identity columns by a Chebyshev expansion
(``exp(-a y) = I_0(a) + 2 sum_k (-1)^k I_k(a) T_k(y)`` on the spectrum mapped to
``[-1, 1]``), never forming a dense ``N x N`` exponential, and reduce each block to its
characteristic function at once, so memory stays ``O(N * block)``.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..errors import InputError
from ..graphs import laplacian
from ..mdp import FiniteMDP
from ..sampling import Transitions
from .common import GRAPH_PARAMS, state_graph
from .registry import Method, Param, register

sp = lazy.module("scipy.sparse")
spla = lazy.module("scipy.sparse.linalg")
ive = lazy.function("scipy.special", "ive")

#: Graphs up to this many nodes use a dense eigendecomposition of L.
DENSE_LIMIT = 1500
#: Columns of the heat kernel computed at once on large graphs.
BLOCK = 256
#: Chebyshev terms are added until the Bessel coefficient falls below this.
CHEBYSHEV_TOL = 1e-12
#: The paper's bounds on the heat kernel at the scale-defining eigenvalue.
ETA_HIGH, ETA_LOW = 0.95, 0.80


def spectrum_bounds(L: sp.spmatrix) -> tuple[float, float]:
    """``(lambda_2, lambda_N)``: smallest non-zero and largest eigenvalue of the PSD ``L``."""
    n = L.shape[0]
    if n <= DENSE_LIMIT:
        vals = np.linalg.eigvalsh(L.toarray())
    else:
        v0 = np.random.default_rng(0).standard_normal(n)
        top = spla.eigsh(sp.csc_matrix(L), k=1, which="LA", v0=v0, return_eigenvectors=False)
        low = spla.eigsh(sp.csc_matrix(L), k=min(n - 2, 8), sigma=-1e-3, which="LM", v0=v0,
                         return_eigenvectors=False)
        vals = np.concatenate([low, top])
    top = float(np.max(vals))
    positive = vals[vals > 1e-9 * max(top, 1.0)]
    if positive.size == 0:
        raise InputError("GraphWave needs a graph with at least one edge.")
    return float(np.min(positive)), top


def auto_scale(L: sp.spmatrix) -> float:
    """The midpoint of the paper's ``[s_min, s_max]`` (see module docstring)."""
    lam2, lamN = spectrum_bounds(L)
    root = np.sqrt(lam2 * lamN)
    return float(0.5 * (-np.log(ETA_HIGH) - np.log(ETA_LOW)) / root)


def sample_points(n_points: int, t_max: float) -> np.ndarray:
    """``t_k = k t_max / n`` for ``k = 1..n``."""
    return t_max * np.arange(1, n_points + 1) / n_points


def characteristic_function(heat: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``phi_u(t_k) = mean_m exp(i t_k heat[m, u])`` for every column ``u``: ``(cols, len(t))``.

    ``t`` must be evenly spaced from ``t[0] = step``: then ``exp(i t_k x) = exp(i step x)^k``,
    so one complex exponential and ``len(t) - 1`` products replace ``len(t)`` cos/sin pairs.
    """
    base = np.exp(1j * t[0] * heat)
    power = base.copy()
    out = np.empty((heat.shape[1], t.shape[0]), dtype=complex)
    for k in range(t.shape[0]):
        if k:
            power *= base
        out[:, k] = power.mean(axis=0)
    return out


def _dense_heat(L: sp.spmatrix, scale: float) -> np.ndarray:
    lam, U = np.linalg.eigh(L.toarray())
    return (U * np.exp(-scale * lam)) @ U.T


def _chebyshev_heat_blocks(L: sp.spmatrix, scale: float, lam_max: float):
    """Yield ``(columns, exp(-s L)[:, columns])`` block by block (Chebyshev expansion)."""
    n = L.shape[0]
    half = lam_max / 2.0
    a = scale * half
    # exp(-s x) on [0, lam_max], x = half (y + 1): exp(-a) exp(-a y); ive(k, a) = e^-a I_k(a).
    coeffs = [ive(0, a)]
    k = 1
    while True:
        c = 2.0 * (-1) ** k * ive(k, a)
        coeffs.append(c)
        if abs(c) < CHEBYSHEV_TOL and k > a:
            break
        k += 1
    Y = sp.csr_matrix((L - half * sp.identity(n)) / half)
    for start in range(0, n, BLOCK):
        cols = np.arange(start, min(n, start + BLOCK))
        T_prev = np.zeros((n, cols.size))
        T_prev[cols, np.arange(cols.size)] = 1.0
        T_cur = Y @ T_prev
        acc = coeffs[0] * T_prev + coeffs[1] * T_cur
        for c in coeffs[2:]:
            T_prev, T_cur = T_cur, 2.0 * (Y @ T_cur) - T_prev
            acc += c * T_cur
        yield cols, acc


def graphwave_embedding(W: sp.spmatrix, dim: int, scale: float = 0.0, t_max: float = 100.0) -> np.ndarray:
    """GraphWave features ``[Re phi, Im phi]`` (``N x dim``, ``dim / 2`` points) of the graph with adjacency ``W``."""
    if dim % 2:
        raise InputError(f"GraphWave features come in (Re, Im) pairs, so the dimension must be even; got {dim}.")
    return graphwave_points(W, dim // 2, scale, t_max)


def graphwave_points(W: sp.spmatrix, n_points: int, scale: float = 0.0, t_max: float = 100.0) -> np.ndarray:
    """GraphWave features sampled at ``n_points`` points: ``N x 2 n_points`` (the thesis's reading of d)."""
    if n_points < 1:
        raise InputError(f"GraphWave needs at least one sample point; got {n_points}.")
    L = laplacian(W)
    s = auto_scale(L) if scale == 0.0 else float(scale)
    t = sample_points(n_points, t_max)
    n = L.shape[0]
    phi = np.empty((n, t.shape[0]), dtype=complex)
    if n <= DENSE_LIMIT:
        phi[:] = characteristic_function(_dense_heat(L, s), t)
    else:
        lam_max = float(2.0 * np.max(np.asarray(W.sum(axis=1)).ravel()))  # Gershgorin bound
        for cols, heat in _chebyshev_heat_blocks(L, s, lam_max):
            phi[cols] = characteristic_function(heat, t)
    return np.hstack([phi.real, phi.imag])


def graphwave_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict,
                       data: Transitions | None = None) -> np.ndarray:
    """GraphWave on the ground-truth or estimated state graph."""
    return graphwave_embedding(state_graph(mdp, params, rng, data), dim, params["scale"], params["t_max"])


GRAPHWAVE = register(Method(
    name="graphwave",
    label="GraphWave",
    description="Characteristic functions of heat-kernel wavelets, [Re, Im] at d/2 points (§4.1.3.3).",
    build=graphwave_features,
    uses_data=True,
    params=(
        Param("scale", 0.0, "GraphWave heat-kernel scale s; 0 = automatic from the Laplacian's "
              "spectrum (midpoint of the paper's [s_min, s_max]).", float, low=0.0, high=1e4),
        Param("t_max", 100.0, "GraphWave: the characteristic function is sampled at d/2 evenly "
              "spaced points in (0, t_max] (paper: [0, 100]).", float, low=0.0, low_open=True,
              high=1e6),
    ) + GRAPH_PARAMS,
    max_dim=lambda mdp, params: 2 * mdp.n_states,
    min_dim=2,
    dim_step=2,
))
