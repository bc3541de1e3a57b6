"""Figure and table reproductions, each a data-returning function.

Each module of this package registers one or more :class:`Study` objects;
:data:`STUDY_MODULES` declares which module registers which id, so that listing the
studies imports none of them and looking one up imports its module alone
(``tests/test_lazy_imports.py`` checks the table against the modules).  A study's ``run(quick, seed)`` returns plain JSON-able
data (the numbers of the figure) and its ``figure(data)`` builds a plotly figure from
that data: computation and plotting are separate, and the app and the CLI
(``python -m rlcore reproduce``) share both.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from ..plugins import DeclaredRegistry


@dataclass(frozen=True)
class Study:
    """A reproduction: ``id`` as in THESIS-MAP.md (``fig4.6``, ``tab4.1``, ...)."""

    id: str
    title: str
    claim: str
    run: Callable[..., dict[str, Any]]
    figure: Callable[[dict[str, Any]], Any]
    summary: Callable[[dict[str, Any]], str] = lambda data: ""


#: study id -> the module of this package that registers it, in the order ``reproduce --list`` gives.
STUDY_MODULES: dict[str, str] = {
    "fig4.9": "ch4_graphwave",
    "fig4.8": "ch4_grpi", "fig4.8-readings": "ch4_grpi", "fig4.10": "ch4_grpi",
    "tab4.1": "ch4_smoothness", "fig4.6": "ch4_smoothness",
    "fig4.4": "ch4_spectra",
    "fig4.11": "ch4_three_room",
    "fig5.3": "ch5_feature_maps", "figA.1": "ch5_feature_maps", "figA.2": "ch5_feature_maps",
    "figA.3": "ch5_feature_maps", "figA.4": "ch5_feature_maps", "figA.5": "ch5_feature_maps",
    "figA.6": "ch5_feature_maps",
    "fig5.6": "ch5_multitask", "fig5.7": "ch5_multitask", "fig5.8": "ch5_multitask",
    "fig5.1": "ch5_node2vec_q",
    "fig5.2": "ch5_pca", "fig5.5": "ch5_pca", "fig5.9": "ch5_pca",
    "fig6.7": "ch6_deep", "fig6.8": "ch6_deep",
    "fig6.1": "credit", "fig6.2": "credit", "fig6.4": "credit", "fig6.5": "credit", "fig6.6": "credit",
    "control-qet": "credit",
}

STUDIES = DeclaredRegistry("study", __name__, STUDY_MODULES, "`reproduce --list` lists them")


def register_study(study: Study) -> Study:
    return STUDIES.add(study.id, study)


def get_study(study_id: str) -> Study:
    return STUDIES.lookup(study_id)

