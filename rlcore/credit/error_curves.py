"""The error of TD(0), TD(lambda) and ET(lambda, eta) against episodes, paired over seeds (§6.4, Fig 6.1-6.2).

The Credit page's animation shows one seed; whether ET(lambda) is ahead of TD(lambda) on a maze
is a statement about many.  :func:`error_curves` runs the three learners of the animation on the
episodes of ``n_seeds`` seeds, *paired*: seed ``s`` gives every learner the same episodes
(one :func:`rlcore.credit.run_prediction` call, one stream per seed), and the first seed is the
animation's own.  The error after episode ``k`` is the thesis's RMSE over the non-terminal states
against the exact values ``V_pi`` of the sampling policy (§6.4.2).

The comparison is made on the paired difference of two learners, seed by seed,

    D_s(k) = RMSE_ET,s(k) - RMSE_other,s(k),   mean_D(k) +- Z_BAND * se_D(k),
    se_D(k) = std_s(D_s(k)) / sqrt(n_seeds),

which removes the episodes' own variation (both learners saw the same ones); the band of each
curve alone would be wider and hide a difference the pairing shows.  :func:`verdict` reads the
band at the last episode: ET is *ahead* when the whole band is below 0, *behind* when it is
above, and there is *no clear difference* when it holds 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from .engine import THETA_BUDGET, run_prediction, seed_generators
from .learners import et, td
from .schedules import Schedule, per_episode
from .trajectories import sample_streams

#: Seeds the page's error panel averages over (fewer where they would exceed :data:`ERROR_SECONDS`).
ERROR_SEEDS = 20
#: Fewest seeds that give a standard error.
MIN_SEEDS = 2
#: Half-width of the band in standard errors of the paired difference (about a 95 % interval).
Z_BAND = 2.0
#: Budget of the panel's learning, seconds (the animation's run has its own, ``animation.LEARN_SECONDS``;
#: both within ``rlcore.budgets.BUDGET_SECONDS``).
ERROR_SECONDS = 6.0
#: Cost of one step of a batched learner, ``a + b * runs * S`` seconds: about twice the CPU time measured by
#: bench/bench_credit_errors.py on the 2-core machine (20 us a step for 60 runs on 104 states), which
#: leaves room for a busy machine, as ``animation.STEP_COST`` does.
ERROR_STEP_COST = (40e-6, 2e-9)
VERDICTS = ("ahead", "behind", "no clear difference")


@dataclass(frozen=True, eq=False)
class ErrorCurves:
    """``rmse[l, i, k]``: learner ``l``'s RMSE after episode ``k + 1`` on seed ``seeds[i]``."""

    labels: list
    seeds: list
    rmse: np.ndarray
    requested_seeds: int

    @property
    def n_episodes(self) -> int:
        return self.rmse.shape[2]

    def mean(self) -> np.ndarray:
        """Each learner's mean RMSE over the seeds, ``3 x K``."""
        return self.rmse.mean(axis=1)

    def difference(self, a: int, b: int) -> tuple[np.ndarray, np.ndarray]:
        """``(mean, se)`` over the seeds of the paired difference ``rmse[a] - rmse[b]``, per episode."""
        return paired_difference(self.rmse[a], self.rmse[b])


