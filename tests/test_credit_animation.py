"""Frames for the app: the three learners, trajectories, reward moments, expected traces, budgets."""

import numpy as np
import pytest

import rlcore
from rlcore import InputError
from rlcore.credit import (TraceLearner, animation_frames, et, exact_expected_trace, expected_traces,
                           multichain_history, per_episode, td)
from rlcore.credit import animation
from rlcore.credit.engine import run_on_streams
from rlcore.environments import multichain_mdp, open_world_mdp
from charts import charts

MAZE_12 = "\n".join(["############"] + ["#..........#"] * 9 + ["#.........G#", "############"])


def test_step_frames_follow_the_episodes_and_mark_rewards():
    mdp = open_world_mdp(size=4)
    frames = animation_frames(mdp, 30, seed=3, view="steps", window=(0, 29))
    F = frames.values.shape[0]
    assert frames.values.shape == (F, 3, mdp.n_states) and F == 30 * 7     # 6 moves + the final action
    assert frames.values.dtype == np.float32 and frames.stride == 1
    f = int(np.flatnonzero(frames.episode == 2)[3])
    path = frames.trajectory(f)
    assert path[0] == 0 and len(path) == 5                                 # start cell, four transitions
    assert np.all(np.isin(np.diff(path), (1, 4)))                          # right or down
    np.testing.assert_array_equal(frames.marked, frames.reward != 0)
    # Before the first positive reward every value is still exactly zero.
    first = int(np.flatnonzero(frames.marked)[0])
    assert np.all(frames.values[:first] == 0) and np.any(frames.values[first] != 0)
    assert frames.episode[first] == frames.reward_episodes[0]


@pytest.mark.parametrize("mdp, n", [(open_world_mdp(size=5), 40), (multichain_mdp(8, 4), 2)])
def test_one_batch_equals_the_separate_td_and_et_learners(mdp, n):
    """TD(0) and TD(lambda) run as ET(., eta = 1) in the small-problem batch: the same values as
    plain TD learners (eq. 6.3 with eta = 1 gives y_t = e_t) and a separate ET learner."""
    frames = animation_frames(mdp, n, seed=1, lam=0.8, eta=0.3)
    streams = animation.sample_episodes(mdp, n, 1)
    tds = TraceLearner([td(0.0, per_episode()), td(0.8, per_episode())], mdp.n_states)
    ets = TraceLearner([et(0.8, per_episode(), 0.3)], mdp.n_states)
    for learner in (tds, ets):
        run_on_streams(learner, streams, np.zeros(learner.n_runs, dtype=int))
    np.testing.assert_allclose(frames.final_values, np.r_[tds.values(), ets.values()], atol=1e-6)
    np.testing.assert_allclose(frames.values[-1], frames.final_values)
    theta = ets.expected_trace_matrix(0)
    for state in range(mdp.n_states):                       # the kept block, and zeros elsewhere
        np.testing.assert_allclose(frames.expected_trace(state), theta[state], atol=1e-6)
    assert frames.trace_states.size == np.unique(np.r_[streams.s[0], streams.s_next[0]]).size


def test_episode_frames_are_the_values_at_episode_ends():
    mdp = open_world_mdp(size=4)
    steps = animation_frames(mdp, 12, seed=0, view="steps", window=(0, 11))
    ends = animation_frames(mdp, 12, seed=0)
    at_end = np.r_[steps.episode[1:] != steps.episode[:-1], True]
    np.testing.assert_array_equal(ends.values, steps.values[at_end])
    assert steps.final_values is None and steps.expected_traces is None      # learned only to the window's end


def test_frames_expected_trace_is_z_of_the_clicked_state():
    """On a single path the learned z(s) is the exact expected trace (eq. 6.6) from episode 1 on."""
    mdp = multichain_mdp(1, 4)
    exact = expected_traces(mdp, 0.9)
    for n in (1, 5):
        frames = animation_frames(mdp, n, seed=0, lam=0.9)
        for s in range(mdp.n_states - 1):
            np.testing.assert_allclose(frames.expected_trace(s), exact[s], atol=1e-6)


@pytest.mark.parametrize("name", ["open-world", "four-room"])
def test_sparse_exact_expected_trace_matches_the_dense_closed_form(name):
    mdp = rlcore.load_env(name)
    dense = expected_traces(mdp, 0.7)
    z = exact_expected_trace(mdp, 0.7)
    for s in range(0, mdp.n_states, 7):
        np.testing.assert_allclose(z(s), dense[s], rtol=1e-9, atol=1e-12)


