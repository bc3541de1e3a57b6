"""Adam's update (Kingma & Ba 2015), in place: the numpy trainers' optimiser (VGAE, the
count-based skip-gram engine)."""

from __future__ import annotations

import numpy as np

BETA1, BETA2, EPS = 0.9, 0.999, 1e-8


def adam_step(x: np.ndarray, grad: np.ndarray, mean: np.ndarray, var: np.ndarray, t: int, lr: float,
              ascend: bool = False) -> None:
    """One step on ``x`` at step ``t`` (from 1), in place with its moments ``mean`` and ``var``:

        m <- b1 m + (1 - b1) g,   v <- b2 v + (1 - b2) g^2,
        x <- x -/+ lr (m / (1 - b1^t)) / (sqrt(v / (1 - b2^t)) + eps)

    (``ascend``: ``+``, a step up the gradient of an objective to maximise).  The arrays keep
    their dtype (float32 stays float32)."""
    mean *= BETA1
    mean += (1 - BETA1) * grad
    var *= BETA2
    var += (1 - BETA2) * grad * grad
    step = lr * (mean / (1 - BETA1 ** t)) / (np.sqrt(var / (1 - BETA2 ** t)) + EPS)
    if ascend:
        x += step
    else:
        x -= step
