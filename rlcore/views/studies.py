"""The Studies view's figure from its settings: the chosen study, run at its settings (quick or full)."""

from __future__ import annotations

from .reading import declared


def study_settings(settings: dict):
    """``(study_id, quick, seed)`` of the Studies page's settings."""
    return declared(settings, "study_id"), declared(settings, "study_quick"), declared(settings, "study_seed")


def figure_keys(view) -> tuple:
    return (f"study_fig_{study_settings(view.settings)[0]}",)


def figure(view, key: str):
    """The chosen study's figure, within the Studies page's cost limit (a full study is run on purpose)."""
    from ..studies import STUDIES
    from ..budgets.studies import check_study_budget

    study_id, quick, seed = study_settings(view.settings)
    check_study_budget(study_id, quick, seed)
    study = STUDIES[study_id]
    return study.figure(study.run(quick=quick, seed=seed))
