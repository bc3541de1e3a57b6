"""The representation interface: a registry of feature constructors and their specs.

A method maps ``(mdp, dim, rng, params) -> features``, an ``S x dim`` array with one
row per state.  A method learned from samples (``uses_data``) also accepts
``data=``: a :class:`~rlcore.sampling.Transitions` set ``D`` to learn from (GRPI's
``embed(D, d)``, thesis Alg. 1 in §4.3) instead of the samples it would draw itself.  Each method declares its hyperparameters once, as :class:`Param`
records with defaults, bounds and help text: the CLI builds its flags from them, the
app its widgets, and the tests their default settings, so defaults live in one place.

A :class:`FeatureSpec` names a method, a dimension, a seed and hyperparameter values;
it is frozen, hashable (a cache key) and validated when built, with every problem
reported as :class:`~rlcore.errors.InputError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from ..plugins import Registry
from ..threads import blas_threads
from ..sampling import Transitions


@dataclass(frozen=True)
class Param:
    """One hyperparameter: type, default, bounds (inclusive unless ``*_open``), help.

    A float must be finite (NaN passes every comparison, so it is refused first); ``high``
    caps the parameters that scale the work (epochs, walks, ...) so that one request stays
    within the README's budgets, and the CLI, the app's widgets and the tests share it.
    """

    name: str
    default: Any
    help: str
    kind: type = float
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple | None = None

    def check(self, value: Any) -> Any:
        """``value`` coerced to ``kind``; raises InputError when out of bounds."""
        try:
            if self.kind is bool and isinstance(value, str):
                value = value.strip().lower() in ("1", "true", "yes")
            elif self.kind is int and isinstance(value, float) and not value.is_integer():
                raise ValueError
            value = self.kind(value)
        except (TypeError, ValueError):
            raise InputError(f"{self.name} must be of type {self.kind.__name__}, got {value!r}.") from None
        if self.kind is float and not math.isfinite(value):
            raise InputError(f"{self.name} must be a finite number, got {value}.")
        if self.choices is not None and value not in self.choices:
            raise InputError(f"{self.name} must be one of {', '.join(map(str, self.choices))}; got {value!r}.")
        if self.low is not None and (value <= self.low if self.low_open else value < self.low):
            bound = "greater than" if self.low_open else "at least"
            raise InputError(f"{self.name} must be {bound} {self.low}, got {value}.")
        if self.high is not None and value > self.high:
            raise InputError(f"{self.name} must be at most {self.high}, got {value}.")
        return value


@dataclass(frozen=True)
class Method:
    """A registered representation; ``max_dim(mdp, params)`` bounds the dimension.

    ``dim_step`` is the spacing of valid dimensions (GraphWave's come in pairs);
    ``nested`` says that the first ``d`` columns of the features at dimension ``D > d``
    are the features at dimension ``d`` (PVFs), so a curve over ``d`` needs one build.
    ``uses_data`` says that ``build`` takes ``data=`` (a sample set to learn from).
    """

    name: str
    label: str
    description: str
    build: Callable[[FiniteMDP, int, np.random.Generator, dict], np.ndarray]
    params: tuple[Param, ...] = ()
    max_dim: Callable[[FiniteMDP, dict], int] = lambda mdp, params: mdp.n_states
    min_dim: int = 1
    dim_step: int = 1
    nested: bool = False
    uses_data: bool = False

    def defaults(self) -> dict:
        return {p.name: p.default for p in self.params}


REGISTRY: Registry = Registry("method")


def register(method: Method) -> Method:
    """Add ``method`` to the registry (module import time)."""
    return REGISTRY.add(method.name, method)


def get_method(name: str) -> Method:
    return REGISTRY.lookup(name)


@dataclass(frozen=True)
class FeatureSpec:
    """Which features to build: method, dimension, seed, hyperparameters (sorted pairs).

    Omitted hyperparameters take the method's defaults, so two specs that mean the
    same features compare (and hash) equal.
    """

    method: str
    dim: int
    seed: int = 0
    params: tuple[tuple[str, Any], ...] = field(default=())

    def __post_init__(self):
        method = get_method(self.method)
        given = dict(self.params)
        unknown = sorted(set(given) - {p.name for p in method.params})
        if unknown:
            raise InputError(f"{self.method} has no parameter {unknown[0]!r}.")
        full = {p.name: p.check(given.get(p.name, p.default)) for p in method.params}
        object.__setattr__(self, "params", tuple(sorted(full.items())))
        if isinstance(self.dim, bool) or not isinstance(self.dim, (int, np.integer)):
            raise InputError(f"The dimension must be a whole number, got {self.dim!r}.")
        if self.dim < method.min_dim:
            raise InputError(f"The dimension must be at least {method.min_dim}, got {self.dim}.")
        if not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise InputError(f"The seed must be a non-negative whole number, got {self.seed!r}.")

    @classmethod
    def of(cls, method: str, dim: int, seed: int = 0, **params) -> "FeatureSpec":
        return cls(method, int(dim), int(seed), tuple(sorted(params.items())))

    @property
    def kwargs(self) -> dict:
        return dict(self.params)


def check_dimension(mdp: FiniteMDP, spec: FeatureSpec) -> None:
    """Raise InputError when ``spec.dim`` exceeds what the method gives on ``mdp``."""
    method = get_method(spec.method)
    top = method.max_dim(mdp, spec.kwargs)
    if spec.dim > top:
        raise InputError(
            f"{method.label} gives at most {top} dimensions on this environment "
            f"({mdp.n_states} states); got {spec.dim}."
        )


def compute_features(mdp: FiniteMDP, spec: FeatureSpec, data: "Transitions | None" = None) -> np.ndarray:
    """The ``S x dim`` features of ``spec`` on ``mdp``; same spec (and data), same numbers.

    With ``data`` (a :class:`~rlcore.sampling.Transitions` set ``D``), methods that learn
    from samples (``uses_data``) learn from exactly those samples: the estimated graph
    of ``D`` (``graph = "estimated"``), state2vec's trajectories, the SR's estimate.
    Methods that use no samples (one-hot, random, the ground-truth graph's PVFs, ...)
    ignore it.
    """
    check_dimension(mdp, spec)
    rng = np.random.default_rng(spec.seed)
    method = get_method(spec.method)
    extra = {"data": data} if data is not None and method.uses_data else {}
    with blas_threads(mdp.n_states):
        features = np.asarray(method.build(mdp, spec.dim, rng, spec.kwargs, **extra), dtype=float)
    if features.shape != (mdp.n_states, spec.dim):
        raise RuntimeError(f"{spec.method} returned shape {features.shape}, expected {(mdp.n_states, spec.dim)}")
    bad = ~np.isfinite(features).all(axis=1)
    if bad.any():
        raise InputError(f"{method.label} gave non-finite features for {int(bad.sum())} of {mdp.n_states} "
                         f"states with {dict(spec.params)}; try other hyperparameters (e.g. a smaller "
                         f"learning rate or scale).")
    return features
