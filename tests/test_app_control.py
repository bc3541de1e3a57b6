"""The Control page, headless: GRPI's results on screen are rlcore's, bad input is st.error."""

import base64
from pathlib import Path

import numpy as np
import pytest
from streamlit.testing.v1 import AppTest

import rlcore
from appkit.ui import EnvChoice
from rlcore.views import CONTROL_TABS
from rlcore.control import GRPIConfig, expected_steps, grpi, optimal_actions, steps_to_goal
from charts import charts

PAGE = str(Path(__file__).resolve().parent.parent / "pages" / "control.py")
DRAWN = "\n".join(["#########", "#...#...#", "#.......#", "#...#..G#", "#########"])


def page(choice: EnvChoice, tab: str = "learn") -> AppTest:
    """The page on ``choice``, with its tab ``tab`` open (a key of CONTROL_TABS: only the open tab runs)."""
    at = AppTest.from_file(PAGE, default_timeout=120)
    at.session_state["env_choice"] = choice
    at.session_state["ctl_tab"] = CONTROL_TABS[tab]
    at.run()
    assert not at.exception, at.exception
    return at


def figure(at: AppTest, title_part: str) -> dict:
    """The plotly figure on the page whose title contains ``title_part``."""
    for chart in charts(at):
        spec = chart.figure
        title = spec["layout"].get("title", {})
        if title_part in (title.get("text", "") if isinstance(title, dict) else str(title)):
            return spec
    raise AssertionError(f"no figure titled {title_part!r}")


def trace(spec: dict, name: str) -> dict:
    return next(t for t in spec["data"] if t.get("name") == name)


def array(value) -> np.ndarray:
    """A figure's data array: a list, or plotly's typed array ``{"dtype", "bdata", "shape"}``."""
    if isinstance(value, dict):
        flat = np.frombuffer(base64.b64decode(value["bdata"]), dtype=np.dtype(value["dtype"]))
        shape = [int(n) for n in str(value.get("shape", flat.size)).split(",")]
        return flat.reshape(shape).astype(float)
    return np.array(value, dtype=float)


def set_method(at: AppTest, method: str, dim: int | None = None, walks: int = 100, length: int = 100, seed: int = 0):
    at.selectbox(key="ctl_method").set_value(method)
    at.run()
    if dim is not None:
        at.slider(key=f"ctl_{method}_dim").set_value(dim)
    at.number_input(key="ctl_walks").set_value(walks)
    at.number_input(key="ctl_length").set_value(length)
    at.number_input(key="ctl_seed").set_value(seed)
    at.run()


@pytest.mark.parametrize("preset", ["two-room-small", "obstacle-room", "four-room"])
def test_the_page_runs_on_maze_presets(preset):
    at = page(EnvChoice(preset))
    assert not at.error
    assert charts(at)  # the optimal policy before anything is learned
    at.button(key="ctl_learn_go").click()
    at.run()
    assert not at.exception and not at.error, [e.value for e in at.error]
    assert trace(figure(at, "learned greedy policy"), "greedy policy")["x"]  # arrows drawn


@pytest.mark.parametrize("preset", ["tree", "torus", "multichain"])
def test_graph_presets_get_a_clear_message(preset):
    at = page(EnvChoice(preset))
    assert any("maze" in e.value for e in at.error)


def test_a_maze_too_large_to_solve_on_the_page_is_refused_up_front():
    at = page(EnvChoice("three-room"))  # 4,514 states: V* alone takes over half a minute
    assert any("1,600 cells" in e.value for e in at.error)
    assert not charts(at)