def test_exact_expected_trace_without_termination_is_a_clear_error():
    maze = rlcore.parse_maze("\n".join(["#######", "#S.#.G#", "#######"]))   # S walled off from G
    with pytest.raises(InputError, match="never terminates"):
        exact_expected_trace(rlcore.maze_to_mdp(maze, rlcore.GridDynamics()), 0.9)


def test_a_window_on_a_drawn_maze_is_never_blank_and_fits_the_frame_cap():
    """A 12x12 maze: the first episode is ~500 steps long; the default window holds its reward."""
    mdp = rlcore.maze_to_mdp(rlcore.parse_maze(MAZE_12), rlcore.GridDynamics())
    frames = animation_frames(mdp, 3, seed=0, view="steps", window=(0, 2), max_frames=100)
    assert len(frames.t) <= 100 and frames.stride > 1
    assert frames.marked.sum() == frames.reward_episodes.size              # every reward has its frame
    assert np.max(frames.values) > 0
    # Every chosen transition is a stride-th one, a reward or an episode's end (the window starts at t = 0).
    streams = animation.sample_episodes(mdp, 3, 0)
    t = frames.t
    allowed = (t % frames.stride == frames.stride - 1) | (streams.r[0, t] != 0) | streams.last[0, t]
    assert allowed.all() and np.all(np.diff(t) > 0)


def test_frame_plan_strides_and_keeps_rewards_and_ends():
    streams = animation.sample_episodes(open_world_mdp(size=6), 50, 2)
    t, stride = animation.frame_plan(streams, "steps", (0, 49), None, max_frames=120)
    assert len(t) <= 120 and stride >= 5
    rewards = np.flatnonzero(streams.r[0] != 0)
    ends = np.flatnonzero(streams.last[0])
    assert set(rewards) <= set(t) and set(ends) <= set(t)
    t1, s1 = animation.frame_plan(streams, "steps", (3, 3), 1)
    np.testing.assert_array_equal(t1, np.flatnonzero(streams.episode[0] == 3))
    t2, s2 = animation.frame_plan(streams, "episodes", stride=None, max_frames=10)
    assert len(t2) <= 10 and t2[-1] == ends[-1] and s2 == 5


def test_over_budget_is_refused_up_front_with_what_fits():
    mdp = rlcore.load_env("four-room")
    streams = animation.sample_episodes(mdp, 2000, 0)
    with pytest.raises(InputError, match=r"the first \d+ episodes fit"):
        animation.check_budget(mdp.n_states, streams)
    with pytest.raises(InputError, match="budget"):
        animation_frames(mdp, 2000, 0)
    n = int(streams.active[0].sum())
    assert animation.learning_seconds(mdp.n_states, n) > animation.LEARN_SECONDS


def test_frames_stay_within_the_frame_budget_on_the_largest_grids():
    for cells in (100, 5000, rlcore.MAX_CELLS):
        cap = animation.frame_cap(cells)
        assert cap * 3 * cells <= animation.MAX_FRAME_VALUES and cap <= animation.MAX_FRAMES


def test_multichain_history_shapes_and_final_rmse():
    out = multichain_history(m=3, n=2, n_episodes=40, seeds=range(3))
    S = multichain_mdp(3, 2).n_states
    assert np.array(out["values"]).shape == (2, 40, S)
    assert np.array(out["rmse"]).shape == (2, 40) and np.all(np.array(out["stderr"]) >= 0)
    assert np.all(np.array(out["rmse"])[:, -1] < np.array(out["rmse"])[:, 0])
    assert list(out["chain_of_state"]) == [-1, 0, 0, 1, 1, 2, 2, -1, -1]


def test_multichain_over_budget_is_refused():
    with pytest.raises(InputError, match="budget"):
        multichain_history(m=128, n=32, n_episodes=2048, seeds=range(20))


