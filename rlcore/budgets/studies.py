"""How long a study's run takes, known before it starts.

A study's settings are fixed by ``quick`` (the seed changes no size), so its cost is a number per
study and setting: the CPU seconds ``bench/bench_studies.py --write`` measured for a fresh process
(net of start-up), kept in ``studies.json`` beside this module.  :func:`study_seconds` scales them
by :data:`MARGIN` and adds :data:`BASE_SECONDS`; the Studies page refuses a run whose estimate is
over the app's budget (``rlcore.budgets.BUDGET_SECONDS``) and gives its ``reproduce`` command.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

COSTS_FILE = Path(__file__).with_name("studies.json")
#: Estimate = MARGIN x the CPU seconds measured on the quiet machine (runs varied by ~15% there)
#: + BASE_SECONDS (drawing the figure, the JSON, and the noise of the ~2.7 s start-up the bench subtracts).
MARGIN = 1.5
BASE_SECONDS = 1.0


@dataclass(frozen=True)
class RunEstimate:
    """``seconds`` of one run; ``at_least``: the bench stopped it at that time, so it takes longer."""

    seconds: float
    at_least: bool = False

    def describe(self) -> str:
        amount = f"{self.seconds:,.0f} s" if self.seconds < 120 else f"{self.seconds / 60:,.0f} minutes"
        return ("more than " if self.at_least else "about ") + amount


@lru_cache(maxsize=1)
def _measured() -> dict:
    return json.loads(COSTS_FILE.read_text()) if COSTS_FILE.exists() else {}


def study_seconds(study_id: str, quick: bool) -> RunEstimate | None:
    """The estimated time of ``reproduce study_id [--quick]``; None where it was never measured."""
    value = _measured().get(study_id, {}).get("quick" if quick else "full")
    if value is None:
        return None
    if isinstance(value, str):                           # ">60": stopped at the bench's timeout
        return RunEstimate(float(value.lstrip(">")) * MARGIN + BASE_SECONDS, at_least=True)
    return RunEstimate(float(value) * MARGIN + BASE_SECONDS)


def within_budget(estimate: RunEstimate | None) -> bool:
    """Whether the app (the Studies page) runs a study of this estimate: timed here, and at most
    :data:`rlcore.budgets.BUDGET_SECONDS`."""
    from . import BUDGET_SECONDS

    return estimate is not None and not estimate.at_least and estimate.seconds <= BUDGET_SECONDS


def check_study_budget(study_id: str, quick: bool, seed: int) -> None:
    """:class:`InputError` for a study run the Studies page would not start (:func:`within_budget`),
    with the ``reproduce`` command that runs it on purpose: a settings file is data, and the run
    it implies goes through the page's limit (``rlcore export``)."""
    from . import BUDGET_SECONDS
    from ..errors import InputError

    estimate = study_seconds(study_id, quick)
    if within_budget(estimate):
        return
    command = f"python -m rlcore reproduce {study_id}{' --quick' if quick else ''} --seed {seed} --out DIR"
    raise InputError(("This study has not been timed here" if estimate is None else
                      f"This study takes {estimate.describe()}") + f", over the {BUDGET_SECONDS:.0f} s the app and "
                     f"export run on their own; run it on purpose: {command}")
