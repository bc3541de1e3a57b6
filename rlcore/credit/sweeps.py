"""Sweep tasks of the tabular multi-chain (Fig 6.4 and 6.6, §6.4.2), for :func:`rlcore.run_sweep`.

A worker process unpickles a task by importing its module: these live here, beside the
learners, rather than in :mod:`rlcore.studies.credit` (which imports plotly and the other
studies, about 2.4 s of CPU per worker on the 2-core machine, against about 1 s for
``rlcore``).  The studies use and re-export them.
"""

from __future__ import annotations

import numpy as np

from ..environments import multichain_mdp
from .engine import run_prediction
from .learners import et, td
from .schedules import per_visit

LAMBDAS = (0.0, 0.5, 0.8, 0.9, 0.95, 1.0)
EXPONENTS = (0.5, 0.8, 0.9, 1.0)


def multichain_sweep(m: int, n: int, seeds: list, n_episodes: int, lambdas=LAMBDAS, exponents=EXPONENTS,
                     step_size: str = "per-step") -> dict:
    """RMSE after ``n_episodes`` of TD(lambda) and ET(lambda) for every (lambda, d), per seed.

    Step sizes ``alpha = beta = n_t(S_t)^-d`` (Fig 6.6's caption), ``alpha`` read
    ``step_size`` (per step, or ``n_t(i)^-d`` per weight: :mod:`rlcore.credit.learners`).
    Returns ``rmse[learner][lambda][d][seed]`` (learner 0 = TD, 1 = ET) and the diverged count.
    Runs in float32 (values below 10, errors above 1e-3: rounding is 4 orders smaller).
    """
    mdp = multichain_mdp(m, n)
    configs = [make(lam, per_visit(d), step_size=step_size) for make in (td, et) for lam in lambdas for d in exponents]
    res = run_prediction(mdp, configs, seeds, n_episodes, dtype=np.float32)
    r = np.where(res.diverged, np.inf, res.rmse).reshape(2, len(lambdas), len(exponents), len(seeds))
    return {"m": m, "step_size": step_size, "rmse": r.tolist(), "diverged": int(res.diverged.sum())}


def multichain_sweep_cost(config: dict) -> float:
    """Relative cost of a :func:`multichain_sweep` task (``run_sweep``'s ``cost``): its number of
    chain states ``m n``; ET's expected-trace rows are that wide, so the largest m dominates."""
    return float(config["m"] * config["n"])
