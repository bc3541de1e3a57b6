"""Baseline representations: one-hot (tabular) and random features (§4.3.1).

* ``onehot``: ``phi(s) = e_s``, exactly ``|S|`` dimensions; least squares then fits any
  value function exactly.
* ``random``: i.i.d. standard normal features, the baseline of Fig 4.8.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from .registry import Method, register


def onehot_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict) -> np.ndarray:
    if dim != mdp.n_states:
        raise InputError(f"One-hot features have exactly {mdp.n_states} dimensions here (one per state); got {dim}.")
    return np.eye(mdp.n_states)


def random_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict) -> np.ndarray:
    return rng.standard_normal((mdp.n_states, dim))


ONEHOT = register(Method(
    name="onehot", label="One-hot (tabular)",
    description="One indicator per state: the tabular representation.",
    build=onehot_features,
))
RANDOM = register(Method(
    name="random", label="Random features",
    description="Independent standard-normal features: the baseline of Fig 4.8.",
    build=random_features,
))
