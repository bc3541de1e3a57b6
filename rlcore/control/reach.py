"""Do GRPI's samples reach the goal?  Measured from the walks themselves (thesis Alg. 1, phase 1).

LSPI learns the goal only from transitions that carry its reward: when none of the ``N x T``
samples enters the goal, ``b = 0`` in LSPI's system, so ``theta = 0`` and the greedy policy is
action 0 everywhere (:mod:`rlcore.control.grpi`).  On a maze with a start cell every walk starts
there, so a goal far from it may never be entered by the default 100 x 100 samples.

:func:`goal_entries` replays the collection a GRPI run of ``(config, seed)`` makes (the same
Generator: ``default_rng(seed).spawn(3)[0]``, the same behaviour and goal rule) and counts the
transitions into the goal, so the number before a run is the run's own.  :func:`smallest_reaching`
replays it for growing ``N x T`` on a ladder and returns the first that enters the goal.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..mdp import FiniteMDP
from .collection import collect
from .grpi import MAX_SAMPLES, GRPIConfig

#: The values of N and of T tried (each pair with N x T <= MAX_SAMPLES, smallest product first).
SAMPLE_LADDER = (10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10_000)
#: Most transitions one search simulates (about 1.5 s on the app's server): a goal no ladder
#: pair reaches within it is reported as not reached.
MAX_SEARCH_SAMPLES = 4_000_000


@dataclass(frozen=True)
class Reach:
    """``num_walks x walk_length`` samples of a run entered the goal ``goal_entries`` times."""

    num_walks: int
    walk_length: int
    goal_entries: int

    @property
    def samples(self) -> int:
        return self.num_walks * self.walk_length


def collection_of(mdp: FiniteMDP, config: GRPIConfig, seed: int):
    """The sample set ``D`` that ``grpi(mdp, config, default_rng(seed))`` collects (its first
    spawned Generator; :func:`rlcore.control.grpi.grpi`)."""
    collect_rng = np.random.default_rng(seed).spawn(3)[0]
    p, q = config.walk_bias
    return collect(mdp, config.num_walks, config.walk_length, collect_rng, config.walk_sampling, config.on_goal, p, q)


def goal_entries(mdp: FiniteMDP, config: GRPIConfig, seed: int) -> int:
    """Transitions into a goal (terminal) state among the samples of the run ``(config, seed)``."""
    data = collection_of(mdp, config, seed)
    return int(np.count_nonzero(mdp.terminal[data.s_next]))


def ladder(largest: int = MAX_SAMPLES) -> list[tuple[int, int]]:
    """``(N, T)`` pairs of :data:`SAMPLE_LADDER` with ``N x T <= largest``, by product, then longer
    walks first (a walk from a fixed start needs length to get far)."""
    pairs = [(n, t) for n in SAMPLE_LADDER for t in SAMPLE_LADDER if n * t <= largest]
    return sorted(pairs, key=lambda nt: (nt[0] * nt[1], -nt[1]))


def smallest_reaching(mdp: FiniteMDP, config: GRPIConfig, seed: int, min_entries: int = 1,
                      budget: int = MAX_SEARCH_SAMPLES) -> Reach | None:
    """The first ``(N, T)`` of :func:`ladder` whose samples (``config`` with that N and T, the same
    ``seed``) enter the goal at least ``min_entries`` times; None when none does within ``budget``
    simulated transitions (counted as ``N x T``, a bound of what the walks cost)."""
    spent = 0
    for n, t in ladder():
        spent += n * t
        if spent > budget:
            return None
        entries = goal_entries(mdp, replace(config, num_walks=n, walk_length=t), seed)
        if entries >= min_entries:
            return Reach(n, t, entries)
    return None


def searched_samples(budget: int = MAX_SEARCH_SAMPLES) -> int:
    """The largest ``N x T`` :func:`smallest_reaching` tries within ``budget``."""
    spent, largest = 0, 0
    for n, t in ladder():
        spent += n * t
        if spent > budget:
            break
        largest = n * t
    return largest
