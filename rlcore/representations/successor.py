"""The successor representation of the random policy as features (thesis eq. 5.13, §5.5).

``Psi = (I - gamma M_pi)^-1`` with ``M_pi = P_pi diag(1 - terminal)`` (the state-state
form of eq. 5.13, ``Psi(s, s') = E[sum_t gamma^t 1(s_t = s') | s_0 = s]``; a terminal state
ends the sum), so that ``V_pi = Psi r_pi``.  ``Psi`` is either

* ``exact``: from the model (:func:`rlcore.solvers.successor_representation`);
* ``td``: the fixed point of batch TD(0) on sampled random walks,
  ``Psi^ = (I - M^)^-1`` with ``M^[s, s'] = (1 / n(s)) sum`` of the sampled discounts
  ``gamma (1 - terminal(s'))`` over the transitions ``s -> s'`` (tabular LSTD(0): what
  repeated TD(0) sweeps over the batch converge to);
* ``mc``: every-visit Monte-Carlo, the discounted occupancies
  ``G_t = e_(s_t) + discount_t G_(t+1)`` averaged over the visits of each state; a walk's
  tail is truncated at its last step, so late visits undercount (bias ``<= gamma^(steps left)``).

Given a sample set ``data`` (GRPI's ``embed(D, d)``), the estimates use those samples.
States never visited get the row ``e_s`` (nothing is known past themselves).

Reduction to ``d`` dimensions (``reduction``):

* ``svd`` (default): the top-``d`` left singular vectors of ``Psi``: an orthonormal basis
  of the best rank-``d`` approximation of the SR's column space, where ``V_pi = Psi r_pi``
  lives.
* ``eigen``: the right eigenvectors of ``Psi`` with the ``d`` largest eigenvalues (real
  part; a complex-conjugate pair contributes its real and imaginary parts, which span
  the same real invariant subspace), each scaled to unit norm.  By Theorem 1
  (Stachenfeld et al.), when ``P_pi = D^-1 A`` is the random walk on an undirected
  graph, ``Psi = D^-1/2 (I - gamma (I - L_n))^-1 D^1/2``, so ``D^1/2 e_SR,i`` is the
  ``j``-th PVF of the normalised Laplacian ``L_n`` with ``i + j = |S| + 1`` and
  ``lambda_PVF,j = 1 - (1 - 1 / lambda_SR,i) / gamma``: these features are the
  normalised-Laplacian PVFs rescaled by ``D^-1/2`` (the thesis's ``gamma^-1`` is a scalar).

Large models (``exact``/``td`` beyond ``DENSE_LIMIT`` states) never form ``Psi``: ARPACK
works on ``x -> Psi x`` through one sparse LU of ``I - gamma M``.  Signs are fixed as for
PVFs (largest entry positive).
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..errors import InputError
from ..mdp import FiniteMDP
from ..sampling import Transitions, random_walks
from ..solvers import successor_representation
from .pvf import fix_signs
from .registry import Method, Param, register

sp = lazy.module("scipy.sparse")
spla = lazy.module("scipy.sparse.linalg")

#: Up to this many states Psi is formed densely.
DENSE_LIMIT = 2000


def discounted_transitions(mdp: FiniteMDP, pi: np.ndarray | None = None) -> sp.csr_matrix:
    """``gamma M_pi = gamma P_pi diag(1 - terminal)``: ``Psi = (I - gamma M_pi)^-1``."""
    pi = mdp.uniform_policy() if pi is None else pi
    return mdp.gamma * mdp.continuing_matrix(pi)


def td_discounted_transitions(n_states: int, samples: Transitions) -> sp.csr_matrix:
    """``M^[s, s'] = sum(discount of s -> s') / n(s)``: the batch TD(0) model (rows of unvisited states 0)."""
    visits = np.bincount(samples.s, minlength=n_states).astype(float)
    M = sp.csr_matrix((samples.discount, (samples.s, samples.s_next)), shape=(n_states, n_states))
    scale = np.divide(1.0, visits, out=np.zeros(n_states), where=visits > 0)
    return sp.csr_matrix(sp.diags(scale) @ M)


def monte_carlo_sr(n_states: int, samples: Transitions, n_walks: int, steps: int) -> np.ndarray:
    """Every-visit Monte-Carlo estimate of ``Psi`` from ``n_walks`` walks of ``steps`` steps."""
    s = samples.s.reshape(n_walks, steps)
    disc = samples.discount.reshape(n_walks, steps)
    total = np.zeros((n_states, n_states))
    visits = np.bincount(samples.s, minlength=n_states).astype(float)
    G = np.zeros((n_walks, n_states))
    rows = np.arange(n_walks)
    for t in range(steps - 1, -1, -1):
        G *= disc[:, t:t + 1]
        G[rows, s[:, t]] += 1.0
        total += sp.csr_matrix((np.ones(n_walks), (s[:, t], rows)), shape=(n_states, n_walks)) @ G
    never = visits == 0
    total[never, never] = 1.0
    visits[never] = 1.0
    return total / visits[:, None]


def _top_singular_vectors(Psi: np.ndarray | spla.LinearOperator, dim: int) -> np.ndarray:
    if isinstance(Psi, np.ndarray):
        return np.linalg.svd(Psi)[0][:, :dim]
    v0 = np.random.default_rng(0).standard_normal(Psi.shape[0])
    U, sv, _ = spla.svds(Psi, k=dim, v0=v0)
    return U[:, np.argsort(-sv)]


def _real_eigenbasis(vals: np.ndarray, vecs: np.ndarray, dim: int) -> np.ndarray:
    """Eigenvectors for the ``dim`` largest real parts, conjugate pairs as (Re, Im), unit norm."""
    order = np.argsort(-vals.real, kind="stable")
    columns = []
    for k in order:
        if len(columns) >= dim:
            break
        if vals[k].imag > 1e-10:
            columns += [vecs[:, k].real, vecs[:, k].imag]
        elif vals[k].imag >= -1e-10:
            columns.append(vecs[:, k].real)
    basis = np.stack(columns[:dim], axis=1)
    return basis / np.linalg.norm(basis, axis=0)


def _top_eigenvectors(Psi: np.ndarray | spla.LinearOperator, dim: int) -> np.ndarray:
    if isinstance(Psi, np.ndarray):
        vals, vecs = np.linalg.eig(Psi)
    else:
        v0 = np.random.default_rng(0).standard_normal(Psi.shape[0])
        # One extra eigenpair so a conjugate pair is never cut in half at the boundary.
        vals, vecs = spla.eigs(Psi, k=dim + 1, which="LR", v0=v0)
    return _real_eigenbasis(vals, vecs, dim)


def _inverse_operator(A: sp.spmatrix) -> spla.LinearOperator:
    """``x -> A^-1 x`` (and its transpose) through one sparse LU."""
    lu = spla.splu(sp.csc_matrix(A))
    n = A.shape[0]
    return spla.LinearOperator((n, n), matvec=lu.solve, rmatvec=lambda x: lu.solve(x, trans="T"), dtype=float)


def _walk_shape(data: Transitions) -> tuple[int, int]:
    """``(walks, steps)`` of a sample set made of walks of equal length (as Monte Carlo needs)."""
    counts = np.bincount(data.episode)
    if counts.size == 0 or np.any(counts != counts[0]) or np.any(np.diff(data.episode) < 0):
        raise InputError("The Monte-Carlo SR needs walks of equal length listed walk by walk; "
                         "use estimate 'td' for these samples.")
    return counts.size, int(counts[0])


def successor_matrix(mdp: FiniteMDP, estimate: str, rng: np.random.Generator, n_walks: int = 100,
                     steps: int = 100, data: Transitions | None = None) -> np.ndarray | spla.LinearOperator:
    """``Psi`` of the random policy: dense when small, an operator ``x -> Psi x`` when large.
    The estimates use the samples ``data`` when given, else ``n_walks`` fresh walks of ``steps``."""
    n = mdp.n_states
    if estimate == "exact" and n <= DENSE_LIMIT:
        return successor_representation(mdp)
    if estimate == "exact":
        return _inverse_operator(sp.identity(n, format="csc") - discounted_transitions(mdp))
    if estimate == "mc" and n > DENSE_LIMIT:
        raise InputError(f"The Monte-Carlo SR is dense: at most {DENSE_LIMIT} states; this environment "
                         f"has {n} (use estimate 'td').")
    if data is None:
        samples = random_walks(mdp, n_walks, steps, rng)
    else:
        samples = data
        if estimate == "mc":
            n_walks, steps = _walk_shape(data)
    if estimate == "mc":
        return monte_carlo_sr(n, samples, n_walks, steps)
    A = sp.identity(n, format="csc") - td_discounted_transitions(n, samples)
    if n <= DENSE_LIMIT:
        return np.linalg.solve(A.toarray(), np.eye(n))
    return _inverse_operator(A)


def sr_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict,
                data: Transitions | None = None) -> np.ndarray:
    """The ``d``-dimensional reduction of the (exact or estimated) SR (module docstring)."""
    Psi = successor_matrix(mdp, params["estimate"], rng, params["sample_walks"], params["sample_steps"], data)
    if not isinstance(Psi, np.ndarray) and dim >= mdp.n_states - 1:
        Psi = Psi @ np.eye(mdp.n_states)  # ARPACK needs d < S - 1; form Psi column by column
    reduce = _top_singular_vectors if params["reduction"] == "svd" else _top_eigenvectors
    return fix_signs(reduce(Psi, dim))


SR = register(Method(
    name="sr",
    label="Successor representation",
    description="The SR of the random policy (eq. 5.13), exact or estimated from walks, reduced to "
                "its top-d singular or eigen vectors.",
    build=sr_features,
    uses_data=True,
    params=(
        Param("estimate", "exact", "SR: 'exact' from the model, 'td' (batch TD(0) fixed point on "
              "sampled walks) or 'mc' (every-visit Monte Carlo on sampled walks).", str,
              choices=("exact", "td", "mc")),
        Param("reduction", "svd", "SR to d dimensions: 'svd' (top-d left singular vectors) or "
              "'eigen' (top-d eigenvectors, Theorem 1).", str, choices=("svd", "eigen")),
        Param("sample_walks", 100, "Random walks sampled for estimation (graph or SR; §4.3.1: 100).", int, low=1, high=1000),
        Param("sample_steps", 100, "Steps per sampled walk (§4.3.1: 100).", int, low=1, high=1000),
    ),
))
