"""Links: the view state round-trips through the URL; hostile links open the default view."""

import json
import math
from pathlib import Path

import pytest
from streamlit.testing.v1 import AppTest

import rlcore
from appkit import ui
from rlcore import InputError
from rlcore.maze_edit import MAX_PACKED_CHARS, pack_maze, unpack_maze
from charts import charts
from golden_views import TWELVE  # a 12 x 12 two-room drawn maze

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
    back = ui.decode_value(ui.encode_value(value))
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


def test_a_link_carries_only_the_open_views_changed_settings_and_stays_short():
    """A 12 x 12 drawn maze, a short session across methods: the link is at most 400 characters,
    holds the shown method's settings only, and reopens on the same numbers."""
    from urllib.parse import urlencode

    at = opened({}, "pages/representations.py")
    at.session_state["env_source"] = "Draw / edit"
    at.session_state["maze_text_four-room"] = TWELVE
    at.run()
    for name in ("node2vec", "struc2vec", "graphwave", "sr"):      # each method's widgets drawn once
        at.selectbox(key="repr_0_method").set_value(name).run()
    at.selectbox(key="repr_0_method").set_value("node2vec").run()
    at.number_input(key="repr_0_node2vec_q").set_value(2.0).run()
    at.slider(key="repr_0_node2vec_dim").set_value(12).run()
    assert not at.exception and not at.error
    params = dict(at.query_params)
    link = "http://localhost:8501/representations?" + urlencode(params)
    assert len(link) <= 400, link
    assert set(params) == {"maze", "repr_0_method", "repr_0_node2vec_q", "repr_0_node2vec_dim"}, params
    mse = at.metric[0].value
    again = opened(params, "pages/representations.py")
    assert again.session_state["env_choice"].text == TWELVE and again.metric[0].value == mse
    assert again.number_input(key="repr_0_node2vec_q").value == 2.0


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
    {"env": "four-room", "repr_0_method": "node2vec", "repr_0_node2vec_p": "nan"},
    {"env": "four-room", "method": "pvf", "dim": "1000000000"},
    {"env": "four-room", "repr_0_state2vec_lr": "2.5"},
    {"env": "two-room-small", "method": "pvf", "dim": "150"},  # within 200: the slider itself refuses it
    {"env": "four-room", "cr_lam": "1.5"},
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
    assert not at.get("code")                   # closed, the share expander draws no code block
    at.session_state[ui.SHARE_OPEN_KEY] = True
    at.run()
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


# --- Every link setting through one checked decoder (appkit.ui.decode_param) -----------------

HOSTILE_NUMBERS = ["nan", "inf", "-inf", "1e308", "-1", "0", "0.5", "1000000000", "2.5"]


@pytest.mark.parametrize("method", sorted(rlcore.REGISTRY))
def test_a_linked_hyperparameter_passes_exactly_when_the_registry_check_passes(method):
    """The link refuses what Param.check refuses (NaN, +-inf, out of bounds), with its message,
    and accepts the rest: the CLI, the widgets and the links share one check."""
    for p in rlcore.REGISTRY[method].params:
        key = f"repr_0_{method}_{p.name}"
        for text in HOSTILE_NUMBERS + list(p.choices or ()):
            problems = ui.read_link({"env": "four-room", key: text}).problems
            try:
                want = p.check(ui.decode_value(text) if p.choices is None else text)
            except InputError as err:
                assert problems and str(err).rstrip(".") in problems[0], (key, text, problems)
            else:
                assert not problems, (key, text, problems)
                assert ui.read_link({key: text}).values[key] == want


