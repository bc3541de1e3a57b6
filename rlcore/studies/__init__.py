"""Figure and table reproductions, each a data-returning function.

Each module of this package registers one or more :class:`Study` objects; importing
the package imports them all.  A study's ``run(quick, seed)`` returns plain JSON-able
data (the numbers of the figure) and its ``figure(data)`` builds a plotly figure from
that data: computation and plotting are separate, and the app and the CLI
(``python -m rlcore reproduce``) share both.
"""

from __future__ import annotations

import importlib
import pkgutil
from dataclasses import dataclass
from typing import Any, Callable

from ..errors import InputError


@dataclass(frozen=True)
class Study:
    """A reproduction: ``id`` as in THESIS-MAP.md (``fig4.6``, ``tab4.1``, ...)."""

    id: str
    title: str
    claim: str
    run: Callable[..., dict[str, Any]]
    figure: Callable[[dict[str, Any]], Any]
    summary: Callable[[dict[str, Any]], str] = lambda data: ""


STUDIES: dict[str, Study] = {}


def register_study(study: Study) -> Study:
    if study.id in STUDIES:
        raise ValueError(f"study {study.id!r} registered twice")
    STUDIES[study.id] = study
    return study


def get_study(study_id: str) -> Study:
    try:
        return STUDIES[study_id]
    except KeyError:
        raise InputError(f"Unknown study {study_id!r}; `reproduce --list` lists them.") from None


for _info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
    importlib.import_module(f"{__name__}.{_info.name}")
