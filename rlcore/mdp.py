"""The finite MDP as explicit arrays.

A :class:`FiniteMDP` holds, for ``S`` states and ``A`` actions,

* ``P[a]``: a sparse ``S x S`` matrix, ``P[a][s, s'] = Pr(s' | s, a)`` (rows sum to 1),
* ``R_sas[a]``: a sparse ``S x S`` matrix of the expected reward of the transition
  ``s -a-> s'`` (same sparsity as ``P[a]``), so ``R[s, a] = sum_s' P R_sas``,
* ``terminal``: a boolean mask; terminal states are absorbing with reward 0,
* ``gamma``: the discount in (0, 1].

Termination is carried by the discount, as in dm_env: a transition into a terminal
state has discount 0, every other one ``gamma``.  With that convention the Bellman
equation of a policy ``pi`` (thesis eq. 2.13) is

    V = r_pi + gamma * P_pi diag(1 - terminal) V,

which every solver in :mod:`rlcore.solvers` solves as plain linear algebra.

P is sparse because mazes of the thesis reach 5,000 states (the three-room of
§4.3.3) and the benchmarks 100,000: a dense ``A x S x S`` tensor would not fit.
``P_dense()`` gives the textbook ``P[a, s, s']`` array for small problems.

Stochastic rewards (the open world and multi-chain of §6.4) are given per state in
``reward_noise``: for every state listed, the reward of any action taken there is
drawn from a finite distribution whose mean is the expected reward in ``R_sas``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _lazy as lazy
from .errors import InputError

sp = lazy.module("scipy.sparse")


@dataclass(frozen=True, eq=False)
class FiniteMDP:
    """A finite MDP with sparse transitions; see the module docstring for the fields.

    ``coords[s]`` is the ``(row, col)`` cell of state ``s`` on a grid of shape
    ``grid_shape`` (``(-1, -1)`` for a state that is not a cell, like the absorbing
    end state of the open world); ``labels[s]`` names each state;
    ``default_policy`` is the environment's own behaviour policy (``S x A``), used
    where the thesis speaks of "the random policy" and that is not uniform over
    actions (the open world moves only right or down); ``start`` is the start
    distribution, or ``None`` for uniform over non-terminal states;
    ``action_names`` and ``action_deltas`` describe the actions for drawing
    arrows; ``walls`` is the grid's wall mask and ``positions`` (``S x 2``) a
    drawing layout for environments that are graphs, not grids.
    """

    P: tuple
    R_sas: tuple
    terminal: np.ndarray
    gamma: float
    name: str = "mdp"
    coords: np.ndarray | None = None
    grid_shape: tuple[int, int] | None = None
    labels: tuple[str, ...] | None = None
    default_policy: np.ndarray | None = None
    start: np.ndarray | None = None
    reward_noise: tuple = ()
    action_names: tuple[str, ...] = ()
    action_deltas: tuple[tuple[int, int], ...] = ()
    walls: np.ndarray | None = field(default=None)
    positions: np.ndarray | None = None

    def __post_init__(self):
        if not 0.0 < float(self.gamma) <= 1.0:
            raise InputError(f"gamma must be in (0, 1], got {self.gamma}.")
        P = tuple(sp.csr_matrix(p, dtype=float) for p in self.P)
        R = tuple(sp.csr_matrix(r, dtype=float) for r in self.R_sas)
        object.__setattr__(self, "P", P)
        object.__setattr__(self, "R_sas", R)
        object.__setattr__(self, "terminal", np.asarray(self.terminal, dtype=bool))
        if len(P) == 0 or len(P) != len(R):
            raise ValueError("P and R_sas need one matrix per action")
        n = self.terminal.shape[0]
        for p in P:
            if p.shape != (n, n):
                raise ValueError("every P[a] must be S x S")
            if not np.allclose(np.asarray(p.sum(axis=1)).ravel(), 1.0, atol=1e-9):
                raise ValueError("rows of P[a] must sum to 1")

    @property
    def n_states(self) -> int:
        return int(self.terminal.shape[0])

    @property
    def n_actions(self) -> int:
        return len(self.P)

    @property
    def R(self) -> np.ndarray:
        """Expected reward ``R[s, a] = sum_s' P[a][s, s'] R_sas[a][s, s']``."""
        return np.stack(
            [np.asarray(p.multiply(r).sum(axis=1)).ravel() for p, r in zip(self.P, self.R_sas)],
            axis=1,
        )

    @property
    def continuation(self) -> np.ndarray:
        """``1 - terminal`` as floats: the per-state factor of the discount on entering it."""
        return 1.0 - self.terminal.astype(float)

    def P_dense(self) -> np.ndarray:
        """The dense ``P[a, s, s']`` tensor (small MDPs only)."""
        return np.stack([p.toarray() for p in self.P])

    def policy_matrix(self, pi: np.ndarray) -> sp.csr_matrix:
        """``P_pi[s, s'] = sum_a pi[s, a] P[a][s, s']``."""
        pi = np.asarray(pi, dtype=float)
        out = sp.csr_matrix((self.n_states, self.n_states))
        for a, p in enumerate(self.P):
            out = out + sp.diags(pi[:, a]) @ p
        return sp.csr_matrix(out)

    def continuing_matrix(self, pi: np.ndarray) -> sp.csr_matrix:
        """``M_pi = P_pi diag(1 - terminal)``: the transitions that carry value onward,
        so that ``V_pi = r_pi + gamma M_pi V_pi`` (module docstring)."""
        return sp.csr_matrix(self.policy_matrix(pi) @ sp.diags(self.continuation))

    def policy_reward(self, pi: np.ndarray) -> np.ndarray:
        """``r_pi[s] = sum_a pi[s, a] R[s, a]``."""
        return np.sum(np.asarray(pi, dtype=float) * self.R, axis=1)

    def uniform_policy(self) -> np.ndarray:
        """The environment's "random policy": ``default_policy`` or uniform over actions."""
        if self.default_policy is not None:
            return np.asarray(self.default_policy, dtype=float)
        return np.full((self.n_states, self.n_actions), 1.0 / self.n_actions)

    def start_distribution(self) -> np.ndarray:
        """Start distribution: ``start`` or uniform over the non-terminal states."""
        if self.start is not None:
            return np.asarray(self.start, dtype=float)
        w = self.continuation
        return w / w.sum()

    def state_names(self) -> list[str]:
        if self.labels is not None:
            return list(self.labels)
        return [str(s) for s in range(self.n_states)]


def from_dense(P: np.ndarray, R_sas: np.ndarray, terminal, gamma: float, **kwargs) -> FiniteMDP:
    """Build a :class:`FiniteMDP` from dense ``P[a, s, s']`` and ``R_sas[a, s, s']``."""
    P = np.asarray(P, dtype=float)
    R_sas = np.broadcast_to(np.asarray(R_sas, dtype=float), P.shape)
    return FiniteMDP(
        P=tuple(sp.csr_matrix(p) for p in P),
        R_sas=tuple(sp.csr_matrix(np.where(p > 0, r, 0.0)) for p, r in zip(P, R_sas)),
        terminal=np.asarray(terminal, dtype=bool),
        gamma=gamma,
        **kwargs,
    )
