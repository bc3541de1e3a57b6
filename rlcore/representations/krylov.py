"""Reward-dependent fixed bases (thesis §3.3.1): the Krylov basis and BEBFs.

Unlike the other representations these use the reward.  Both take the random policy
``pi`` of the environment, its expected one-step reward ``r = r_pi`` and its transitions
``M = P_pi diag(1 - terminal)`` (a terminal state ends the return, as in
:mod:`rlcore.solvers`), so that ``V_pi = sum_k gamma^k M^k r`` is the value function
they are built to represent.

* ``krylov`` (Petrik 2007): an orthonormal basis of ``span{r, M r, ..., M^(d-1) r}``,
  built by Arnoldi (modified Gram-Schmidt, applied twice), never from the raw powers,
  which line up with the dominant eigenvector and lose rank numerically.
* ``bebf`` (Parr et al. 2007, eq. 3.11): starting from no feature (``Phi_0`` empty,
  value 0, so the first feature is ``r``), each new feature is the Bellman error of the
  current linear fixed point, ``BE = r + gamma M Phi_k w_k - Phi_k w_k``, with ``w_k`` the
  model-based LSTD / TD fixed point under uniform state weighting,
  ``Phi_k^T (Phi_k - gamma M Phi_k) w_k = Phi_k^T r``.  That fixed point makes ``BE``
  orthogonal to ``span Phi_k``; features are scaled to unit norm and re-orthogonalised
  once against the previous ones, which only removes rounding.

By Parr et al. (2008), BEBFs from an empty basis span the same Krylov spaces, so the
two agree as subspaces (tested); they differ as bases.  When the space stops growing
before ``d`` the method raises InputError naming the largest possible ``d``: Arnoldi breaks
down (the Krylov space is invariant, e.g. a symmetric subspace of a symmetric maze),
or the Bellman error falls to rounding level (``1e-12 (|r| + |Phi w|)``: ``V_pi`` is
represented to machine precision, which the geometric decay of BEBF errors reaches
after some 20-50 features on the thesis's mazes).  A reward that is zero everywhere has
no Krylov space: InputError too.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..errors import InputError
from ..mdp import FiniteMDP
from .registry import Method, register

sp = lazy.module("scipy.sparse")

#: A new direction shorter than this (relative to the vector it came from) means breakdown.
BREAKDOWN = 1e-9
#: A Bellman error below this (relative to |r| + |Phi w|) means the value is represented exactly.
BEBF_FLOOR = 1e-12


def reward_and_transitions(mdp: FiniteMDP) -> tuple[np.ndarray, sp.csr_matrix]:
    """``(r_pi, M_pi)`` of the environment's random policy (module docstring)."""
    pi = mdp.uniform_policy()
    r = mdp.policy_reward(pi)
    if not np.any(r):
        raise InputError("Krylov and BEBF bases need a reward: this environment's random policy earns none.")
    return r, mdp.continuing_matrix(pi)


def _orthogonalise(v: np.ndarray, basis: list[np.ndarray]) -> np.ndarray:
    for _ in range(2):
        for q in basis:
            v = v - (q @ v) * q
    return v


def _too_short(name: str, k: int, dim: int) -> InputError:
    return InputError(f"The {name} basis stops growing after {k} dimensions on this environment "
                      f"(the random policy's value is then represented exactly); got {dim}.")


def krylov_basis(r: np.ndarray, M: sp.spmatrix, dim: int) -> np.ndarray:
    """Orthonormal basis of ``span{r, M r, ..., M^(dim-1) r}`` by Arnoldi."""
    basis = [r / np.linalg.norm(r)]
    while len(basis) < dim:
        w = M @ basis[-1]
        v = _orthogonalise(w, basis)
        if np.linalg.norm(v) <= BREAKDOWN * max(np.linalg.norm(w), 1.0):
            raise _too_short("Krylov", len(basis), dim)
        basis.append(v / np.linalg.norm(v))
    return np.stack(basis, axis=1)


def bellman_error_basis(r: np.ndarray, M: sp.spmatrix, gamma: float, dim: int) -> np.ndarray:
    """BEBFs (eq. 3.11) from an empty basis, each the Bellman error of the LSTD fixed point."""
    basis, images = [], []
    error, value = r.copy(), np.zeros_like(r)
    while len(basis) < dim:
        if basis:
            Phi, MPhi = np.stack(basis, axis=1), np.stack(images, axis=1)
            w = np.linalg.lstsq(Phi.T @ (Phi - gamma * MPhi), Phi.T @ r, rcond=None)[0]
            value = Phi @ w
            error = r + gamma * (MPhi @ w) - value
        # Rounding leaves a Bellman error of about 1e-15 (|r| + |Phi w|): below the floor it is noise.
        if np.linalg.norm(error) <= BEBF_FLOOR * (np.linalg.norm(r) + np.linalg.norm(value)):
            raise _too_short("BEBF", len(basis), dim)
        feature = _orthogonalise(error / np.linalg.norm(error), basis)
        feature /= np.linalg.norm(feature)
        basis.append(feature)
        images.append(M @ feature)
    return np.stack(basis, axis=1)


def krylov_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict) -> np.ndarray:
    r, M = reward_and_transitions(mdp)
    return krylov_basis(r, M, dim)


def bebf_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict) -> np.ndarray:
    r, M = reward_and_transitions(mdp)
    return bellman_error_basis(r, M, mdp.gamma, dim)


KRYLOV = register(Method(
    name="krylov",
    label="Krylov basis",
    description="Orthonormalised {r, P r, P^2 r, ...} of the random policy (§3.3.1); uses the reward.",
    build=krylov_features,
))
BEBF = register(Method(
    name="bebf",
    label="Bellman-error basis functions",
    description="Each feature the Bellman error of the current LSTD fixed point (eq. 3.11); uses the reward.",
    build=bebf_features,
))
