"""Control's sample diagnosis (issue 23): how many of a run's samples enter the goal, counted on
the run's own collection, and the smallest N x T whose walks reach it, measured from the walks."""

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import rlcore
from rlcore.control import GRPIConfig, optimal_actions
from rlcore.control.learned import run_grpi
from rlcore.control.reach import goal_entries, ladder, smallest_reaching

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

#: A corridor of 40 cells from S to G: a random walk of 10 steps from S cannot get there, and
#: needs hundreds of steps on average (a walk on a line covers about sqrt(t) cells in t steps).
CORRIDOR = "#" * 42 + "\n#S" + "." * 38 + "G#\n" + "#" * 42
#: The goal next to the start: almost every walk enters it at once.
NEXT_DOOR = "#####\n#SG.#\n#...#\n#####"


def mdp_of(text):
    return rlcore.maze_to_mdp(rlcore.parse_maze(text))


def test_the_count_is_the_runs_own():
    mdp = rlcore.load_env("four-room")
    for config, seed in ((GRPIConfig(num_walks=30, walk_length=40), 3),
                         (GRPIConfig(method="node2vec", dim=8, num_walks=20, walk_length=30, on_goal="reset"), 1)):
        learned = run_grpi(mdp, config, seed, optimal_actions(mdp))
        assert goal_entries(mdp, config, seed) == learned.goal_entries > 0


def test_walks_that_never_reach_the_goal_are_said_so_with_the_smallest_n_x_t_that_does():
    mdp = mdp_of(CORRIDOR)
    config = GRPIConfig(num_walks=10, walk_length=10)
    assert goal_entries(mdp, config, 0) == 0                     # 10 steps cannot cover 39 cells
    found = smallest_reaching(mdp, config, 0)
    assert found is not None and found.goal_entries >= 1
    assert found.walk_length >= 39                               # the goal is 39 moves from S
    # measured: its walks do reach, and every smaller pair of the ladder (same seed) does not
    assert goal_entries(mdp, replace(config, num_walks=found.num_walks, walk_length=found.walk_length), 0) \
        == found.goal_entries
    for n, t in ladder():
        if (n * t, -t) >= (found.samples, -found.walk_length):
            break
        assert goal_entries(mdp, replace(config, num_walks=n, walk_length=t), 0) == 0
    # and GRPI refuses the settings whose walks never arrive, learns with the ones offered
    with pytest.raises(rlcore.InputError, match="never reached the goal"):
        run_grpi(mdp, replace(config, dim=5), 0, optimal_actions(mdp))
    learned = run_grpi(mdp, replace(config, dim=5, num_walks=found.num_walks, walk_length=found.walk_length), 0,
                       optimal_actions(mdp))
    assert learned.goal_entries == found.goal_entries


def test_walks_that_reach_the_goal_need_no_search():
    mdp = mdp_of(NEXT_DOOR)
    config = GRPIConfig(num_walks=10, walk_length=10)
    assert goal_entries(mdp, config, 0) > 0
    assert smallest_reaching(mdp, config, 0) == smallest_reaching(mdp, config, 0)
    assert smallest_reaching(mdp, config, 0).samples == min(n * t for n, t in ladder())


def test_a_goal_out_of_reach_of_the_start_is_not_found():
    walled = "#######\n#S.#..#\n#..#.G#\n#######"                # S's room has no door to G's
    mdp = mdp_of(walled)
    assert smallest_reaching(mdp, GRPIConfig(), 0, budget=200_000) is None


def page(params):
    from streamlit.testing.v1 import AppTest

    at = AppTest.from_file(str(ROOT / "app.py"), default_timeout=120)
    at.query_params.update(params)
    at.run()
    at.switch_page("pages/control.py")
    at.run()
    assert not at.exception, at.exception
    return at


def test_the_page_says_no_sample_reaches_the_goal_and_offers_the_smallest(app_py_runs_first):
    from rlcore.maze_edit import pack_maze

    at = page({"maze": pack_maze(CORRIDOR), "ctl_walks": "10", "ctl_length": "10", "ctl_pvf_dim": "5"})
    warning = " ".join(w.value for w in at.warning)
    found = smallest_reaching(mdp_of(CORRIDOR), GRPIConfig(num_walks=10, walk_length=10), 0)
    assert "No sample reaches the goal" in warning and "LSPI has nothing to learn" in warning
    assert f"{found.num_walks} × {found.walk_length}" in warning
    at.button(key="ctl_use_samples_go").click().run()
    assert (at.session_state["ctl_walks"], at.session_state["ctl_length"]) == (found.num_walks, found.walk_length)
    assert not any("No sample reaches" in w.value for w in at.warning)
    at.button(key="ctl_learn_go").click().run()
    assert not at.exception and at.metric
    caption = " ".join(c.value for c in at.caption)
    assert f"{found.goal_entries} of the" in caption and "enter the goal" in caption
    assert "starts at the maze's start S" in caption
    assert at.session_state["ctl_start"] == int(np.argmax(mdp_of(CORRIDOR).start))


def test_the_page_counts_the_goal_entries_before_a_run(app_py_runs_first):
    at = page({"env": "two-room-small"})
    mdp = rlcore.load_env("two-room-small")
    entries = goal_entries(mdp, GRPIConfig(dim=4), 0)      # the page's default d on 26 states is 4 or more
    text = " ".join(c.value for c in at.caption)
    assert f"enter the goal {entries} times" in text and not at.warning


def test_the_views_words_follow_the_measured_walks():
    from rlcore.views import control

    corridor = (mdp_of(CORRIDOR), rlcore.parse_maze(CORRIDOR))
    data = control.compute(corridor, {"ctl_walks": 10, "ctl_length": 10, "ctl_pvf_dim": 5})
    found = smallest_reaching(corridor[0], GRPIConfig(num_walks=10, walk_length=10), 0)
    assert data["goal_entries"] == 0 and data["smallest"] == found
    level, text = control.sample_diagnosis_text(data, from_start=True)
    assert level == "warning" and "no reward is seen" in text and f"{found.num_walks} × {found.walk_length}" in text
    near = (mdp_of(NEXT_DOOR), rlcore.parse_maze(NEXT_DOOR))
    data = control.compute(near, {"ctl_walks": 10, "ctl_length": 10, "ctl_pvf_dim": 3})
    level, text = control.sample_diagnosis_text(data, from_start=True)
    assert level == "caption" and f"enter the goal {data['goal_entries']} times" in text and data["smallest"] is None
    walled = "#######\n#S.#..#\n#..#.G#\n#######"
    data = control.compute((mdp_of(walled), rlcore.parse_maze(walled)), {"ctl_pvf_dim": 3})
    assert data["goal_entries"] == 0 and data["smallest"] is None
    assert "No N × T up to" in control.sample_diagnosis_text(data, from_start=True)[1]
