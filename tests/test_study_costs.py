"""Studies estimated before they run (issue 11, "work estimates before work"): every study has a
measured cost per setting, the Studies page runs only what fits the app's budget and gives the
command for the rest, and an estimate is not below what a run costs."""

import json
import resource
import subprocess
import sys
from pathlib import Path

import pytest
from streamlit.testing.v1 import AppTest

from rlcore.budgets import BUDGET_SECONDS
from rlcore.studies import STUDIES
from rlcore.budgets import studies as costs
from charts import charts

ROOT = Path(__file__).resolve().parent.parent
APP = str(ROOT / "app.py")


def test_every_study_has_a_measured_quick_cost():
    measured = json.loads(costs.COSTS_FILE.read_text())
    missing = [s for s in STUDIES if costs.study_seconds(s, quick=True) is None]
    assert not missing, f"time them: bench/bench_studies.py --write {' '.join(missing)}"
    assert set(measured) <= set(STUDIES)                       # no stale entries


def test_estimates_read_the_table_with_the_margin_and_bounds(monkeypatch):
    monkeypatch.setattr(costs, "_measured", lambda: {"a": {"quick": 1.5, "full": ">90"}})
    monkeypatch.setattr(costs, "MARGIN", 2.0)
    monkeypatch.setattr(costs, "BASE_SECONDS", 1.0)
    assert costs.study_seconds("a", True) == costs.RunEstimate(4.0)
    assert costs.study_seconds("a", True).describe() == "about 4 s"
    full = costs.study_seconds("a", False)
    assert full.at_least and full.seconds == 181 and full.describe() == "more than 3 minutes"
    assert costs.study_seconds("b", True) is None and costs.study_seconds("a", True).seconds > 0


def page(study_id: str, quick: bool) -> AppTest:
    at = AppTest.from_file(APP, default_timeout=300)
    at.run()
    at.switch_page("pages/studies.py")
    at.run()
    at.selectbox(key="study_id").set_value(study_id)
    at.toggle(key="study_quick").set_value(quick)
    at.run()
    return at


def test_the_page_refuses_a_run_over_its_budget_and_gives_the_command():
    over = [(s, q) for s in STUDIES for q in (False, True)
            if (e := costs.study_seconds(s, q)) is None or e.at_least or e.seconds > BUDGET_SECONDS]
    assert over                                                     # full runs take minutes
    study_id, quick = over[0]
    at = page(study_id, quick)
    assert not at.exception
    button = next(b for b in at.button if b.key == "study_run")
    assert button.disabled
    text = " ".join(i.value for i in at.info)
    assert f"python -m rlcore reproduce {study_id}" in text and f"{BUDGET_SECONDS:.0f} s" in text
    assert not charts(at)


def test_the_page_runs_a_quick_study_within_its_budget_and_shows_the_estimate():
    study_id = min(STUDIES, key=lambda s: costs.study_seconds(s, True).seconds)
    at = page(study_id, True)
    button = next(b for b in at.button if b.key == "study_run")
    assert not button.disabled and "about" in button.label
    button.click()
    at.run()
    assert not at.exception and not at.error and charts(at)


@pytest.mark.parametrize("study_id", ["fig5.1"])
def test_an_estimate_is_not_below_the_runs_own_cpu_time(study_id, tmp_path):
    """The estimate covers a fresh run's CPU seconds net of start-up, here (a study of ~2 s)."""
    def cpu(args):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([sys.executable, *args], cwd=ROOT, check=True, capture_output=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)

    start_up = cpu(["-c", "import rlcore.studies, rlcore.commands.reproduce"])
    work = cpu(["-m", "rlcore", "reproduce", study_id, "--quick", "--out", str(tmp_path)]) - start_up
    assert work <= costs.study_seconds(study_id, True).seconds
