"""The app, headless: every page on every preset, and bad input shown as st.error."""

from pathlib import Path

import numpy as np
import pytest
from streamlit.testing.v1 import AppTest

import rlcore
from appkit import ui
from charts import charts

APP = str(Path(__file__).resolve().parent.parent / "app.py")
PAGES = ["pages/maze.py", "pages/representations.py", "pages/credit.py", "pages/studies.py", "pages/tour.py"]
PLOT_PAGES = PAGES[:3]
ENV_PAGES = PAGES[:2]  # pages that draw the sidebar environment


def fresh(preset: str | None = None) -> AppTest:
    at = AppTest.from_file(APP, default_timeout=120)
    at.run()
    assert not at.exception
    if preset is not None:
        at.sidebar.selectbox(key="env_preset").set_value(preset)
        at.run()
    return at


def test_home_page_runs_and_maps_the_sidebars_environment():
    import base64

    from test_svg_map import cell_pixels, expected_rgb

    at = fresh()
    assert not at.exception and not at.error
    assert "thesis" in at.markdown[0].value
    for preset in ("four-room", "two-room-small"):
        at.sidebar.selectbox(key="env_preset").set_value(preset)
        at.run()
        (image,) = at.get("image")
        head, data = image.proto.imgs[0].url.split(",", 1)
        assert head == "data:image/svg+xml;base64"
        pixels, _ = cell_pixels(base64.b64decode(data).decode())
        mdp = rlcore.load_env(preset)
        v = rlcore.random_policy_values(mdp)
        cells = mdp.coords[:, 0] >= 0
        # the random policy's values of the sidebar's environment, on the log colour scale
        np.testing.assert_array_equal(pixels[mdp.coords[cells, 0], mdp.coords[cells, 1]], expected_rgb(v[cells], "log"))
    at.sidebar.radio(key="env_source").set_value("Draw / edit")
    at.run()
    at.sidebar.text_area(key="maze_text_two-room-small").set_value("#####\n#...#\n#####")   # no goal
    at.run()
    assert not at.exception and not at.get("image")
    assert any("not usable yet" in c.value for c in at.caption)


@pytest.mark.parametrize("preset", list(rlcore.PRESETS))
def test_every_page_runs_on_every_preset(preset):
    at = fresh(preset)
    for page in PAGES:
        at.switch_page(page)
        at.run()
        assert not at.exception, (page, preset, at.exception)
        assert not at.error, (page, preset, [e.value for e in at.error])
        if page in PLOT_PAGES:
            assert charts(at), (page, preset)


def test_values_on_screen_come_from_rlcore():
    at = fresh("two-room")
    at.switch_page("pages/maze.py")
    at.run()
    v = rlcore.optimal_values(rlcore.load_env("two-room"))
    assert f"max {v.max():.3g}" in " ".join(c.value for c in at.caption)


def test_dimension_slider_changes_the_fit():
    at = fresh("four-room")
    at.switch_page("pages/representations.py")
    at.run()
    first = at.metric[0].value
    at.slider(key="repr_0_pvf_dim").set_value(40)
    at.run()
    assert not at.exception
    mdp = rlcore.load_env("four-room")
    phi = rlcore.compute_features(mdp, rlcore.FeatureSpec.of("pvf", 40))
    expected = rlcore.least_squares_fit(phi, rlcore.random_policy_values(mdp)).mse
    assert at.metric[0].value == f"{expected:.4g}" != first


def test_a_bad_drawn_maze_is_an_error_not_a_crash(app_py_runs_first):
    at = fresh()
    at.sidebar.radio(key="env_source").set_value("Draw / edit")
    at.run()
    at.sidebar.text_area(key="maze_text_four-room").set_value("#####\n#..#\n#####")
    at.run()
    assert not at.exception
    assert any("equal length" in e.value for e in at.sidebar.error)
    for page in ENV_PAGES:  # every page on the environment shows the message and stops cleanly
        at.switch_page(page)
        at.run()
        assert not at.exception
        assert any("equal length" in e.value for e in at.error)
    at.sidebar.radio(key="env_source").set_value("Draw / edit")
    at.run()
    at.sidebar.text_area(key="maze_text_four-room").set_value("#####\n#..G#\n#####")
    at.run()
    assert not at.exception and not at.error
    at.switch_page("pages/maze.py")
    at.run()
    assert not at.exception and not at.error
    assert at.title[0].value == "Maze & values — drawn maze"


def test_compare_mode_and_other_methods():
    at = fresh("two-room-small")
    at.switch_page("pages/representations.py")
    at.run()
    at.toggle(key="repr_compare").set_value(True)
    at.run()
    assert not at.exception and not at.error
    assert len(at.metric) == 2


def test_a_study_runs_on_the_studies_page_with_its_claim():
    at = fresh()
    at.switch_page("pages/studies.py")
    at.run()
    at.selectbox(key="study_id").set_value("fig4.4")
    at.button(key="study_run").click()
    at.run()
    assert not at.exception and not at.error
    text = " ".join(m.value for m in at.markdown)
    assert "The thesis:" in text and "Measured here:" in text
    assert charts(at)