def test_learn_shows_rlcore_grpi_for_the_same_config_and_seed():
    at = page(EnvChoice("two-room"))
    set_method(at, "pvf", dim=20, walks=60, length=100, seed=3)
    at.button(key="ctl_learn_go").click()
    at.run()
    assert not at.exception and not at.error
    mdp = rlcore.load_env("two-room")
    rng = np.random.default_rng(3)
    result = grpi(mdp, GRPIConfig.of("pvf", 20, num_walks=60, walk_length=100), rng)
    report = steps_to_goal(mdp, result.policy, rng)
    metrics = {m.label: m.value for m in at.metric}
    assert metrics["Learned policy: exact steps"] == f"{report.exact_avg_steps:.1f}"
    assert metrics["Learned: sampled steps"] == f"{report.avg_steps:.1f}"
    assert metrics["Optimal policy: exact steps"] == f"{report.optimal_avg_steps:.1f}"
    # The learned value map is max_a Q of that run, cell by cell.
    z = array(trace(figure(at, "learned greedy policy"), "value")["z"])
    np.testing.assert_allclose(z[mdp.coords[:, 0], mdp.coords[:, 1]], result.values, rtol=1e-9)
    # The per-cell expected steps map is the learned policy's exact expectation.
    z = array(trace(figure(at, "expected steps to the goal"), "value")["z"])
    np.testing.assert_allclose(z[mdp.coords[:, 0], mdp.coords[:, 1]], expected_steps(mdp, result.policy))


def test_the_page_learns_with_alg1s_defaults_and_says_when_lspi_cycled_or_the_pvfs_tied():
    at = page(EnvChoice("two-room"))
    set_method(at, "pvf", dim=10, walks=100, length=100, seed=14)
    assert at.selectbox(key="ctl_pvf_laplacian").value == "normalized"       # Alg. 1's, not the registry's
    assert at.radio(key="ctl_on_goal").value == "stop"
    at.selectbox(key="ctl_pvf_laplacian").set_value("combinatorial")
    at.radio(key="ctl_on_goal").set_value("reset")
    at.button(key="ctl_learn_go").click()
    at.run()
    assert not at.exception and not at.error
    result = grpi(rlcore.load_env("two-room"), GRPIConfig.of("pvf", 10, {"laplacian": "combinatorial"},
                                                             on_goal="reset"), np.random.default_rng(14))
    assert (result.ending, result.cycle_length) == ("cycle", 2)
    assert any("cycled through 2 policies" in w.value for w in at.warning)
    # The drawn mirror-symmetric rooms: lambda_4 = lambda_5 on the true graph's normalised Laplacian.
    at = page(EnvChoice(None, text=DRAWN, name="drawn maze"))
    set_method(at, "pvf", dim=4, walks=50, length=50)
    at.radio(key="ctl_graph").set_value("true")
    at.button(key="ctl_learn_go").click()
    at.run()
    assert not at.exception and not at.error
    assert any("Tied eigenvalues at the cut" in w.value and "lambda_4 = lambda_5" in w.value for w in at.warning)


def test_a_million_samples_on_the_four_room_are_learned_not_refused():
    """The largest sample budget (N x T = 10^6, GRPIConfig's limit) runs in ~2 s here, so the
    page's cost estimate (rlcore.budgets.grpi.grpi_seconds) must keep it under the 10 s budget."""
    at = page(EnvChoice("four-room"))
    set_method(at, "pvf", dim=30, walks=1000, length=1000)
    at.button(key="ctl_learn_go").click()
    at.run()
    assert not at.exception and not at.error, [e.value for e in at.error]
    assert any(m.label == "Learned policy: exact steps" for m in at.metric)


def test_a_drawn_maze_learns_and_a_goalless_one_is_an_error():
    at = page(EnvChoice(None, text=DRAWN, name="drawn maze"))
    set_method(at, "onehot", walks=50, length=50)
    at.button(key="ctl_learn_go").click()
    at.run()
    assert not at.exception and not at.error
    mdp = rlcore.maze_to_mdp(rlcore.parse_maze(DRAWN))
    # Tabular LSPI with enough samples finds a policy as good as the optimal one.
    metrics = {m.label: m.value for m in at.metric}
    assert metrics["Learned policy: exact steps"] == metrics["Optimal policy: exact steps"] == (
        f"{expected_steps(mdp, optimal_actions(mdp))[~mdp.terminal].mean():.1f}")
    at = page(EnvChoice(None, text=DRAWN.replace("G", "."), name="drawn maze"))
    assert any("goal" in e.value for e in at.error)