@pytest.mark.parametrize("method", sorted(rlcore.REGISTRY))
def test_a_linked_dimension_lies_within_the_slider_and_on_its_step(method):
    m = rlcore.REGISTRY[method]
    good = [m.min_dim, m.min_dim + m.dim_step, ui.MAX_APP_DIM - (ui.MAX_APP_DIM - m.min_dim) % m.dim_step]
    bad = [str(d) for d in (m.min_dim - 1, 0, -5, ui.MAX_APP_DIM + 1, 10 ** 9)] + ["1" + "0" * 5000]
    for dim in good:
        assert ui.read_link({"method": method, "dim": str(dim)}).values[f"repr_0_{method}_dim"] == dim
    for dim in bad + ([str(m.min_dim + 1)] if m.dim_step > 1 else []):
        assert ui.read_link({"method": method, "dim": dim}).problems, dim
        assert ui.read_link({f"repr_1_{method}_dim": dim}).problems, dim
    for text in ["nan", "²", "1.5", "true", "[10]", "ten"]:
        assert ui.read_link({f"repr_0_{method}_dim": text}).problems, text


def test_the_declared_link_bounds_are_the_widgets_own():
    """The declared settings (rlcore.views) against the widgets as drawn: min, max and options of each control,
    and every declared setting drawn by some view (a setting drawn only under a condition is opened so)."""
    widgets, tab_labels = {}, []
    schedules = rlcore.views.CREDIT_SCHEDULES
    # Each credit and control tab runs only when open: open each in turn.
    for page, link in [("pages/credit.py", {"cr_tab": tab}) for tab in ui.CREDIT_TABS] + [
            ("pages/representations.py", {})] + [("pages/control.py", {"ctl_tab": tab}) for tab in ui.CONTROL_TABS] + [
            ("pages/credit.py", {"cr_maze_alpha_kind": "'" + schedules[1], "cr_beta_same": "false",
                                 "cr_beta_kind": "'" + schedules[2], "cr_env": "'" + rlcore.views.CREDIT_ENVS[1],
                                 "env": "two-room-small"}),
            ("pages/credit.py", {"cr_env": "'" + rlcore.views.CREDIT_ENVS[1], "env": "two-room-small"}),
            ("pages/credit.py", {"cr_alpha_kind": "'" + schedules[1]}),
            ("pages/credit.py", {"cr_alpha_kind": "'" + schedules[2], "cr_beta_same": "false",
                                 "cr_beta_kind": "'" + schedules[1]}),
            ("pages/credit.py", {"cr_tab": ui.CREDIT_TABS[1], "mc_alpha_kind": "'" + schedules[1]}),
            ("pages/maze.py", {}), ("pages/editor.py", {}), ("pages/studies.py", {}),
            ("pages/maze.py", {"maze_live": "true"}), ("pages/editor.py", {"edit_kind": "G"}),
            ("pages/editor.py", {"edit_kind": "X"}),
            ("pages/representations.py", {"repr_compare": "true", "repr_tab": "'" + ui.REPR_TABS[1]})]:
        at = opened({"env_own_gamma": "false", **link}, page)
        assert not at.exception, link
        widgets.update({w.key: w for kind in ("slider", "number_input", "select_slider", "checkbox", "radio",
                                              "multiselect", "toggle", "selectbox")
                        for w in getattr(at, kind) if w.key})
        tab_labels.append(tuple(t.label for t in at.tabs))
    assert tab_labels[0] == tab_labels[1] == ui.CREDIT_TABS and tab_labels[2] == tab_labels[-1] == ui.REPR_TABS
    assert tab_labels[3] == tab_labels[4] == tab_labels[5] == ui.CONTROL_TABS
    for key, options in ui.LINK_LISTS.items():                # as drawn: methods by their labels
        shown = [rlcore.REGISTRY[o].label if o in rlcore.REGISTRY else str(o) for o in options]
        assert list(widgets[key].options) == shown, key
    for key, rule in ui.LINK_SETTINGS.items():
        if key in ("cr_tab", "repr_tab", "ctl_tab") + ui.SHOWN_KEYS + rlcore.views.DRAWN_RANGES:
            continue               # the tabs' labels, checked above; no widget; ranges of the page's (test_app_*)
        widget = widgets[key]
        if rule.env_bounds:                                    # its bounds are the environment's, not declared
            continue
        if rule.choices is not None:     # as drawn: a format_func may follow each option (the editor's "#  wall")
            shown = tuple(widget.options)
            assert len(shown) == len(rule.choices) and all(
                o == str(c) or o.startswith(f"{c} ") or c in rlcore.REGISTRY and o == rlcore.REGISTRY[c].label
                for o, c in zip(shown, rule.choices)), (key, shown)
        elif rule.kind in (int, float):
            lo = widget.min if hasattr(widget, "min") else None
            assert lo == rule.low, (key, lo, rule.low)
            hi = widget.max
            assert (hi == rule.high) or (rule.high == ui.MAX_WIDGET_INT and hi in (None, rule.high)), (key, hi)