def test_the_credit_page_on_the_largest_inputs_stays_within_its_memory_budget():
    """AppTest on a drawn maze of MAX_CELLS cells: 2,000 episodes are refused up front; a few
    are drawn; the traced peak of both stays under the page's memory budget (not a timed test)."""
    import tracemalloc
    from pathlib import Path

    from streamlit.testing.v1 import AppTest

    side = int(np.sqrt(rlcore.MAX_CELLS))
    rows = ["#" * side] + ["#" + "." * (side - 2) + "#"] * (side - 3) + ["#" + "." * (side - 3) + "G#", "#" * side]
    at = AppTest.from_file(str(Path(__file__).resolve().parent.parent / "app.py"), default_timeout=300)
    at.run()
    at.sidebar.radio(key="env_source").set_value("Draw / edit")
    at.run()
    at.sidebar.text_area(key="maze_text_four-room").set_value("\n".join(rows))
    at.run()
    at.switch_page("pages/credit.py")
    at.run()
    at.radio(key="cr_env").set_value("the sidebar's environment")
    at.run()
    tracemalloc.start()
    try:
        at.number_input(key="cr_n_env").set_value(2000)
        at.run()
        assert not at.exception and any("budget" in e.value for e in at.error)
        refused_peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.reset_peak()
        at.number_input(key="cr_n_env").set_value(2)
        at.run()
        drawn_peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert not at.exception and not at.error
    assert charts(at)
    assert refused_peak < 400 * 2**20                      # sampling only: the refusal comes before learning
    assert drawn_peak < animation.MEMORY_BYTES


def test_both_views_from_one_pass_equal_the_views_learned_apart():
    # animation_views records the opening steps window during the summary's pass: the values at
    # those transitions must be those of a pass that stops at the window's end.
    mdp = rlcore.load_env("two-room-small")
    episodes, steps, window = rlcore.animation_views(mdp, 12, seed=2, lam=0.8, eta=0.2)
    alone = animation_frames(mdp, 12, seed=2, lam=0.8, eta=0.2)
    first = int(alone.reward_episodes[0]) if alone.reward_episodes.size else None
    assert window == rlcore.credit.default_window(first, 12)
    apart = animation_frames(mdp, 12, seed=2, lam=0.8, eta=0.2, view="steps", window=(window[0] - 1, window[1] - 1))
    for joint, separate in ((episodes, alone), (steps, apart)):
        np.testing.assert_array_equal(joint.t, separate.t)
        np.testing.assert_array_equal(joint.values, separate.values)
        np.testing.assert_array_equal(joint.marked, separate.marked)
    np.testing.assert_array_equal(steps.paths, apart.paths)
    np.testing.assert_array_equal(episodes.final_values, alone.final_values)
    assert steps.final_values is None and episodes.view == "episodes" and steps.view == "steps"


def test_fig61_first_reward_maps_td0_updates_one_state_td_lambda_only_its_path():
    # With all values 0 before the first reward, TD(0) changes only the state the reward followed
    # and TD(lambda) only states on the rewarded episode's path (traces are zero elsewhere).
    from rlcore.studies.credit import _first_reward_maps

    runs = [r for r in (_first_reward_maps(rlcore.open_world_mdp(), s, 60) for s in range(4)) if r is not None]
    assert runs
    for r in runs:
        assert r["updated"][0] == 1 and r["off_trajectory"][0] == 0
        assert r["off_trajectory"][1] == 0 and 1 <= r["updated"][1] <= r["trajectory_length"]


def test_fig62_open_world_maps_have_one_frame_per_episode():
    from rlcore.studies.credit import _open_world_maps

    ow = _open_world_maps(40, seed=1)
    frames = ow["frames"]
    np.testing.assert_array_equal(frames.episode, np.arange(40))
    np.testing.assert_allclose(frames.values[-1], frames.final_values.reshape(3, -1))


def test_the_view_learns_a_window_again_only_for_another_window_or_stride():
    from rlcore.views import CREDIT_VIEWS
    from rlcore.views.credit import needs_window, shown_frames

    data = {"summary": "episodes", "opening": "steps", "opening_window": (2, 4), "run": {"n_episodes": 9}}
    steps, episodes = CREDIT_VIEWS
    assert shown_frames({"cr_view": episodes, "cr_window": [1, 9], "cr_stride": 5}, data) == "episodes"
    assert shown_frames({"cr_view": steps, "cr_window": [2, 4]}, data) == "steps"
    assert shown_frames({"cr_view": steps}, data) == "steps"                     # no window: the opening one
    for other in ({"cr_window": [2, 5]}, {"cr_window": [2, 4], "cr_stride": 2}):
        settings = {"cr_view": steps, **other}
        assert needs_window(settings, data)
        with pytest.raises(KeyError):
            shown_frames(settings, data)                       # the window part's frames are needed
        assert shown_frames(settings, {**data, "frames": "relearned"}) == "relearned"
    assert not needs_window({"cr_view": steps, "cr_window": [2, 4]}, data)
    with pytest.raises(rlcore.InputError):
        shown_frames({"cr_view": steps, "cr_window": [2, 10]}, data)          # past the run's episodes