@pytest.mark.parametrize("method, dim, walks, length, message", [
    ("pvf", 20, 1, 5, "larger than the number of states"),        # d above the states the samples saw
    ("onehot", None, 1, 3, "never reached the goal"),               # no reward in the samples
    ("state2vec", 20, 1000, 1000, "limit"),                          # over the page's time budget
    ("pvf", 20, 10000, 1000, "limited to"),                          # over GRPIConfig's sample cap
])
def test_bad_inputs_are_errors_and_the_page_stays_usable(method, dim, walks, length, message):
    at = page(EnvChoice("two-room-small"))
    set_method(at, method, dim, walks, length)
    at.button(key="ctl_learn_go").click()
    at.run()
    assert not at.exception
    assert any(message in e.value for e in at.error), [e.value for e in at.error]
    set_method(at, "pvf", 10, 100, 100)  # still usable: a good run afterwards
    at.button(key="ctl_learn_go").click()
    at.run()
    assert not at.exception and not at.error
    assert at.metric


def test_the_fig48_tab_sweeps_through_run_sweep_with_paired_seeds():
    at = page(EnvChoice("two-room-small"), "sweep")
    at.multiselect(key="ctl_fig_methods").set_value(["pvf", "random"])
    at.multiselect(key="ctl_fig_dims").set_value([5, 10])
    at.number_input(key="ctl_fig_runs").set_value(2)
    at.number_input(key="ctl_fig_walks").set_value(50)
    at.number_input(key="ctl_fig_seed").set_value(4)
    at.run()
    at.button(key="ctl_fig_run").click()
    at.run()
    assert not at.exception and not at.error
    spec = figure(at, "(8 of 8 runs)")
    mdp = rlcore.load_env("two-room-small")
    for method in ("pvf", "random"):
        runs = [[expected_steps(mdp, grpi(mdp, GRPIConfig.of(method, d, num_walks=50), np.random.default_rng(s))
                                .policy)[~mdp.terminal].mean() for s in (4, 5)] for d in (5, 10)]
        line = trace(spec, rlcore.REGISTRY[method].label)
        np.testing.assert_allclose(array(line["y"]), np.mean(runs, axis=1))
        np.testing.assert_allclose(array(line["error_y"]["array"]), np.std(runs, axis=1, ddof=1) / np.sqrt(2))


def test_cancel_keeps_the_finished_runs_and_computes_no_more():
    at = page(EnvChoice("two-room-small"), "sweep")
    at.multiselect(key="ctl_fig_methods").set_value(["pvf"])
    at.multiselect(key="ctl_fig_dims").set_value([5, 10])
    at.number_input(key="ctl_fig_runs").set_value(1)
    at.run()
    at.button(key="ctl_fig_run").click()
    at.run()
    job = at.session_state["control_sweep"]
    job["results"][1] = None            # as if a rerun had interrupted the second run
    at.button(key="ctl_fig_stop_go").click()
    at.run()
    assert not at.exception
    assert at.session_state["control_sweep"]["results"][1] is None
    assert any("Cancelled after 1 of 2 runs" in c.value for c in at.caption)


def test_a_sweep_pauses_on_another_tab_and_goes_on_when_its_tab_opens_again():
    # Through app.py, which keeps the settings of widgets a run does not draw (a closed tab's).
    at = AppTest.from_file(str(Path(PAGE).parent.parent / "app.py"), default_timeout=120)
    at.query_params.update({"env": "two-room-small", "ctl_tab": CONTROL_TABS["sweep"], "ctl_fig_methods": '["pvf"]',
                            "ctl_fig_dims": "[5,10]", "ctl_fig_runs": "1"})
    at.run()
    at.switch_page("pages/control.py")
    at.run()
    at.button(key="ctl_fig_run").click()
    at.run()
    finished = list(at.session_state["control_sweep"]["results"])
    at.session_state["control_sweep"]["results"][1] = None   # as if the tab change had interrupted it
    at.session_state["ctl_tab"] = CONTROL_TABS["learn"]
    at.run()
    assert not at.exception
    assert at.session_state["control_sweep"]["results"][1] is None       # nothing computed out of sight
    assert not any(c.key.startswith("control_sweep") for c in charts(at))
    at.session_state["ctl_tab"] = CONTROL_TABS["sweep"]
    at.run()
    assert not at.exception
    assert at.session_state["control_sweep"]["results"] == finished
    assert figure(at, "(2 of 2 runs)")


