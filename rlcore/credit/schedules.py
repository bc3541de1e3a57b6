"""Step-size schedules of Chapter 6: constant, per episode, per state visit.

A schedule gives the step size of one update as

    alpha = scale * count ** (-exponent),

where ``count`` is

* ``1`` for ``"constant"`` (so ``alpha = scale``; §6.4.2, linear multi-chain),
* the episode number ``k = 1, 2, ...`` for ``"episode"`` (``alpha = 1/sqrt(k)`` with
  the default exponent 0.5; §6.4.1, the open world),
* the visit count ``n_t(S_t)`` for ``"visits"`` (``alpha = n_t(S_t)^-d``; §6.4.2 and
  the caption of Fig 6.6).  The visit is counted before the step, so a first visit
  has step size ``scale``: Fig 6.6 defines ``n_t(s) = sum_{i=0}^t I(S_i = s)``, which
  includes the current time step.

The expected-trace step size beta follows alpha's schedule unless given
(:func:`resolve_beta`).  ``beta = Schedule("visits", exponent=1)`` makes the tabular
expected trace the empirical mean of the traces seen at each state (Proposition 2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

KINDS = ("constant", "episode", "visits")


@dataclass(frozen=True)
class Schedule:
    """``alpha = scale * count ** -exponent``; see the module docstring for ``count``."""

    kind: str = "constant"
    scale: float = 0.1
    exponent: float = 0.5

    def __post_init__(self):
        if self.kind not in KINDS:
            raise InputError(f"The step-size schedule must be one of {', '.join(KINDS)}; got {self.kind!r}.")
        if not np.isfinite(self.scale) or self.scale <= 0.0:
            raise InputError(f"Step sizes must be positive; got a scale of {self.scale}.")
        if not np.isfinite(self.exponent) or self.exponent < 0.0:
            raise InputError(f"The step-size exponent must be non-negative; got {self.exponent}.")

    @property
    def code(self) -> int:
        """Index into :data:`KINDS`, used by the vectorised learners."""
        return KINDS.index(self.kind)


def constant(alpha: float) -> Schedule:
    return Schedule("constant", alpha, 0.0)


def per_episode(exponent: float = 0.5, scale: float = 1.0) -> Schedule:
    """``alpha = scale / k**exponent`` with ``k`` the episode number (§6.4.1: 1/sqrt(k))."""
    return Schedule("episode", scale, exponent)


def per_visit(exponent: float, scale: float = 1.0) -> Schedule:
    """``alpha = scale * n_t(S_t)**-exponent`` (§6.4.2, Fig 6.6)."""
    return Schedule("visits", scale, exponent)


def resolve_beta(alpha: Schedule, beta: Schedule | None) -> Schedule:
    """beta follows alpha's schedule unless set."""
    return alpha if beta is None else beta


@dataclass(frozen=True, eq=False)
class ScheduleArrays:
    """Per-run schedules of a batch of learners, as arrays of shape ``(B,)``."""

    code: np.ndarray
    scale: np.ndarray
    exponent: np.ndarray

    @classmethod
    def of(cls, schedules: list[Schedule]) -> "ScheduleArrays":
        return cls(np.array([s.code for s in schedules]), np.array([s.scale for s in schedules], float),
                   np.array([s.exponent for s in schedules], float))

    def __call__(self, episode: np.ndarray, visits: np.ndarray) -> np.ndarray:
        """Step sizes for runs at episode ``episode`` (B,) having visited the state ``visits`` (B,) times."""
        count = np.where(self.code == 2, visits, np.where(self.code == 1, episode, 1.0))
        return self.scale * np.power(count, -self.exponent)