@pytest.mark.parametrize("params", [
    {"cr_lam": "0.5", "cr_seed": "3", "mc_m": "16", "mc_n": "32", "mc_k": "2048", "mc_seeds": "1"},
    {"env_own_gamma": "false", "env_gamma": "1.0", "repr_policy": "optimal"},
    {"repr_0_node2vec_graph": "true", "repr_0_node2vec_p": "4", "repr_0_node2vec_num_walks": "3.0"},
    {"ctl_fig_runs": "20", "ctl_fig_walks": "10000", "ctl_mt_explore_walks": "5000", "ctl_on_goal": "stop",
     "ctl_fig_dims": "[100,5]", "ctl_fig_methods": '["sr","pvf"]'},
])
def test_settings_within_their_bounds_are_accepted_and_typed_as_their_widget(params):
    link = ui.read_link(params)
    assert not link.problems
    for key, value in link.values.items():
        if key in ui.LINK_LISTS:
            assert value == json.loads(params[key])
            continue
        assert isinstance(value, ui.link_rule(key).kind) and not (isinstance(value, float) and math.isnan(value))
    assert ui.read_link({"repr_0_node2vec_p": "4"}).values["repr_0_node2vec_p"] == 4.0
    assert type(ui.read_link({"repr_0_node2vec_p": "4"}).values["repr_0_node2vec_p"]) is float


@pytest.mark.parametrize("params", [
    {"cr_lam": "1.5"}, {"cr_lam": "nan"}, {"cr_eta": "-0.1"}, {"cr_seed": "-1"}, {"cr_seed": "1.5"},
    {"mc_m": "3"}, {"mc_n": "0"}, {"mc_n": "33"}, {"mc_k": "1000000000"}, {"mc_seeds": "true"},
    {"env_gamma": "0"}, {"env_gamma": "1.01"}, {"env_own_gamma": "1"}, {"repr_policy": "greedy"},
    {"repr_0_method": "evil"}, {"ctl_method": "nope"}, {"repr_0_pvf_seed": "-3"},
    {"ctl_node2vec_walk_length": "0"}, {"ctl_mt_state2vec_discount": "nan"},
    # Control's tabs run only when open: a closed tab's settings are checked here or nowhere
    {"ctl_fig_runs": "50"}, {"ctl_fig_walks": "0"}, {"ctl_walks": "10001"}, {"ctl_seed": "-1"},
    {"ctl_mt_explore_length": "5001"}, {"ctl_mt_tool": "wall"}, {"ctl_graph": "guessed"},
    {"ctl_fig_dims": "[7]"}, {"ctl_fig_dims": "[5,5]"}, {"ctl_fig_dims": "5"}, {"ctl_fig_dims": '["5"]'},
    {"ctl_fig_methods": '["pvf","nope"]'}, {"ctl_fig_methods": "pvf"},
])
def test_out_of_range_settings_are_refused_before_any_widget_sees_them(params):
    assert ui.read_link(params).problems


# --- The sidebar's Draw box and upload (issue 11, item 7) ---------------------------------------

CR_DRAWN = DRAWN.replace("\n", "\r")


def drawn(text: str, runs: int = 1) -> AppTest:
    at = opened({})
    at.session_state["env_source"] = "Draw / edit"
    at.session_state["maze_text_four-room"] = text
    for _ in range(runs):
        at.run()
    assert not at.exception, at.exception
    return at


def test_cr_only_line_ends_in_the_draw_box_read_as_in_the_cli():
    at = drawn(CR_DRAWN)
    assert not at.error
    assert unpack_maze(dict(at.query_params)["maze"]) == DRAWN  # the link carries the rows as read
    mdp, maze = ui.load(at.session_state["env_choice"])
    assert maze.rows == rlcore.parse_maze(DRAWN).rows


