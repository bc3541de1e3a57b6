"""Registries filled by modules on import: representations, studies, CLI commands.

A package lists no modules by hand: :func:`import_submodules` imports every module in
it, and each module adds what it defines to a :class:`Registry`.  A new method, study
or command is one new file.
"""

from __future__ import annotations

import importlib
import pkgutil
from types import ModuleType

from .errors import InputError


class Registry(dict):
    """A name -> item dict that refuses duplicates and answers unknown names with InputError."""

    def __init__(self, kind: str, hint: str = ""):
        super().__init__()
        self.kind, self.hint = kind, hint

    def add(self, name: str, item):
        if name in self:
            raise ValueError(f"{self.kind} {name!r} registered twice")
        self[name] = item
        return item

    def lookup(self, name: str):
        try:
            return self[name]
        except KeyError:
            hint = self.hint or f"choose one of {', '.join(sorted(self))}"
            raise InputError(f"Unknown {self.kind} {name!r}; {hint}.") from None


def import_submodules(package: str, path, skip: tuple[str, ...] = ()) -> list[ModuleType]:
    """Import every module of ``package`` (``path`` is its ``__path__``) in name order,
    except private ones (``_name``) and those in ``skip``."""
    return [importlib.import_module(f"{package}.{info.name}")
            for info in sorted(pkgutil.iter_modules(path), key=lambda m: m.name)
            if not info.name.startswith("_") and info.name not in skip]
