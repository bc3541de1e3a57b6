"""Heavy dependencies imported on first use, not when a module of rlcore is imported.

``sp = lazy.module("scipy.sparse")`` at the top of a module reads like ``import
scipy.sparse as sp`` but imports SciPy only when code first reads an attribute of ``sp``
(then caches it, so later reads cost a plain attribute lookup).  ``rlcore --help``, a
command's ``--help`` and a page that only lists methods then load numpy alone (issue 27;
scientific-python SPEC 1 lazy loading).  ``lazy.function("scipy.special", "expit")``
stands for ``from scipy.special import expit`` where the name is only called (a function,
or a class that is only instantiated); nothing is imported at module level.
"""

from __future__ import annotations

import importlib


class _Module:
    """A stand-in for module ``name``; the first attribute read imports it."""

    def __init__(self, name: str):
        self.__name = name

    def __getattr__(self, attr: str):
        value = getattr(importlib.import_module(self.__name), attr)
        setattr(self, attr, value)
        return value

    def __repr__(self) -> str:
        return f"<lazy module {self.__name!r}>"


def module(name: str) -> _Module:
    """Module ``name``, imported when one of its attributes is first read."""
    return _Module(name)


def function(module_name: str, name: str):
    """Function ``name`` of ``module_name``, imported on its first call."""
    def call(*args, **kwargs):
        return getattr(importlib.import_module(module_name), name)(*args, **kwargs)
    call.__name__ = call.__qualname__ = name
    call.__doc__ = f"{module_name}.{name}, imported on first call."
    return call
