"""Work estimates (rlcore.budgets) against measured times on small mazes, and the
Representations page refusing, with the estimate, curves over the budget."""

import re
from pathlib import Path

import pytest
from streamlit.testing.v1 import AppTest

import rlcore
from rlcore import budgets
from charts import charts
from machine_speed import MEASURED, measured_case, room, speed

APP = str(Path(__file__).resolve().parent.parent / "app.py")


@pytest.mark.parametrize("k", range(len(MEASURED)), ids=[m[0] for m in MEASURED])
def test_the_estimate_is_within_its_stated_factor_of_the_measured_time(k):
    """CPU seconds of one build (one BLAS thread, after a warm-up), best of two, against the
    estimate at this machine's speed (tests/machine_speed.py); both floored at budgets.INSTANT."""
    measured, estimate = measured_case(k, "cpu")
    seconds = max(measured, budgets.INSTANT)
    estimate = max(estimate * speed("cpu"), budgets.INSTANT)
    assert seconds / budgets.ACCURACY <= estimate <= seconds * budgets.ACCURACY, (seconds, estimate, speed("cpu"))


def test_estimates_grow_with_the_work():
    for method in budgets.COSTS:
        p = rlcore.REGISTRY[method].defaults()
        small, large = (budgets.feature_seconds(method, S, 10, p) for S in (100, 5000))
        assert 0 <= small < large
    base = {**rlcore.REGISTRY["node2vec"].defaults(), "engine": "gensim"}   # gensim: linear in the corpus
    assert budgets.feature_seconds("node2vec", 500, 10, {**base, "num_walks": 20}) == pytest.approx(
        2 * budgets.feature_seconds("node2vec", 500, 10, base) - 0.03)                 # linear in the walks
    assert budgets.feature_seconds("vgae", 500, 10, {**rlcore.REGISTRY["vgae"].defaults(), "epochs": 400}) > \
        1.9 * budgets.feature_seconds("vgae", 500, 10, rlcore.REGISTRY["vgae"].defaults())


def test_work_is_the_sum_over_methods_and_dimensions():
    builds = [(m, d, rlcore.REGISTRY[m].defaults()) for m in ("node2vec", "graphwave") for d in (10, 20)]
    work = budgets.work_seconds(900, builds)
    assert [m for m, _ in work.by_method] == ["node2vec", "graphwave"]
    assert work.seconds == pytest.approx(sum(budgets.feature_seconds(m, 900, d, p) for m, d, p in builds))
    assert budgets.work_seconds(900, []).seconds == 0 and budgets.work_seconds(900, []).within_budget


def test_the_issues_worst_case_is_over_the_budget():
    """Issue 11: curves of node2vec, state2vec and GraphWave on a 100 x 100 maze took 531 s."""
    S = room(98).n_states                                          # 100 x 100 cells, walls included
    work = budgets.work_seconds(S, [(m, d, rlcore.REGISTRY[m].defaults())
                                    for m in ("node2vec", "state2vec", "graphwave") for d in range(10, 101, 10)])
    assert not work.within_budget and 531 / budgets.ACCURACY <= work.seconds <= 531 * 10


def _curves_page(preset: str, extra: list[str]):
    at = AppTest.from_file(APP, default_timeout=300)
    at.run()
    at.sidebar.selectbox(key="env_preset").set_value(preset)
    at.run()
    at.switch_page("pages/representations.py")
    at.run()
    at.multiselect(key="repr_curve_methods").set_value(extra)
    at.run()
    return at


def test_the_page_refuses_curves_over_the_budget_with_the_estimate(app_py_runs_first):
    """Issue 11's three methods; on the four-room state2vec's ten trainings are already over 10 s
    (node2vec's and GraphWave's fit): it is left out, saying its estimate, and the others are drawn."""
    at = _curves_page("four-room", ["node2vec", "state2vec", "graphwave"])
    assert not at.exception
    refusal = [w.value for w in at.warning if "Left out of the curves" in w.value]
    assert refusal and re.search(r"state2vec \(about \d+ s\)", refusal[0].lower()) and "10 s" in refusal[0]
    assert "node2vec" not in refusal[0].lower()
    button = next(b for b in at.button if b.key == "repr_curve_go")
    assert "20 trainings" in button.label
    button.click()
    at.run()
    assert not at.exception
    curve = [c for c in charts(at) if "MSE of the least-squares fit" in c.spec]
    assert curve and "node2vec" in curve[0].spec and "GraphWave" in curve[0].spec
    assert "state2vec" not in curve[0].spec


def test_the_page_computes_curves_within_the_budget(app_py_runs_first):
    at = _curves_page("four-room", ["krylov"])
    assert not at.exception and not at.error
    button = next(b for b in at.button if b.key == "repr_curve_go")
    button.click()
    at.run()
    assert not at.exception and not at.error
    curve = [c for c in charts(at) if "MSE of the least-squares fit" in c.spec]
    assert curve and "Krylov" in curve[0].spec


def test_one_representation_over_the_budget_is_refused_before_any_work_with_its_estimate():
    """node2vec with 2,000 steps at d = 100 on the three-room: ~150 s estimated, refused on the page."""
    link = {"env": "three-room", "repr_0_method": "node2vec", "repr_0_node2vec_steps": "2000",
            "repr_0_node2vec_dim": "100"}
    spec = rlcore.FeatureSpec.of("node2vec", 100, steps=2000)
    assert budgets.feature_seconds("node2vec", rlcore.load_env("three-room").n_states, 100, spec.kwargs) > 10
    at = AppTest.from_file(APP, default_timeout=120)
    at.query_params.update(link)
    at.run()
    at.switch_page("pages/representations.py")
    at.run()
    assert not at.exception
    assert any("over the 10 s one request may take" in e.value and "node2vec" in e.value for e in at.error)
    assert not charts(at)                                     # nothing was built
