"""The reference a single credit run is measured against: tabular TD(λ) / ET(λ) with α = β = n(s)^-d
(eq. 6.1-6.3; Alg. 2's expected trace, one row z(s) per state), written as the plainest numpy loop over
one stream's transitions."""

from __future__ import annotations

import time

import numpy as np


def lean_loop(n_states: int, streams, seed_index: int, lam: float, d: float,
              expected: bool) -> tuple[float, float, np.ndarray]:
    """Wall seconds, CPU seconds and the final values of one run on stream ``seed_index`` of ``streams``."""
    live = streams.active[seed_index]
    s_, r_, g_, s2_, first = (getattr(streams, k)[seed_index][live].tolist()
                              for k in ("s", "r", "discount", "s_next", "first"))
    V, e, n = np.zeros(n_states), np.zeros(n_states), [0] * n_states
    theta = np.zeros((n_states, n_states)) if expected else None      # row s = z(s)
    gamma_prev = 0.0
    start, cpu = time.perf_counter(), time.process_time()
    for t in range(len(s_)):
        s, s2 = s_[t], s2_[t]
        if first[t]:
            gamma_prev = 0.0
        n[s] += 1
        step = n[s] ** -d
        delta = r_[t] + g_[t] * V[s2] - V[s]
        e *= lam * gamma_prev
        e[s] += 1.0
        if expected:
            z = theta[s]
            z += step * (e - z)
            V += (step * delta) * z
        else:
            V += (step * delta) * e
        gamma_prev = g_[t]
    return time.perf_counter() - start, time.process_time() - cpu, V
