"""Links: the view state round-trips through the URL; hostile links open the default view."""

from pathlib import Path

import pytest
from streamlit.testing.v1 import AppTest

import rlcore
from pages import _ui
from rlcore import InputError
from rlcore.maze_edit import MAX_PACKED_CHARS, pack_maze, unpack_maze

pytestmark = pytest.mark.usefixtures("app_py_runs_first")
APP = str(Path(__file__).resolve().parent.parent / "app.py")
DRAWN = "#######\n#..#..#\n#.~#X.#\n#.....#\n#S...G#\n#######"


def opened(params: dict, page: str | None = None) -> AppTest:
    """A new session on a link; ``at.notices`` holds the warnings of its runs."""
    at = AppTest.from_file(APP, default_timeout=120)
    at.query_params.update(params)
    at.run()
    at.notices = [w.value for w in at.warning]
    if page is not None:
        at.switch_page(page)
        at.run()
        at.notices += [w.value for w in at.warning]
    assert not at.exception, at.exception
    return at


@pytest.mark.parametrize("value", [True, False, 0, -3, 17, 0.9, 1e-5, "pvf", "true", "10", "'x", "[a]",
                                   "1/√k per episode (thesis §6.4.1)", (1, 10), ["pvf", "random"], [0.5, 2]])
def test_every_widget_value_round_trips_through_its_link_text(value):
    back = _ui.decode_value(_ui.encode_value(value))
    assert back == (list(value) if isinstance(value, tuple) else value)
    assert type(back) is (list if isinstance(value, tuple) else type(value))


def test_a_maze_packs_into_a_short_token_and_back():
    maze = rlcore.PRESETS["three-room"].maze().text
    token = pack_maze(maze)
    assert unpack_maze(token) == maze
    assert len(token) < len(maze) / 10  # 5,000 cells in a few hundred characters


@pytest.mark.parametrize("token", ["", "!!!!", "a" * (MAX_PACKED_CHARS + 1), pack_maze("#" * 30_000),
                                   pack_maze("G.")[:-3], "eJzT0w"])
def test_a_bad_maze_token_is_an_input_error(token):
    with pytest.raises(InputError):
        unpack_maze(token)


def test_a_drawn_maze_and_the_page_settings_round_trip_to_the_same_numbers():
    at = opened({}, "pages/representations.py")
    at.session_state["env_source"] = "Draw / edit"
    at.session_state["maze_text_four-room"] = DRAWN
    at.run()
    at.selectbox(key="repr_0_method").set_value("random").run()
    at.slider(key="repr_0_random_dim").set_value(5).run()
    at.radio(key="repr_policy").set_value("optimal").run()
    assert not at.exception and not at.error
    params = dict(at.query_params)
    assert "maze" in params and "env" not in params
    mse = at.metric[0].value

    again = opened(params, "pages/representations.py")  # a new session: another browser
    assert not again.error
    assert again.title[0].value == "Representations — drawn maze"
    assert again.session_state["env_choice"].text == DRAWN
    assert again.selectbox(key="repr_0_method").value == "random"
    assert again.slider(key="repr_0_random_dim").value == 5
    assert again.metric[0].value == mse
    # and the number is rlcore's, not a stored one
    mdp = rlcore.maze_to_mdp(rlcore.parse_maze(DRAWN))
    phi = rlcore.compute_features(mdp, rlcore.FeatureSpec.of("random", 5))
    assert mse == f"{rlcore.least_squares_fit(phi, rlcore.optimal_values(mdp)).mse:.4g}"


def test_page_settings_survive_a_visit_to_another_page():
    at = opened({"env": "four-room"}, "pages/representations.py")
    at.selectbox(key="repr_0_method").set_value("node2vec").run()
    at.slider(key="repr_0_node2vec_dim").set_value(16).run()
    at.switch_page("pages/maze.py")
    at.run()
    at.switch_page("pages/representations.py")
    at.run()
    assert not at.exception
    assert at.selectbox(key="repr_0_method").value == "node2vec"
    assert at.slider(key="repr_0_node2vec_dim").value == 16


def test_credit_settings_round_trip():
    at = opened({}, "pages/credit.py")
    at.slider(key="cr_lam").set_value(0.5).run()
    at.number_input(key="cr_seed").set_value(3).run()
    params = dict(at.query_params)
    assert params["cr_lam"] == "0.5" and params["cr_seed"] == "3"
    again = opened(params, "pages/credit.py")
    assert again.slider(key="cr_lam").value == 0.5 and again.number_input(key="cr_seed").value == 3
    assert [c.value for c in again.caption] == [c.value for c in at.caption]


@pytest.mark.parametrize("params", [
    {"env": "four-room", "dim": "0"},
    {"env": "four-room", "dim": "1" + "0" * 5000},
    {"env": "four-room", "dim": "²"},
    {"env": "four-room", "repr_0_pvf_dim": "0"},
    {"env": "four-room", "repr_0_pvf_dim": "100000"},
    {"env": "four-room", "repr_0_method": "no-such-method"},
    {"env": "nowhere"},
    {"env": "four-room", "evil": "1"},
    {"__class__": "x"},
    {"maze": "A" * 400_000},
    {"maze": "not base64!"},
    {"maze": pack_maze("#" * 20_000)},
    {"maze": pack_maze("ab\ncd")},
    {"env_gamma": "abc", "env_own_gamma": "false"},
    {"repr_compare": "[1,2,3]"},
    {"cr_lam": "1e999"},
    {"lecture": "yes"},
])
def test_a_hostile_link_opens_the_default_view_with_a_notice(params):
    at = opened(params, "pages/representations.py")
    assert not at.exception
    assert any("could not be opened" in n for n in at.notices), (params, at.notices)
    assert at.title[0].value == "Representations — four-room"
    assert at.selectbox(key="repr_0_method").value == "pvf"
    assert at.slider(key="repr_0_pvf_dim").value == 10
    assert "maze" not in dict(at.query_params)


def test_the_old_short_link_still_opens():
    at = opened({"env": "two-room", "method": "random", "dim": "7"}, "pages/representations.py")
    assert not at.notices
    assert at.title[0].value == "Representations — two-room"
    assert at.slider(key="repr_0_random_dim").value == 7


def test_lecture_link_hides_the_controls_and_the_share_control_writes_both_links():
    at = opened({"env": "two-room"}, "pages/maze.py")
    links = [c.value for c in at.get("code") if "?" in c.value]
    assert any("lecture=1" in link for link in links) and any("lecture" not in link for link in links)
    lecture = opened({"lecture": "1", "env": "two-room", "maze_arrows": "false"}, "pages/maze.py")
    assert lecture.session_state["_lecture"] is True
    styles = " ".join(h.proto.body for h in lecture.get("html"))
    assert "stSidebar" in styles and "display: none" in styles
    assert lecture.toggle(key="maze_arrows").value is False
    assert dict(lecture.query_params).get("lecture") == "1"


def test_a_megabyte_link_opens_the_default_view():
    # Streamlit itself drops a query string over 512 kB before the app sees it, so
    # there is nothing to explain: the default view, and no traceback.
    at = opened({"maze": "A" * 1_000_000}, "pages/representations.py")
    assert at.title[0].value == "Representations — four-room"
