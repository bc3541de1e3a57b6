"""Representations: every module of this package registers its methods on import.

New methods go in a module of their own here; importing the package imports them all,
so the CLI, the app and the tests see every registered method without a list to edit.
"""

import importlib
import pkgutil

from .registry import REGISTRY, FeatureSpec, Method, Param, compute_features, get_method, register

for _info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
    if _info.name not in ("registry", "common"):
        importlib.import_module(f"{__name__}.{_info.name}")

__all__ = ["REGISTRY", "FeatureSpec", "Method", "Param", "compute_features", "get_method", "register"]
