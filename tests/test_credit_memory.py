"""The credit page within its memory budget (issue 10, "Bounded work"), measured, not assumed.

Each case runs the page through app.py in a process of its own
(tests/credit_memory_probe.py), so the peak RSS (the kernel's high-water mark, reset
before each interaction) is that interaction's alone.  The answer must be a figure or a
clear refusal (st.error naming the budget), never a traceback.  After a refusal the
page's own advice ("use at most N episodes") is followed, and that must draw.
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from charts import charts

PROBE = Path(__file__).resolve().parent / "credit_memory_probe.py"
BUDGET = 2**30   # 1 GB per interaction (README, "Size limits")


def drive(preset: str, *counts: str) -> list[dict]:
    out = subprocess.run([sys.executable, str(PROBE), preset, *counts], capture_output=True, text=True,
                         timeout=900)
    assert out.returncode == 0, out.stderr[-2000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


def answered(run: dict) -> str:
    """``"figure"`` or ``"refused"``; fails on a traceback or anything else."""
    assert not run["exceptions"], run["exceptions"]
    if run["errors"]:
        assert all("budget" in e for e in run["errors"]), run["errors"]
        return "refused"
    assert run["figures"] > 0, run
    return "figure"


@pytest.mark.parametrize("preset, episodes, follow", [("three-room", "100", True), ("four-room", "2000", False)])
def test_the_credit_page_answers_within_one_gigabyte(preset, episodes, follow):
    """On the three-room (4,514 states, the largest S x S traces) a refusal's advice is followed too."""
    runs = drive(preset, episodes, *(["fit"] if follow else []))
    asked = runs[0]
    assert asked["peak_growth"] < BUDGET, asked
    kind = answered(asked)
    print(f"\n{preset}, {asked['episodes']} episodes: {kind}, peak +{asked['peak_growth'] / 2**20:.0f} MB")
    if follow and kind == "refused":   # it said how many episodes fit: that many draw, within the budget too
        advised = runs[1]
        assert advised["episodes"] < asked["episodes"]
        assert answered(advised) == "figure" and advised["peak_growth"] < BUDGET, advised
        print(f"{advised['episodes']} episodes: figure, peak +{advised['peak_growth'] / 2**20:.0f} MB, "
              f"{advised['cpu_seconds']:.1f} s CPU")


def test_the_probe_measures_this_process_peak():
    """The probe's figure would catch an over-budget page: an allocation shows in it."""
    code = ("import sys, numpy as np; sys.path.insert(0, %r); import credit_memory_probe as p; "
            "p._reset_peak(); b = p._status('VmRSS'); a = np.ones(64 * 2**20 // 8); del a; "
            "print(p._status('VmHWM') - b)") % str(PROBE.parent)
    grown = int(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)
    assert 60 * 2**20 < grown < 80 * 2**20


def test_one_episode_draws_without_a_slider_error(app_py_runs_first):
    from streamlit.testing.v1 import AppTest

    at = AppTest.from_file(str(Path(__file__).resolve().parent.parent / "app.py"), default_timeout=120)
    at.run()
    at.switch_page("pages/credit.py")
    at.run()
    at.number_input(key="cr_n").set_value(1)            # the open world
    at.run()
    assert not at.exception and not at.error, [e.value for e in at.exception]
    assert charts(at) and not any(s.key == "cr_window" for s in at.slider)
    at.radio(key="cr_env").set_value("the sidebar's environment")
    at.run()
    at.number_input(key="cr_n_env").set_value(1)        # the sidebar's maze
    at.run()
    assert not at.exception and not at.error and charts(at)
    at.number_input(key="cr_n_env").set_value(3)
    at.run()
    assert not at.exception and any(s.key == "cr_window" for s in at.slider)


def test_a_method_with_a_single_dimension_gets_no_slider(app_py_runs_first, monkeypatch):
    """A method (a plugin, say) whose only dimension on an environment is its minimum."""
    from dataclasses import replace

    from streamlit.testing.v1 import AppTest

    import rlcore

    monkeypatch.setitem(rlcore.REGISTRY, "random", replace(rlcore.REGISTRY["random"], max_dim=lambda mdp, p: 1))
    at = AppTest.from_file(str(Path(__file__).resolve().parent.parent / "app.py"), default_timeout=120)
    at.run()
    at.switch_page("pages/representations.py")
    at.run()
    at.selectbox(key="repr_0_method").set_value("random")
    at.run()
    assert not at.exception, [e.value for e in at.exception]
    assert not any(s.key == "repr_0_random_dim" for s in at.slider)
    assert any("d = 1" in m.label for m in at.metric)
