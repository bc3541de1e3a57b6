"""Figure and table reproductions, each a data-returning function.

Each module of this package registers one or more :class:`Study` objects; importing
the package imports them all.  A study's ``run(quick, seed)`` returns plain JSON-able
data (the numbers of the figure) and its ``figure(data)`` builds a plotly figure from
that data: computation and plotting are separate, and the app and the CLI
(``python -m rlcore reproduce``) share both.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from ..plugins import Registry, import_submodules


@dataclass(frozen=True)
class Study:
    """A reproduction: ``id`` as in THESIS-MAP.md (``fig4.6``, ``tab4.1``, ...)."""

    id: str
    title: str
    claim: str
    run: Callable[..., dict[str, Any]]
    figure: Callable[[dict[str, Any]], Any]
    summary: Callable[[dict[str, Any]], str] = lambda data: ""


STUDIES: Registry = Registry("study", "`reproduce --list` lists them")


def register_study(study: Study) -> Study:
    return STUDIES.add(study.id, study)


def get_study(study_id: str) -> Study:
    return STUDIES.lookup(study_id)


import_submodules(__name__, __path__)