def test_a_failed_parse_is_not_repeated_on_every_rerun(monkeypatch):
    calls = []
    parse = rlcore.parse_maze
    monkeypatch.setattr(rlcore, "parse_maze", lambda *a, **k: calls.append(a[0]) or parse(*a, **k))
    bad = DRAWN.replace("S", "q") + "\n# failing on purpose #"
    at = drawn(bad, runs=3)
    assert any("unknown character" in e.value for e in at.error)
    assert calls.count(bad) == 1  # the sidebar and the page asked on 4 runs; one parse


def test_a_huge_paste_is_refused_before_parsing(monkeypatch):
    calls = []
    parse = rlcore.parse_maze
    monkeypatch.setattr(rlcore, "parse_maze", lambda *a, **k: calls.append(len(a[0])) or parse(*a, **k))
    huge = (DRAWN + "\n") * 20_000  # 1 MB
    at = drawn(huge)
    assert any("bytes; at most 64,000" in e.value for e in at.error), [e.value for e in at.error]
    assert len(huge) not in calls
    assert at.session_state["env_choice"] == ui.EnvChoice("four-room")  # the preset meanwhile, said so
    assert "maze" not in dict(at.query_params)


@pytest.mark.parametrize("content", [
    b"\xef\xbb\xbf" + DRAWN.replace("\n", "\r\n").encode() + b"\r\n",  # Windows Notepad
    CR_DRAWN.encode() + b"\r",                                             # classic Mac
    ("\n".join(row + "  \t" for row in DRAWN.split("\n")) + "\n\n").encode(),  # trailing blanks
])
def test_an_uploaded_maze_with_a_bom_cr_or_trailing_blanks_opens(content):
    at = opened({})
    at.session_state["env_source"] = "Upload"
    at.run()
    at.sidebar.get("file_uploader")[0]  # the uploader is drawn
    at.file_uploader(key="maze_upload").upload("mine.txt", content, "text/plain").run()
    assert not at.exception and not at.error, [e.value for e in at.error]
    choice = at.session_state["env_choice"]
    assert choice.name == "mine"
    assert ui.load(choice)[1].rows == rlcore.parse_maze(DRAWN).rows
    assert unpack_maze(dict(at.query_params)["maze"]) == DRAWN


def test_an_oversized_upload_is_refused_with_a_message():
    at = opened({})
    at.session_state["env_source"] = "Upload"
    at.run()
    at.file_uploader(key="maze_upload").upload("big.txt", b"#" * (ui.MAX_UPLOAD_BYTES + 1), "text/plain").run()
    assert not at.exception
    assert any("larger than 64 kB" in e.value for e in at.error)
    assert at.session_state["env_choice"] == ui.EnvChoice("four-room")


def test_an_uploaded_binary_file_named_txt_gets_a_clear_message():
    at = opened({}, "pages/representations.py")
    at.session_state["env_source"] = "Upload"
    at.run()
    binary = bytes(range(256)) * 200  # 51,200 bytes: under the size limit, not a maze
    at.file_uploader(key="maze_upload").upload("photo.txt", binary, "text/plain").run()
    assert not at.exception
    assert any("unknown character" in e.value for e in at.error), [e.value for e in at.error]
    assert not charts(at)  # the page stops at the error, nothing computed


@pytest.mark.parametrize("browser_url, url_path, expected", [
    ("http://host:8501/maze", "maze", "http://host:8501/maze"),          # the page's own address
    ("http://host:8501/", "", "http://host:8501/"),
    ("http://host:8501", "", "http://host:8501/"),
    ("http://host/app/credit", "credit", "http://host/app/credit"),     # served under a base path
    ("http://host/app/", "maze", "http://host/app/maze"),                # the default page's address
    ("http://host/maze?env=x", "maze", "http://host/maze"),
])
def test_share_link_address(browser_url, url_path, expected):
    assert ui.page_url(browser_url, url_path) == expected
