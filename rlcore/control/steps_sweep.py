"""Fig 4.8's sweep (§4.3.1): GRPI's exact average steps to the goal against the dimension d.

One point is one GRPI run (thesis Alg. 1) of one representation at one ``d`` and one seed,
scored by the learned greedy policy's *exact* expected steps to the goal, averaged over the
non-goal start cells (§4.3.1 step 4: :func:`rlcore.control.expected_steps`, each walk cut at
:data:`rlcore.control.HORIZON`).  Run ``r`` has seed ``seed + r`` for every method and ``d``,
so the curves are paired.  No Streamlit: the Control page's Fig 4.8 tab and ``python -m rlcore
export`` (its figure ``control_sweep_chart``) run the same points.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from .evaluation import expected_steps, optimal_actions
from .grpi import GRPIConfig
from .learned import learn_policy

#: The dimensions the Control page offers (Fig 4.8's axis).
FIG_DIMS = (5, 10, 20, 30, 40, 50, 60, 70, 80, 100)
#: The Control page refuses a sweep estimated above this many seconds in all (it runs in chunks
#: with progress); ``rlcore export`` refuses the same sweeps.
MAX_SWEEP_SECONDS = 240.0


def sweep_runs(methods: list[str], dims: list[int], runs: int, base: GRPIConfig, seed: int) -> list[dict]:
    """Every (method, d, run) of the sweep, method-major, as ``dict(config=..., seed=...)``:
    ``base`` with the method's own default hyperparameters at dimension ``d``, seed ``seed + r``."""
    return [dict(config=replace(base, method=m, dim=d, params=()), seed=seed + r)
            for m in methods for d in dims for r in range(runs)]


def exact_avg_steps(mdp: FiniteMDP, config: GRPIConfig, seed: int) -> float:
    """One point of the sweep: the exact average steps to the goal of GRPI's policy learned with
    ``default_rng(seed)`` (:func:`rlcore.control.learned.learn_policy`), or NaN when this run cannot
    be learned (d above the states the samples visited, no sample reached the goal)."""
    try:
        return avg_steps(mdp, learn_policy(mdp, config, np.random.default_rng(seed)).policy)
    except InputError:
        return float("nan")


def avg_steps(mdp: FiniteMDP, policy: np.ndarray) -> float:
    """``policy``'s (one action per state) exact expected steps to the goal, averaged over the
    non-goal start cells (§4.3.1 step 4, :func:`rlcore.control.expected_steps`)."""
    return float(expected_steps(mdp, policy)[~mdp.terminal].mean())


def optimal_avg_steps(mdp: FiniteMDP) -> float:
    """The optimal policy's exact average steps to the goal (Fig 4.8's dashed line)."""
    return avg_steps(mdp, optimal_actions(mdp))