def paired_difference(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard error over the seeds (axis 0) of ``a - b``, seed by seed (same episodes)."""
    d = np.asarray(a, float) - np.asarray(b, float)
    n = d.shape[0]
    if n < MIN_SEEDS:
        raise InputError(f"A standard error needs at least {MIN_SEEDS} seeds, got {n}.")
    return d.mean(axis=0), d.std(axis=0, ddof=1) / np.sqrt(n)


def verdict(mean: float, se: float, z: float = Z_BAND) -> str:
    """``"ahead"`` (ET's error lower: the band ``mean +- z se`` of ``ET - other`` below 0), ``"behind"``
    (above 0) or ``"no clear difference"`` (the band holds 0)."""
    if mean + z * se < 0:
        return VERDICTS[0]
    if mean - z * se > 0:
        return VERDICTS[1]
    return VERDICTS[2]


def statement(curves: ErrorCurves, z: float = Z_BAND) -> str:
    """The page's sentence on ET(lambda) against TD(lambda) and TD(0) after the last episode, from the bands."""
    et_label = curves.labels[2]
    parts = []
    for other in (1, 0):
        mean, se = (x[-1] for x in curves.difference(2, other))
        word = verdict(mean, se, z)
        gap = f"{et_label} − {curves.labels[other]} = {mean:+.3g} ± {se:.2g}"
        if word == "no clear difference":
            parts.append(f"no clear difference from {curves.labels[other]} ({gap})")
        else:
            parts.append(f"{'ahead of' if word == 'ahead' else 'behind'} {curves.labels[other]} ({gap})")
    return (f"After episode {curves.n_episodes}, {et_label} is " + "; ".join(parts) +
            f": RMSE, mean ± s.e. of the paired difference over {len(curves.seeds)} seeds "
            f"({curves.seeds[0]}–{curves.seeds[-1]}); 'ahead'/'behind' when ± {z:g} s.e. excludes 0.")


def error_seconds(n_states: int, n_steps: int, n_runs: int) -> float:
    """Estimated seconds of :func:`error_curves`' learning: ``n_steps`` steps (the longest seed's) of
    the batched learners, whose per-step cost grows with ``n_runs * S`` (:data:`ERROR_STEP_COST`)."""
    a, b = ERROR_STEP_COST
    return 2 * n_steps * (a + b * n_runs * n_states)


def seeds_that_fit(n_states: int, steps_of_seed: np.ndarray, wanted: int) -> int:
    """The most seeds (up to ``wanted``) whose learning fits :data:`ERROR_SECONDS` and whose expected
    traces (``S x S`` float64 per ET run) fit one batch (``THETA_BUDGET``); 0 when not :data:`MIN_SEEDS`."""
    for n in range(wanted, MIN_SEEDS - 1, -1):
        steps = int(np.max(steps_of_seed[:n]))
        if error_seconds(n_states, steps, 3 * n) <= ERROR_SECONDS and n * n_states ** 2 * 8 <= THETA_BUDGET:
            return n
    return 0


def paired_error_curves(mdp: FiniteMDP, n_episodes: int, seed: int = 0, lam: float = 0.9, eta: float = 0.0,
                        alpha: Schedule | None = None, beta: Schedule | None = None, n_seeds: int = ERROR_SEEDS,
                        policy: np.ndarray | None = None, max_steps: int = 1000) -> ErrorCurves:
    """TD(0), TD(lambda), ET(lambda, eta) on the episodes of seeds ``seed, seed + 1, ...``, paired.

    As many of the ``n_seeds`` seeds as fit the panel's budget (:func:`seeds_that_fit`; the episodes
    are sampled first, cheaply, so the estimate counts the real steps).  Raises InputError when not
    even :data:`MIN_SEEDS` fit, or when the values diverge.
    """
    alpha = per_episode() if alpha is None else alpha
    pi = mdp.uniform_policy() if policy is None else policy
    seeds = list(range(seed, seed + n_seeds))
    streams = sample_streams(mdp, n_episodes, seed_generators(seeds), pi, max_steps)
    steps = streams.active.sum(axis=1)
    fits = seeds_that_fit(mdp.n_states, np.maximum.accumulate(steps), n_seeds)
    if fits == 0:
        traces = MIN_SEEDS * mdp.n_states ** 2 * 8
        cost = (f"ET's expected traces for {MIN_SEEDS} seeds would take {traces / 2**20:,.0f} MB (the panel's limit "
                f"is {THETA_BUDGET // 2**20} MB)" if traces > THETA_BUDGET else
                f"about {error_seconds(mdp.n_states, int(steps[:MIN_SEEDS].max()), 3 * MIN_SEEDS):.0f} s of learning "
                f"(its budget is {ERROR_SECONDS:g} s)")
        raise InputError(f"The error panel needs at least {MIN_SEEDS} seeds of {n_episodes} episodes on "
                         f"{mdp.n_states:,} states: {cost}. Use "
                         + ("a smaller maze." if traces > THETA_BUDGET else "fewer episodes or a smaller maze."))
    if fits < n_seeds:
        seeds = seeds[:fits]
        streams = sample_streams(mdp, n_episodes, seed_generators(seeds), pi, max_steps)
    configs = [td(0.0, alpha), td(lam, alpha), et(lam, alpha, eta, beta=beta)]
    res = run_prediction(mdp, configs, seeds, n_episodes, policy=pi, record_curves=True, streams=streams)
    if res.diverged.any():
        raise InputError("The values diverged (non-finite or beyond 1e6): use smaller or decaying step sizes.")
    labels = ["TD(0)", configs[1].label, configs[2].label]
    return ErrorCurves(labels, seeds, res.by_config(res.curves), n_seeds)