def test_credit_page_animates_the_three_learners_and_the_multichain():
    at = fresh()
    at.switch_page("pages/credit.py")
    at.run()
    assert not at.exception and not at.error
    keys = {c.key for c in charts(at)}
    assert keys == {"cr_anim", "cr_errors", "cr_trace", "cr_trace_exact"}  # the multi-chain tab is closed: not run
    assert any("non-zero rewards" in c.value for c in at.caption)
    assert any("paired difference over 20 seeds" in m.value for m in at.markdown)      # the error panel's verdict
    player = next(c for c in charts(at) if c.key == "cr_anim").figure["layout"]["meta"]["player"]
    assert "★" in player["labels"][player["start"]]      # steps: opens on the first reward's frame
    at.radio(key="cr_view").set_value(rlcore.views.CREDIT_VIEWS[1]).run()
    player = next(c for c in charts(at) if c.key == "cr_anim").figure["layout"]["meta"]["player"]
    assert player["start"] == player["n"] - 1 == len(player["labels"]) - 1    # episodes: opens on the run's end
    at.session_state["cr_tab"] = ui.CREDIT_TABS[1]
    at.run()
    assert not at.exception and not at.error
    keys = {c.key for c in charts(at)}
    assert keys == {"mc_graph_0", "mc_graph_1", "mc_rmse", "mc_chains"}


def test_credit_page_reports_a_zero_step_size_as_an_error():
    at = fresh()
    at.switch_page("pages/credit.py")
    at.run()
    at.selectbox(key="cr_alpha_kind").set_value("constant")
    at.run()
    at.number_input(key="cr_alpha_value").set_value(0.0)
    at.run()
    assert not at.exception
    assert any("positive" in e.value for e in at.error)


def test_mse_curves_of_several_methods_on_one_plot():
    at = fresh("two-room-small")
    at.switch_page("pages/representations.py")
    at.run()
    at.multiselect(key="repr_curve_methods").set_value(["pvf", "random", "krylov", "graphwave"])
    at.run()
    assert not at.exception
    at.button(key="repr_curve_go").click()
    at.run()
    assert not at.exception and not at.error
    curve = [c for c in charts(at) if "MSE of the least-squares fit" in c.spec]
    assert curve and all(name in curve[0].spec for name in ("Proto-value functions", "Random", "Krylov",
                                                                  "GraphWave"))


def test_a_pvf_curve_on_a_small_maze_reaches_the_exact_fit_at_the_number_of_states():
    at = fresh("difficult-rooms")                            # 117 states: more than a curve's 100 dimensions
    at.switch_page("pages/representations.py")
    at.run()
    assert not at.exception and not at.error
    mdp = rlcore.load_env("difficult-rooms")

    def pvf_dims():
        curve = next(c.figure for c in charts(at) if c.key == "repr_chart_curve")
        pvf = next(t for t in curve["data"] if t["name"] == "Proto-value functions")
        return max(rlcore.figure_files._array(pvf["x"])), curve

    top, curve = pvf_dims()
    assert top == rlcore.REGISTRY["pvf"].max_dim(mdp, {}) >= mdp.n_states - 1
    assert any(t["name"].endswith(": exact fit") for t in curve["data"])   # d = |S|: V in the span
    assert any("open triangle" in c.value for c in at.caption)
    # A method that trains once per d on the plot: the curves stop at 100, and the caption says so
    at.multiselect(key="repr_curve_methods").set_value(["random"]).run()
    at.button(key="repr_curve_go").click().run()
    assert not at.exception and not at.error
    assert pvf_dims()[0] == 100
    assert any("The curves stop at d = 100" in c.value for c in at.caption)
    assert not any("open triangle" in c.value for c in at.caption)
    # A graph over 600 states: a PVF curve alone stops at 100 too
    at = fresh("three-room")
    at.switch_page("pages/representations.py")
    at.run()
    assert any("The curves stop at d = 100" in c.value for c in at.caption)


def test_a_shared_link_opens_the_same_features():
    at = AppTest.from_file(APP, default_timeout=120)
    at.query_params.update(env="two-room", method="random", dim="7")
    at.run()
    at.switch_page("pages/representations.py")
    at.run()
    assert not at.exception and not at.error
    assert at.title[0].value == "Representations — two-room"
    assert at.selectbox(key="repr_0_method").value == "random"
    assert at.slider(key="repr_0_random_dim").value == 7


def test_the_guided_tour_opens_each_step_on_its_settings():
    from pages.tour import STEPS

    for k, step in enumerate(STEPS):
        at = fresh()
        at.switch_page("pages/tour.py")
        at.run()
        assert not at.exception
        at.button(key=f"tour_{k}").click()
        at.run()
        assert not at.exception and not at.error, step["title"]
        for key, value in step["state"].items():
            assert at.session_state[key] == value, (step["title"], key)
        titles = {"pages/maze.py": "Maze & values", "pages/representations.py": "Representations",
                  "pages/credit.py": "Credit assignment", "pages/studies.py": "Studies",
                  "pages/control.py": "Control"}
        assert at.title[0].value.startswith(titles[step["page"]])


@pytest.mark.parametrize("page", ["pages/maze.py", "pages/representations.py"])
def test_gamma_one_without_a_reachable_terminal_is_an_error_not_a_traceback(page):
    from appkit.ui import EnvChoice

    at = AppTest.from_file(str(Path(__file__).resolve().parent.parent / page), default_timeout=120)
    at.session_state["env_choice"] = EnvChoice("torus", gamma=1.0)  # a ring with no terminal state
    at.run()
    assert not at.exception
    assert any("gamma = 1" in e.value and "no terminal state" in e.value for e in at.error)
