"""Registries filled by modules on import: representations, studies.

A package of representations lists no modules by hand: :func:`import_submodules` imports
every module in it, and each module adds what it defines to a :class:`Registry`.  Studies
are many and heavy (plotly, scikit-learn, every method), so their package declares which
module registers which id and a :class:`DeclaredRegistry` imports a module only when one
of its ids is looked up: listing the ids imports nothing.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Iterator, Mapping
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


class DeclaredRegistry(Mapping):
    """A name -> item mapping whose names and modules are declared up front.

    ``modules`` maps each name to the module (of ``package``) that registers it with
    :meth:`add` on import.  Iterating, ``len`` and ``in`` read the declaration alone; the
    first lookup of a name imports its module.  Unknown names get InputError from
    :meth:`lookup`, as in :class:`Registry`.
    """

    def __init__(self, kind: str, package: str, modules: Mapping[str, str], hint: str = ""):
        self.kind, self.package, self.modules, self.hint = kind, package, dict(modules), hint
        self._items: dict = {}

    def add(self, name: str, item):
        if name not in self.modules:
            raise ValueError(f"{self.kind} {name!r} is not declared in {self.package}")
        if name in self._items:
            raise ValueError(f"{self.kind} {name!r} registered twice")
        self._items[name] = item
        return item

    def __getitem__(self, name: str):
        if name not in self._items and name in self.modules:
            importlib.import_module(f"{self.package}.{self.modules[name]}")
        return self._items[name]

    def __contains__(self, name) -> bool:
        return name in self.modules

    def __iter__(self) -> Iterator[str]:
        return iter(self.modules)

    def __len__(self) -> int:
        return len(self.modules)

    def lookup(self, name: str):
        if name not in self.modules:
            hint = self.hint or f"choose one of {', '.join(sorted(self))}"
            raise InputError(f"Unknown {self.kind} {name!r}; {hint}.")
        return self[name]


def import_submodules(package: str, path, skip: tuple[str, ...] = ()) -> list[ModuleType]:
    """Import every module of ``package`` (``path`` is its ``__path__``) in name order,
    except private ones (``_name``) and those in ``skip``."""
    return [importlib.import_module(f"{package}.{info.name}")
            for info in sorted(pkgutil.iter_modules(path), key=lambda m: m.name)
            if not info.name.startswith("_") and info.name not in skip]
