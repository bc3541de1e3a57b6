"""Representations: every module of this package registers its methods on import.

New methods go in a module of their own here; importing the package imports them all,
so the CLI, the app and the tests see every registered method without a list to edit.
"""

from ..plugins import import_submodules
from .registry import REGISTRY, FeatureSpec, Method, Param, compute_features, get_method, register

import_submodules(__name__, __path__, skip=("registry", "common"))

__all__ = ["REGISTRY", "FeatureSpec", "Method", "Param", "compute_features", "get_method", "register"]
