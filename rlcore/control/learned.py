"""One GRPI run as the Control page shows it (thesis Alg. 1, §4.3.1): the learned policy, its
evaluation (§4.3.1 step 4) beside the optimal policy's, the samples' coverage, and a rollout.

No Streamlit: the page's cached wrappers (appkit/control_cache.py) and ``python -m rlcore
export`` (a Control view recomputed from its settings file) compute the same numbers, with
one Generator as the CLI's ``grpi`` command: ``rng = default_rng(seed)``, then
``grpi(mdp, config, rng)``, then ``steps_to_goal(..., rng)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from ..sampling import TransitionTable
from .evaluation import HORIZON, StepsReport, expected_steps, steps_to_goal
from ..representations.pvf import CutTie
from .grpi import GRPIConfig, grpi


@dataclass(frozen=True, eq=False)
class Learned:
    """What the Control page shows of one GRPI run: the greedy ``policy``, ``q`` (``S x A``), the
    :class:`~rlcore.control.StepsReport`, the exact expected steps ``E[min(T, HORIZON)]`` from every
    state under the learned (``expected``) and the optimal (``optimal_expected``) policy, how often
    each state appears in ``D`` (``visits``, as ``s`` or ``s'``), LSPI's bookkeeping (how it
    ended: ``ending``, ``cycle_length``) and the PVFs' ``tie`` at the cut (None without one)."""

    policy: np.ndarray
    q: np.ndarray
    report: StepsReport
    expected: np.ndarray
    optimal_policy: np.ndarray
    optimal_expected: np.ndarray
    visits: np.ndarray
    n_samples: int
    goal_entries: int
    reward_samples: int
    iterations: int
    ending: str
    cycle_length: int
    tie: CutTie | None

    @property
    def converged(self) -> bool:
        return self.ending == "converged"

    def notes(self) -> list[str]:
        """What the page says about how the run ended: a cycle of LSPI's policies, a tie at the cut."""
        out = []
        if self.ending == "cycle":
            out.append(f"LSPI's greedy policies cycled through {self.cycle_length} policies and never settled: "
                       f"the policy shown is the one at the {self.iterations}-iteration cap (the cycle repeats for "
                       "ever; try LSPI's start from zero weights, another seed or another d).")
        if self.tie is not None:
            out.append(f"Tied eigenvalues at the cut: {self.tie.describe()}, so the basis is one choice among many "
                       f"(the solver's); the 'eigenspace' reading takes all {self.tie.last} tied-or-smoother "
                       "eigenvectors instead.")
        return out

    @property
    def values(self) -> np.ndarray:
        """``max_a Q(s, a)``: the learned values the policy map is coloured by."""
        return self.q.max(axis=1)


def learn_policy(mdp: FiniteMDP, config: GRPIConfig, rng: np.random.Generator, progress=None):
    """``grpi(mdp, config, rng)``, refused (InputError) when no sample reached the goal."""
    if mdp.terminal.all() or not mdp.terminal.any():
        raise InputError("The maze needs a goal cell and at least one other cell.")
    result = grpi(mdp, config, rng, progress=progress)
    if not mdp.terminal[result.data.s_next].any():
        raise InputError(f"The {config.num_walks} walks of {config.walk_length} steps never reached the goal, so "
                         "the samples say nothing about where it is: collect more (raise N or T).")
    return result


def run_grpi(mdp: FiniteMDP, config: GRPIConfig, seed: int, optimal_policy: np.ndarray, progress=None) -> Learned:
    """GRPI then §4.3.1's evaluation from ``default_rng(seed)``; ``optimal_policy`` (one action
    per state, :func:`rlcore.control.optimal_actions`) is evaluated beside the learned one."""
    rng = np.random.default_rng(seed)
    result = learn_policy(mdp, config, rng, progress)
    report = steps_to_goal(mdp, result.policy, rng, optimal_policy=optimal_policy)
    visits = np.bincount(result.data.s, minlength=mdp.n_states) + np.bincount(result.data.s_next,
                                                                                minlength=mdp.n_states)
    return Learned(result.policy, result.q, report, expected_steps(mdp, result.policy), optimal_policy,
                   expected_steps(mdp, optimal_policy), visits, len(result.data),
                   int(np.count_nonzero(mdp.terminal[result.data.s_next])), result.reward_samples,
                   result.iterations, result.ending, result.cycle_length, result.tie)


def rollout_path(mdp: FiniteMDP, policy: np.ndarray, seed: int, start: int, horizon: int = HORIZON) -> np.ndarray:
    """One rollout of the greedy ``policy`` (one action per state) from ``start``: the states
    visited, start first, at most ``horizon`` steps, stopped on entering the goal; seeded by
    ``(seed, start)``.  The dynamics are the MDP's (a move fails w.p. 0.1)."""
    table = TransitionTable.of(mdp)
    rng = np.random.default_rng([seed, start])
    path = [int(start)]
    state = np.array([start])
    while len(path) <= horizon and not mdp.terminal[state[0]]:
        u = rng.random(2)
        state, _, _ = table.step(state, policy[state], u[:1], u[1:])
        path.append(int(state[0]))
    return np.array(path)
