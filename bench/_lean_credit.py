"""The reference a credit run is measured against: tabular TD(λ) / ET(λ) with step sizes n(s)^-d
(eq. 6.1-6.3; Alg. 2's expected trace, one row z(s) per state), written as the plainest numpy loop over
one stream's transitions.  Per step (α = β = n(S_t)^-d, the default) or per weight (α_i = n(i)^-d, each
weight its own, β = n(S_t)^-d): the two readings of the step size (REPRODUCTION.md, Fig 6.4)."""

from __future__ import annotations

import time

import numpy as np


def lean_loop(n_states: int, streams, seed_index: int, lam: float, d: float,
              expected: bool, per_weight: bool = False) -> tuple[float, float, np.ndarray]:
    """Wall seconds, CPU seconds and the final values of one run on stream ``seed_index`` of ``streams``."""
    live = streams.active[seed_index]
    s_, r_, g_, s2_, first = (getattr(streams, k)[seed_index][live].tolist()
                              for k in ("s", "r", "discount", "s_next", "first"))
    V, e, n = np.zeros(n_states), np.zeros(n_states), [0] * n_states
    theta = np.zeros((n_states, n_states)) if expected else None      # row s = z(s)
    alpha = np.ones(n_states) if per_weight else None                  # alpha_i = n(i)^-d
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
        trace = e
        if expected:
            trace = theta[s]
            trace += step * (e - trace)
        if per_weight:
            alpha[s] = step
            V += delta * (alpha * trace)
        else:
            V += (step * delta) * trace
        gamma_prev = g_[t]
    return time.perf_counter() - start, time.process_time() - cpu, V
