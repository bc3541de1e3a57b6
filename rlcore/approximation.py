"""Linear value-function approximation by least squares (thesis eq. 4.10, 5.2).

``theta = argmin_theta ||Phi theta - V||^2`` (minimum-norm solution when ``Phi`` is
rank deficient), fitted values ``V^ = Phi theta`` and the mean squared error
``MSE = (1/|S|) sum_s (V^(s) - V(s))^2`` over every state, terminal states (value 0)
included.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .threads import blas_threads


@dataclass(frozen=True, eq=False)
class Fit:
    weights: np.ndarray
    fitted: np.ndarray
    mse: float


def least_squares_fit(features: np.ndarray, values: np.ndarray) -> Fit:
    """Project ``values`` on the span of the columns of ``features`` (eq. 4.10)."""
    Phi = np.asarray(features, dtype=float)
    V = np.asarray(values, dtype=float)
    with blas_threads(Phi.shape[0]):
        theta, *_ = np.linalg.lstsq(Phi, V, rcond=None)
        fitted = Phi @ theta
    return Fit(theta, fitted, float(np.mean((fitted - V) ** 2)))


def mse_by_dimension(features: np.ndarray, values: np.ndarray, dims) -> np.ndarray:
    """MSE of the fit on the first ``d`` columns, for each ``d`` in ``dims`` (nested bases)."""
    return np.array([least_squares_fit(features[:, :d], values).mse for d in dims])