def app_on(link: dict) -> AppTest:
    """The Control page through app.py (links, view state) opened on ``link``."""
    at = AppTest.from_file(str(Path(PAGE).parent.parent / "app.py"), default_timeout=120)
    at.query_params.update(link)
    at.run()
    at.switch_page("pages/control.py")
    at.run()
    assert not at.exception and not at.error, [e.value for e in at.error]
    return at


def test_a_link_of_a_learned_run_or_a_finished_sweep_shows_them_in_a_new_session():
    # (AppTest runs the page alone after the first switch, so the links are written out here;
    # app.py writes the same view state into the URL.)
    at = app_on({"env": "two-room-small"})
    assert at.session_state["ctl_shown"] is False
    at.button(key="ctl_learn_go").click().run()
    metrics = [m.value for m in at.metric]
    assert metrics and at.session_state["ctl_shown"] is True
    again = app_on({"env": "two-room-small", "ctl_shown": "true"})   # another browser: nobody presses Learn
    assert [m.value for m in again.metric] == metrics
    assert app_on({"env": "two-room-small", "ctl_shown": "false"}).metric == []

    sweep = {"env": "two-room-small", "ctl_tab": CONTROL_TABS["sweep"], "ctl_fig_methods": '["pvf"]',
             "ctl_fig_dims": "[5,10]", "ctl_fig_runs": "1"}
    at = app_on(sweep)
    at.button(key="ctl_fig_run").click().run()
    drawn = figure(at, "(2 of 2 runs)")
    assert at.session_state["ctl_fig_shown"] is True
    assert figure(app_on({**sweep, "ctl_fig_shown": "true"}), "(2 of 2 runs)")["data"] == drawn["data"]


def test_the_fig48_tab_refuses_a_sweep_over_budget():
    at = page(EnvChoice("four-room"), "sweep")
    at.multiselect(key="ctl_fig_methods").set_value(["struc2vec", "node2vec"])
    at.multiselect(key="ctl_fig_dims").set_value(list((5, 10, 20, 30, 40, 50, 60, 70, 80, 100)))
    at.number_input(key="ctl_fig_runs").set_value(20)
    at.run()
    at.button(key="ctl_fig_run").click()
    at.run()
    assert not at.exception
    assert any("would take about" in e.value and "for a sweep" in e.value for e in at.error)   # export's message too


def test_the_multitask_tab_shares_one_representation_across_tasks():
    from rlcore.control.multitask import FOUR_ROOM_TASKS, run_tasks, section54_config

    at = page(EnvChoice("four-room"), "tasks")
    at.slider(key="ctl_mt_state2vec_dim").set_value(20)
    at.number_input(key="ctl_mt_explore_walks").set_value(60)
    at.number_input(key="ctl_mt_seed").set_value(2)
    at.run()
    at.button(key="ctl_mt_learn_go").click()
    at.run()
    assert not at.exception and not at.error, [e.value for e in at.error]
    spec = figure(at, "Average cumulative reward per task")
    expected = run_tasks(rlcore.load_maze("four-room"), FOUR_ROOM_TASKS, section54_config("state2vec", 20),
                         np.random.default_rng(2), n_walks=60, walk_length=100)
    np.testing.assert_allclose(array(trace(spec, "learned (shared representation)")["y"]),
                               [o.average_return for o in expected.outcomes])
    np.testing.assert_allclose(array(trace(spec, "optimal")["y"]), [o.optimal_return for o in expected.outcomes])
    assert len([c for c in charts(at) if "reward" in c.figure["layout"]
                ["title"]["text"]]) == 1 + len(FOUR_ROOM_TASKS)


def test_a_task_without_a_goal_is_an_error():
    at = page(EnvChoice("four-room"), "tasks")
    at.session_state["control_tasks"]["tasks"][0]["goals"] = []
    at.button(key="ctl_mt_learn_go").click()
    at.run()
    assert not at.exception
    assert any("at least one goal" in e.value for e in at.error)
