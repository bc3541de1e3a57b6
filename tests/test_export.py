"""Exports: PNG / SVG drawn by the system's Chromium, CSV of a figure's data, the credit GIF,
and view settings as JSON through the app's link mechanism and the CLI."""

import csv
import io
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from streamlit.testing.v1 import AppTest

import rlcore
from rlcore import figure_files, plots
from rlcore.cli import main
from charts import charts

APP = str(Path(__file__).resolve().parent.parent / "app.py")
needs_chromium = pytest.mark.skipif(figure_files.chromium_path() is None, reason="no Chromium installed")


@pytest.fixture(scope="module")
def four_room():
    mdp = rlcore.load_env("four-room")
    v = rlcore.state_values(mdp, "random")
    kinds = rlcore.cell_kinds(rlcore.PRESETS["four-room"].maze())
    return mdp, v, plots.state_map(mdp, v, "Random policy V", kinds=kinds, scale="log")


@needs_chromium
def test_png_has_the_requested_size_and_is_not_blank(four_room):
    png = figure_files.figure_image(four_room[2], "png")
    image = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
    assert image.shape == (900, 1600, 3)
    assert image.std() > 20                       # a heatmap, not a white page
    wall = np.all(image == [0x3B, 0x3B, 0x3B], axis=-1).mean()
    assert 0.05 < wall < 0.6                      # the maze's walls are drawn in their grey
    sharp = figure_files.figure_image(four_room[2], "png", width=400, height=300, scale=2)
    assert Image.open(io.BytesIO(sharp)).size == (800, 600)


@needs_chromium
def test_svg_is_xml_with_the_title(four_room):
    svg = figure_files.figure_image(four_room[2], "svg")
    root = ET.fromstring(svg)
    assert root.tag.endswith("svg")
    texts = ["".join(t.itertext()) for t in root.iter() if t.tag.endswith("text")]   # the title is bold: a tspan
    assert "Random policy V" in texts


def test_bad_image_requests_are_input_errors(four_room):
    with pytest.raises(rlcore.InputError):
        figure_files.figure_image(four_room[2], "jpeg")
    with pytest.raises(rlcore.InputError):
        figure_files.figure_image(four_room[2], "png", width=10)
    with pytest.raises(rlcore.InputError):
        figure_files.figure_image(four_room[2], "png", scale=0)


def _read_csv(text):
    rows = list(csv.DictReader(io.StringIO(text)))
    assert list(rows[0]) == list(figure_files.CSV_COLUMNS)
    return rows


def test_csv_round_trips_a_heatmaps_z_and_a_curves_x_y(four_room):
    mdp, v, fig = four_room
    rows = [r for r in _read_csv(figure_files.figure_csv(fig)) if r["name"] == "value"]
    z = np.asarray(fig.data[[t.name for t in fig.data].index("value")].z, dtype=float)
    back = np.full(z.shape, np.nan)
    for r in rows:
        back[int(r["i"]), int(r["j"])] = float(r["z"]) if r["z"] else np.nan
        assert (int(r["x"]), int(r["y"])) == (int(r["j"]), int(r["i"]))
    assert len(rows) == z.size
    np.testing.assert_array_equal(np.isnan(back), np.isnan(z))
    np.testing.assert_array_equal(back[~np.isnan(z)], z[~np.isnan(z)])   # full precision, exactly

    x = np.array([1, 2, 4, 8])
    curve = plots.curves(x, {"a": np.array([0.5, 0.25, 1 / 3, np.nan])}, "t", "d", "MSE")
    rows = [r for r in _read_csv(figure_files.figure_csv(curve)) if r["name"] == "a"]
    assert [int(r["x"]) for r in rows] == x.tolist()
    assert [float(r["y"]) if r["y"] else None for r in rows] == [0.5, 0.25, 1 / 3, None]


def test_table_csv_keeps_the_values_not_the_colours(four_room):
    mdp, v, _ = four_room
    rows = list(csv.DictReader(io.StringIO(figure_files.table_csv({"state": mdp.state_names(), "value": v}))))
    assert [r["state"] for r in rows] == mdp.state_names()
    assert [float(r["value"]) for r in rows] == v.tolist()


@pytest.fixture(scope="module")
def credit_frames():
    mdp = rlcore.load_env("open-world")
    first = int(rlcore.animation_frames(mdp, n_episodes=30, seed=0).reward_episodes[0])   # learning starts
    return mdp, rlcore.animation_frames(mdp, n_episodes=30, seed=0, view="steps", window=(first, first + 1))


def test_gif_has_a_frame_per_animation_frame_coloured_by_value(credit_frames):
    mdp, frames = credit_frames
    n = frames.values.shape[0]
    labels = [f"ep {int(e) + 1} · t {int(t)}" for e, t in zip(frames.episode, frames.step)]
    lo, hi = 0.0, float(frames.values.max())
    assert hi > 0
    gif = Image.open(io.BytesIO(figure_files.animation_gif(frames, mdp.grid_shape, mdp.coords, labels=labels,
                                                     zrange=(lo, hi), cell_px=10, fps=10)))
    assert gif.n_frames == n
    assert gif.info["duration"] == 100                       # 10 frames a second
    images = []
    for f in range(n):
        gif.seek(f)
        images.append(np.asarray(gif.convert("RGB")))
    assert all(not np.array_equal(images[f], images[f + 1]) for f in range(n - 1) if
               not np.array_equal(frames.values[f], frames.values[f + 1]))
    assert not np.array_equal(images[0], images[-1])
    # the centre of state s's cell in panel p of frame f has Viridis's colour of its value
    lut = figure_files.gif_palette()
    h, w = mdp.grid_shape
    f, top, panel_w = n - 1, 22, w * 10 + 8
    for p in range(3):
        for s in np.flatnonzero(mdp.coords[:, 0] >= 0)[::7]:
            r, c = mdp.coords[s]
            level = round((float(frames.values[f, p, s]) - lo) / (hi - lo) * (figure_files.N_LEVELS - 1))
            pixel = images[f][top + r * 10 + 5, p * panel_w + c * 10 + 5]
            assert tuple(pixel) == tuple(lut[level])


def test_frames_csv_has_every_learners_value(credit_frames):
    mdp, frames = credit_frames
    rows = list(csv.DictReader(io.StringIO(figure_files.frames_csv(frames, mdp.state_names()))))
    n_frames, _, n_states = frames.values.shape
    assert len(rows) == n_frames * n_states
    last = rows[-1]
    assert int(last["frame"]) == n_frames - 1 and int(last["state"]) == n_states - 1
    for k, name in enumerate(frames.labels):
        assert float(last[name]) == float(frames.values[-1, k, -1])


def test_gif_refuses_too_many_frames(credit_frames):
    mdp, frames = credit_frames

    class Many:
        values = np.zeros((figure_files.MAX_GIF_FRAMES + 1, 3, mdp.n_states))
        labels = frames.labels

    with pytest.raises(rlcore.InputError):
        figure_files.animation_gif(Many, mdp.grid_shape, mdp.coords)


# --- settings ---------------------------------------------------------------------------

DRAWN = "#######\n#..#..#\n#.~#X.#\n#.....#\n#S...G#\n#######"


def test_settings_json_round_trips_through_the_apps_link_mechanism(app_py_runs_first):
    from appkit import downloads, ui

    at = AppTest.from_file(APP, default_timeout=120)
    at.query_params.update({"maze": rlcore.pack_maze(DRAWN), "maze_value_scale": "quantile", "maze_arrows": "false",
                            "env_own_gamma": "false", "env_gamma": "0.8"})
    at.run()
    at.switch_page("pages/maze.py")
    at.run()
    assert not at.exception and not at.warning
    params = {k: v for k, v in at.query_params.items()}      # the view, as the page's link
    params = {k: v[0] if isinstance(v, list) else v for k, v in params.items()}
    view = downloads.settings_of_params("maze", params)
    assert view.maze == DRAWN and view.settings["maze_value_scale"] == "quantile"
    assert view.settings["maze_arrows"] is False and view.settings["env_gamma"] == 0.8
    back = figure_files.read_settings(view.to_json().encode())
    assert back == view
    again = downloads.settings_params(back)
    assert again == params
    link = ui.read_link(again)
    assert not link.problems
    for key in ("maze_value_scale", "maze_arrows", "env_gamma", "env_own_gamma"):
        assert link.values[key] == at.session_state[key]


def test_bad_settings_are_refused_like_a_bad_link():
    from appkit import downloads, ui

    good = figure_files.ViewSettings("maze", {"maze_value_scale": "log"}, env="two-room")
    assert not ui.read_link(downloads.settings_params(good)).problems
    for bad in (figure_files.ViewSettings("maze", {"no_such_key": 1}, env="two-room"),
                figure_files.ViewSettings("maze", {}, env="no-such-maze"),
                figure_files.ViewSettings("maze", {"maze_value_scale": "x" * 300}, env="two-room"),
                figure_files.ViewSettings("maze", {}, maze="#G#\n#.")):
        try:
            problems = ui.read_link(downloads.settings_params(bad)).problems
        except rlcore.InputError:
            problems = ("refused",)
        assert problems, bad
    for text in ("{bad", "[]", '{"kind": "x"}', json.dumps({"kind": figure_files.SETTINGS_KIND, "version": 1,
                                                            "page": "maze", "settings": {}}),
                 json.dumps({"kind": figure_files.SETTINGS_KIND, "version": 1, "page": "maze", "env": "four-room",
                             "settings": {"maze_arrows": {"nested": 1}}}),
                 '{"kind": "rlcore view settings", "version": 1, "page": "maze", "env": "x", "settings": {"a": NaN}}'):
        with pytest.raises(rlcore.InputError):
            figure_files.read_settings(text)


def _settings_file(tmp_path, page="maze", **settings):
    path = tmp_path / "view.json"
    path.write_text(figure_files.ViewSettings(page, settings, env="two-room").to_json())
    return path


def test_cli_recomputes_the_view_from_its_settings(tmp_path, capsys, four_room):
    path = tmp_path / "view.json"
    path.write_text(figure_files.ViewSettings("maze", {"maze_value_scale": "log", "maze_arrows": False},
                                        env="four-room").to_json())
    out = tmp_path / "v.csv"
    assert main(["export", "--settings", str(path), "--out", str(out)]) == 0
    assert json.loads(capsys.readouterr().out)["figure"] == "maze_random"
    assert out.read_text() == figure_files.figure_csv(four_room[2])   # the same figure as the page draws


@needs_chromium
def test_cli_writes_a_png(tmp_path, capsys):
    out = tmp_path / "v.png"
    path = _settings_file(tmp_path, maze_value_scale="linear")
    assert main(["export", "--settings", str(path), "--out", str(out), "--figure", "maze_optimal",
                 "--width", "800", "--height", "450"]) == 0
    assert Image.open(out).size == (800, 450)


def _doc(page, env="two-room-small", **settings):
    return json.dumps({"kind": figure_files.SETTINGS_KIND, "version": 1, "page": page, "env": env, "settings": settings})


@pytest.mark.parametrize("content, extra, out, says", [
    ("{not json", [], "x.png", "not JSON"),
    (None, ["--figure", "nope"], "x.png", "nope"),
    (_doc("tour"), [], "x.png", "tour"),
    (_doc("editor", edit_policy="greedy"), [], "x.png", "edit_policy"),
    (_doc("maze", env="two-room", maze_value_scale="loud"), [], "x.png", "maze_value_scale"),
    (_doc("maze"), [], "x.gif", "GIF"),
    (_doc("maze"), ["--figure", "cr_anim"], "x.csv", "cr_anim"),
    # the Credit page's animation
    (_doc("credit", cr_lam=0.5), [], "x.png", ".gif, .mp4 or .csv"),
    (_doc("credit", cr_lam=1.5), [], "x.csv", "cr_lam"),
    (_doc("credit", cr_eta="high"), [], "x.gif", "cr_eta"),
    (_doc("credit", cr_env="the moon"), [], "x.csv", "cr_env"),
    (_doc("credit", cr_n=10**9), [], "x.csv", "cr_n"),
    (_doc("credit", cr_n=0), [], "x.csv", "cr_n"),
    (_doc("credit", cr_seed=-1), [], "x.csv", "cr_seed"),
    (_doc("credit", cr_alpha_kind="bogus"), [], "x.csv", "cr_alpha_kind"),
    (_doc("credit", cr_alpha_kind="constant", cr_alpha_value=2.0), [], "x.csv", "cr_alpha_value"),
    (_doc("credit", cr_beta_same=False, cr_beta_kind="n(s)^-d per visit (thesis §6.4.2)", cr_beta_d=-1), [],
     "x.csv", "cr_beta_d"),
    (_doc("credit", cr_n=5, cr_window=[4, 9]), [], "x.csv", "cr_window"),
    (_doc("credit", cr_window=[3, 2]), [], "x.csv", "cr_window"),
    (_doc("credit", cr_window="3-5"), [], "x.csv", "cr_window"),
    (_doc("credit", cr_stride=3), [], "x.csv", "cr_stride"),
    (_doc("credit", cr_stride=True), [], "x.csv", "cr_stride"),
    (_doc("credit", cr_speed=7), [], "x.gif", "cr_speed"),
    (_doc("credit", "tree", cr_env="the sidebar's environment"), [], "x.csv", "graph"),
    (_doc("credit", "three-room", cr_env="the sidebar's environment", cr_n_env=2000), [], "x.csv", "budget"),
    # the Control page's GRPI run
    (_doc("control"), [], "x.gif", "GIF"),
    (_doc("control"), ["--figure", "control_mt_returns"], "x.csv", "placed by clicks"),
    (_doc("control"), ["--figure", "control_mt_policy_0"], "x.png", "placed by clicks"),
    (_doc("representations"), ["--figure", "repr_chart_pca_map"], "x.csv", "selected on the PCA"),
    (_doc("representations"), ["--figure", "repr_chart_curve"], "x.csv", "python -m rlcore fit"),
    (_doc("deep"), ["--figure", "deep_run"], "x.csv", "python -m rlcore deep"),
    (_doc("deep"), ["--figure", "cr_trace"], "x.csv", "deep_curves"),
    (_doc("studies", study_id="tab4.1"), ["--figure", "study_fig_fig4.6"], "x.csv", "study_fig_tab4.1"),
    (_doc("studies", study_id="fig9.9"), [], "x.csv", "study_id"),
    # the Credit page's trace maps and multi-chain
    (_doc("credit", cr_state=10**6), ["--figure", "cr_trace"], "x.csv", "cr_state"),
    (_doc("credit", cr_state="a"), ["--figure", "cr_trace_exact"], "x.csv", "cr_state"),
    (_doc("credit", cr_lam=-0.1), ["--figure", "cr_trace_exact"], "x.csv", "cr_lam"),
    (_doc("credit", mc_m=3), ["--figure", "mc_rmse"], "x.csv", "mc_m"),
    (_doc("credit", mc_n=0), ["--figure", "mc_graph_0"], "x.csv", "mc_n"),
    (_doc("credit", mc_k=10**6), ["--figure", "mc_chains"], "x.csv", "mc_k"),
    (_doc("credit", mc_seeds=21), ["--figure", "mc_rmse"], "x.csv", "mc_seeds"),
    (_doc("credit", mc_alpha_kind="constant", mc_alpha_value=3.0), ["--figure", "mc_rmse"], "x.csv", "mc_alpha_value"),
    (_doc("credit", mc_m=128, mc_n=32, mc_k=2048, mc_seeds=20), ["--figure", "mc_rmse"], "x.csv", "budget"),
    # the Control page's preview and Fig 4.8 sweep
    (_doc("control", "tree"), ["--figure", "control_preview"], "x.csv", "graph"),
    (_doc("control", ctl_fig_methods=["pvf", "nope"]), ["--figure", "control_sweep_chart"], "x.csv",
     "ctl_fig_methods"),
    (_doc("control", ctl_fig_methods=[]), ["--figure", "control_sweep_chart"], "x.csv", "ctl_fig_methods"),
    (_doc("control", ctl_fig_dims=[7]), ["--figure", "control_sweep_chart"], "x.csv", "ctl_fig_dims"),
    (_doc("control", ctl_fig_dims=[5, 5]), ["--figure", "control_sweep_chart"], "x.csv", "ctl_fig_dims"),
    (_doc("control", ctl_fig_runs=0), ["--figure", "control_sweep_chart"], "x.csv", "ctl_fig_runs"),
    (_doc("control", ctl_fig_walks=10**6), ["--figure", "control_sweep_chart"], "x.csv", "ctl_fig_walks"),
    (_doc("control", "three-room", ctl_fig_methods=["node2vec", "struc2vec"], ctl_fig_dims=[5, 10, 20, 30, 40],
          ctl_fig_runs=20), ["--figure", "control_sweep_chart"], "x.csv", "240 s"),
    (_doc("control", ctl_method="nope"), [], "x.csv", "ctl_method"),
    (_doc("control", ctl_pvf_dim=10_000), [], "x.csv", "ctl_pvf_dim"),
    (_doc("control", ctl_walks=0), [], "x.csv", "ctl_walks"),
    (_doc("control", ctl_walks=10_000, ctl_length=10_000), [], "x.csv", "1,000,000"),
    (_doc("control", ctl_graph="guessed"), [], "x.csv", "ctl_graph"),
    (_doc("control", ctl_on_goal="fly"), [], "x.csv", "ctl_on_goal"),
    (_doc("control", ctl_method="node2vec", ctl_node2vec_p=-1), [], "x.csv", "p must"),
    (_doc("control", ctl_walks=1, ctl_length=1), [], "x.csv", "samples"),
    (_doc("control", ctl_walks=40, ctl_length=60, ctl_start=10**6), [], "x.csv", "ctl_start"),
    (_doc("control", "tree"), [], "x.csv", "graph"),
])
def test_cli_bad_settings_exit_2_with_one_line(tmp_path, capsys, content, extra, out, says):
    if content is None:
        path = _settings_file(tmp_path)
    else:
        path = tmp_path / "bad.json"
        path.write_text(content)
    assert main(["export", "--settings", str(path), "--out", str(tmp_path / out), *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1
    assert says in err, err
    assert not (tmp_path / out).exists()


def test_cli_recomputes_every_representations_figure_as_the_page_draws_it(app_py_runs_first, tmp_path, capsys):
    import plotly.io as pio

    from appkit import downloads, ui
    from rlcore.views.representations import figure_keys

    link = {"env": "two-room-small", "repr_0_method": "random", "repr_0_random_dim": "6", "repr_0_random_seed": "3",
            "repr_policy": "optimal", "repr_value_scale": "linear", "repr_pca_colour": "room"}
    at = AppTest.from_file(APP, default_timeout=120)
    at.query_params.update(link)
    at.run()
    at.switch_page("pages/representations.py")
    page = {}
    for tab in ui.REPR_TABS:                                   # only the open tab draws its figures
        at.session_state["repr_tab"] = tab
        at.run()
        assert not at.exception
        page.update({c.key: pio.from_json(c.spec) for c in charts(at)})
    params = {k: v[0] if isinstance(v, list) else v for k, v in at.query_params.items()}
    view = downloads.settings_of_params("representations", params)
    keys = figure_keys(view)
    assert set(keys) <= set(page) and len(keys) == 5
    path = tmp_path / "view.json"
    path.write_text(view.to_json())
    for key in keys:
        out = tmp_path / f"{key}.csv"
        assert main(["export", "--settings", str(path), "--out", str(out), "--figure", key]) == 0
        assert json.loads(capsys.readouterr().out)["figure"] == key
        assert out.read_text() == figure_files.figure_csv(page[key]), key       # the same numbers as the page's


def test_cli_refuses_a_representation_it_cannot_build(tmp_path, capsys):
    path = tmp_path / "view.json"
    path.write_text(figure_files.ViewSettings("representations", {"repr_0_method": "pvf", "repr_0_pvf_dim": 10_000},
                                        env="two-room-small").to_json())
    assert main(["export", "--settings", str(path), "--out", str(tmp_path / "x.csv")]) == 2
    assert "repr_0_pvf_dim" in capsys.readouterr().err


# --- Every page's view recomputed by the CLI, compared with the page's own figures ----------

def _page_view(link: dict, page: str, click: str | None = None):
    """Drive ``pages/<page>.py`` in AppTest from a link (and a button click), then return its
    plotly figures' JSON documents by key and the view's settings as the export menu writes them."""
    from appkit import downloads

    at = AppTest.from_file(APP, default_timeout=240)
    at.query_params.update(link)
    at.run()
    at.switch_page(f"pages/{page}.py")
    at.run()
    if click is not None:
        at.button(key=click).click()
        at.run()
    assert not at.exception and not at.error, [e.value for e in at.error]
    figures = {c.key: c.figure for c in charts(at)}
    params = {k: v[0] if isinstance(v, list) else v for k, v in at.query_params.items()}
    return figures, downloads.settings_of_params(page, params), at


def _export_cli(tmp_path, capsys, view, key, suffix="csv"):
    path = tmp_path / "view.json"
    path.write_text(view.to_json())
    out = tmp_path / f"{key}.{suffix}"
    assert main(["export", "--settings", str(path), "--out", str(out), "--figure", key]) == 0
    assert json.loads(capsys.readouterr().out)["figure"] == key
    return out


def test_cli_recomputes_the_editors_value_map_as_the_page_draws_it(app_py_runs_first, tmp_path, capsys):
    import plotly.io as pio

    drawn = "#######\n#S..#.#\n#.X...#\n#....G#\n#######"
    figures, view, _ = _page_view({"maze": rlcore.pack_maze(drawn), "edit_policy": "optimal",
                                   "maze_value_scale": "quantile"}, "editor")
    assert view.maze == drawn and view.settings["maze_value_scale"] == "quantile"   # the scale it draws
    page = pio.from_json(json.dumps(figures["edit_values"]))
    out = _export_cli(tmp_path, capsys, view, "edit_values")
    assert out.read_text() == figure_files.figure_csv(page)                   # the same numbers as the page's
    assert page.layout.title.text == "V* of this maze"                  # the optimal values, as chosen
    path = tmp_path / "view.json"
    assert main(["export", "--settings", str(path), "--out", str(tmp_path / "d.csv"), "--figure", "edit_delta"]) == 2
    assert "before the last edit" in capsys.readouterr().err


def test_cli_recomputes_the_maze_pages_maps_as_the_page_draws_them(app_py_runs_first, tmp_path, capsys):
    import plotly.io as pio

    figures, view, _ = _page_view({"env": "two-room-small", "maze_value_scale": "quantile", "maze_arrows": "false",
                                   "env_own_gamma": "false", "env_gamma": "0.8"}, "maze")
    assert view.settings["env_gamma"] == 0.8 and view.settings["maze_arrows"] is False
    for key in ("maze_random", "maze_optimal"):
        page = pio.from_json(json.dumps(figures[key]))
        out = _export_cli(tmp_path, capsys, view, key)
        assert out.read_text() == figure_files.figure_csv(page), key              # the same numbers as the page's
    # gamma 0.8 is the one drawn (not the preset's 0.9): the random policy's V at the goal's
    # neighbours differs between the two, so a CLI that ignored env_gamma would fail above.
    v08 = rlcore.state_values(rlcore.load_env("two-room-small", 0.8), "random")
    v09 = rlcore.state_values(rlcore.load_env("two-room-small"), "random")
    assert not np.allclose(v08, v09)


def _frames_of(spec: dict) -> np.ndarray:
    """The page's animation values ``[frame, panel, row, col]`` (NaN off the grid) from its JSON."""
    return np.stack([np.stack([figure_files._array(d["z"]) for d in f["data"] if "z" in d]) for f in spec["frames"]])


@pytest.mark.parametrize("link", [
    # open world, steps view of another window and stride than the page opens on, constant alpha
    {"cr_n": "30", "cr_seed": "2", "cr_lam": "0.8", "cr_eta": "0.3", "cr_alpha_kind": "constant",
     "cr_alpha_value": "0.2", "cr_window": "[3,5]", "cr_stride": "2", "cr_speed": "4"},
    # the sidebar's maze, the episodes view, n(s)^-d step sizes for alpha, 1/sqrt(k) for beta
    {"env": "two-room-small", "cr_env": "the sidebar's environment", "cr_n_env": "12", "cr_seed": "1",
     "cr_alpha_kind": "n(s)^-d per visit (thesis §6.4.2)", "cr_alpha_d": "0.6", "cr_beta_same": "false",
     "cr_view": "one frame per episode (its end)"},
])
def test_cli_recomputes_the_credit_animation_as_the_page_draws_it(app_py_runs_first, tmp_path, capsys, link):
    figures, view, at = _page_view(link, "credit")
    from appkit import ui

    for key, text in link.items():
        if key.startswith("cr_"):                             # the settings file carries the view
            assert view.settings[key] == ui.decode_value(text), key
    spec = figures["cr_anim"]
    page = _frames_of(spec)                                   # colour levels (one byte a cell), as drawn
    labels = [label.removeprefix("★ ") for label in spec["layout"]["meta"]["player"]["labels"]]
    rows = list(csv.DictReader(io.StringIO(_export_cli(tmp_path, capsys, view, "cr_anim").read_text())))
    mdp = rlcore.load_env("open-world") if "env" not in link else rlcore.load_env(link["env"])
    n_frames, n_panels = page.shape[:2]
    assert len(rows) == n_frames * mdp.n_states and n_frames > 1
    learners = [k for k in rows[0] if k not in ("frame", "episode", "step", "state", "state_name", "label", "true")]
    assert len(learners) == n_panels == 3
    cli = np.array([[float(r[k]) for k in learners] for r in rows]).reshape(n_frames, mdp.n_states, 3)
    cells = np.flatnonzero(mdp.coords[:, 0] >= 0)
    r, c = mdp.coords[cells, 0], mdp.coords[cells, 1]
    drawn = page[:, :, r, c].transpose(0, 2, 1)               # [frame, state, panel]
    # the page draws each value's step of the colour scale on the animation's range (the
    # GIF's steps, rlcore.plots.colour_levels); its colour bar is labelled in the values' units
    true = np.array([float(r["true"]) for r in rows[:mdp.n_states]])   # on the scale too (Credit's fourth map)
    zrange = figure_files.animation_zrange(np.r_[cli.astype(np.float32).ravel(), true])
    np.testing.assert_array_equal(plots.colour_levels(cli[:, cells].astype(np.float32), zrange), drawn)
    assert drawn.max() > 0                                    # a reward was learned: not all zeros
    heatmap = next(t for t in spec["data"] if t["type"] == "heatmap" and "zmin" in t)
    assert (heatmap["zmin"], heatmap["zmax"]) == (0, figure_files.N_LEVELS - 1)
    bar = next(t["colorbar"] for t in spec["data"] if t.get("showscale"))
    np.testing.assert_array_equal(plots.colour_levels([float(x) for x in bar["ticktext"]], zrange), bar["tickvals"])
    assert [rows[f * mdp.n_states]["label"] for f in range(n_frames)] == labels
    true = rlcore.state_values(mdp, "random")
    np.testing.assert_allclose([float(x["true"]) for x in rows[:mdp.n_states]], true)
    # the GIF (rlcore.credit.movie): one frame per animation frame, at the page's speed, each cell (near
    # its corner, clear of the marks) in Viridis's colour of its value on the page's colour range
    from rlcore.credit import movie

    gif = Image.open(_export_cli(tmp_path, capsys, view, "cr_anim", "gif"))
    assert gif.n_frames == n_frames
    assert abs(gif.info["duration"] - 1000 / int(view.settings.get("cr_speed", 8))) < 10   # GIF: whole centiseconds
    h, w = mdp.grid_shape
    px = movie._cell_px(mdp.grid_shape)
    lut = movie.palette()
    for f in (0, n_frames - 1):
        gif.seek(f)
        image = np.asarray(gif.convert("RGB"))
        for p in range(3):
            for s in cells[::5]:
                level = int(plots.colour_levels(cli[f, s, p], zrange, movie.LEVELS))
                y = movie.TOP_PX + mdp.coords[s, 0] * px + max(1, px // 10)
                x = p * (w * px + movie.GAP_PX) + mdp.coords[s, 1] * px + max(1, px // 10)
                assert tuple(image[y, x]) == tuple(lut[level]), (f, p, s)


def test_cli_recomputes_the_control_pages_grpi_run_as_the_page_draws_it(app_py_runs_first, tmp_path, capsys):
    import plotly.io as pio

    from rlcore.plots_control import GRPI_FIGURES

    link = {"env": "two-room-small", "ctl_method": "pvf", "ctl_pvf_dim": "8", "ctl_walks": "40", "ctl_length": "60",
            "ctl_seed": "3", "ctl_on_goal": "stop"}
    figures, view, at = _page_view(link, "control", click="ctl_learn_go")
    assert view.settings["ctl_pvf_dim"] == 8 and "ctl_start" in view.settings
    assert set(GRPI_FIGURES) <= set(figures)
    for key in GRPI_FIGURES:
        out = _export_cli(tmp_path, capsys, view, key)
        page = pio.from_json(json.dumps(figures[key]))
        assert out.read_text() == figure_files.figure_csv(page), key            # the same numbers as the page's
    # the steps bars are the run's exact and sampled figures: the optimal one is the solver's
    bars = pio.from_json(json.dumps(figures["control_steps_bars"])).data[0]
    mdp = rlcore.load_env("two-room-small")
    optimal = rlcore.control.expected_steps(mdp, rlcore.control.optimal_actions(mdp))[~mdp.terminal].mean()
    assert float(bars.y[2]) == pytest.approx(optimal)


def _same_csv(tmp_path, capsys, view, figures, key):
    """The CLI's CSV of ``key`` from the view's settings is the page's figure's, number for number."""
    import plotly.io as pio

    out = _export_cli(tmp_path, capsys, view, key)
    assert out.read_text() == figure_files.figure_csv(pio.from_json(json.dumps(figures[key]))), key
    return list(csv.DictReader(io.StringIO(out.read_text())))


def test_cli_recomputes_the_credit_pages_expected_trace_maps(app_py_runs_first, tmp_path, capsys):
    mdp = rlcore.load_env("two-room-small")
    state = 7                                       # not the page's default (the last non-terminal state)
    assert not mdp.terminal[state]
    figures, view, _ = _page_view({"env": "two-room-small", "cr_env": "the sidebar's environment", "cr_n_env": "6",
                                   "cr_seed": "1", "cr_lam": "0.7", "cr_state": str(state)}, "credit")
    assert view.settings["cr_state"] == state and view.settings["cr_lam"] == 0.7
    for key in ("cr_trace", "cr_trace_exact"):
        _same_csv(tmp_path, capsys, view, figures, key)
        assert mdp.state_names()[state] in figures[key]["layout"]["title"]["text"]   # the settings' state
    # the exact map is eq. 6.6's z(s) for lambda 0.7, not the default 0.9: it differs between the two
    z = [rlcore.credit.exact_expected_trace(mdp, lam)(state) for lam in (0.7, 0.9)]
    assert not np.allclose(*z)
    heat = next(t for t in figures["cr_trace_exact"]["data"] if t["type"] == "heatmap" and "zmin" in t)
    drawn = figure_files._array(heat["z"])[mdp.coords[:, 0], mdp.coords[:, 1]]
    np.testing.assert_allclose(drawn, z[0], rtol=1e-6)


def test_cli_recomputes_the_credit_pages_multichain_figures(app_py_runs_first, tmp_path, capsys):
    from appkit import ui

    link = {"cr_tab": ui.CREDIT_TABS[1], "mc_m": "2", "mc_n": "3", "mc_k": "30", "mc_seeds": "2", "mc_lam": "0.7",
            "mc_alpha_kind": "constant", "mc_alpha_value": "0.3"}
    figures, view, _ = _page_view(link, "credit")
    assert view.settings["mc_k"] == 30 and view.settings["mc_alpha_value"] == 0.3
    for key in plots.MULTICHAIN_FIGURES:
        rows = _same_csv(tmp_path, capsys, view, figures, key)
    # the chains' first states over the settings' 30 episodes: 2 learners x 2 chains
    assert len(rows) == 2 * 2 * 30 and {int(r["x"]) for r in rows} == set(range(1, 31))
    # the values drawn are the learners' after episode 30, the mean over seeds 0 and 1
    hist = rlcore.credit.multichain_history(m=2, n=3, lam=0.7, alpha=rlcore.credit.constant(0.3), n_episodes=30,
                                            seeds=range(2))
    chain = rlcore.multichain_mdp(2, 3)
    nodes = next(t for t in figures["mc_graph_1"]["data"] if t.get("name") == "value")
    drawn = np.asarray(figure_files._array(nodes["customdata"]), float)
    assert drawn.shape == (chain.n_states,)
    np.testing.assert_allclose(drawn, hist["values"][1][-1], rtol=1e-6)


def test_cli_recomputes_the_control_pages_preview_and_fig48_sweep(app_py_runs_first, tmp_path, capsys):
    from appkit import ui

    link = {"env": "two-room-small", "ctl_fig_methods": '["pvf","random"]', "ctl_fig_dims": "[10,5]",
            "ctl_fig_runs": "2", "ctl_fig_walks": "40", "ctl_fig_length": "60", "ctl_fig_seed": "4",
            "ctl_tab": ui.CONTROL_TABS[1]}
    figures, view, at = _page_view(link, "control", click="ctl_fig_run")
    assert view.settings["ctl_fig_dims"] == [10, 5] and view.settings["ctl_fig_seed"] == 4
    at.session_state["ctl_tab"] = ui.CONTROL_TABS[0]          # only the open tab draws its figures
    at.run()
    figures.update({c.key: c.figure for c in charts(at)})
    _same_csv(tmp_path, capsys, view, figures, "control_preview")
    rows = _same_csv(tmp_path, capsys, view, figures, "control_sweep_chart")
    # each point is the mean of the runs with seeds 4 and 5, each the exact average steps of the
    # policy that GRPI learns (as the "Learn a policy" tab's run_grpi reports it)
    mdp = rlcore.load_env("two-room-small")
    optimal = rlcore.control.optimal_actions(mdp)
    for method, label in (("pvf", "Proto-value functions"), ("random", rlcore.REGISTRY["random"].label)):
        for d in (5, 10):
            runs = [rlcore.control.learned.run_grpi(mdp, rlcore.GRPIConfig.of(method, d, {}, num_walks=40,
                                                                             walk_length=60), seed, optimal)
                    for seed in (4, 5)]
            y = next(float(r["y"]) for r in rows if r["name"] == label and int(r["x"]) == d)
            assert y == pytest.approx(np.mean([r.report.exact_avg_steps for r in runs]))


def test_cli_recomputes_the_deep_pages_stored_curves(app_py_runs_first, tmp_path, capsys, monkeypatch):
    import rlcore.deep.config

    # the page then skips its game frames (JAX compiles for ~20 s); the stored curves stay
    monkeypatch.setattr(rlcore.deep.config, "jax_installed", lambda: False)
    figures, view, _ = _page_view({"env": "two-room-small"}, "deep")
    assert view.page == "deep"
    for key in ("deep_curves", "deep_curves_best"):
        _same_csv(tmp_path, capsys, view, figures, key)


def test_cli_recomputes_the_studies_pages_figure(app_py_runs_first, tmp_path, capsys):
    figures, view, _ = _page_view({"study_id": "tab4.1", "study_quick": "true", "study_seed": "2"}, "studies",
                                  click="study_run")
    _same_csv(tmp_path, capsys, view, figures, "study_fig_tab4.1")


# --- Every figure the app exports is recomputed by the CLI or refused with a reason ---------

def _chart_keys(source: str) -> set[str]:
    """The keys (``*`` for a formatted part) of every ``downloads.chart`` / ``downloads.animation_exports``
    call in a page's source; a key that is a parameter of the enclosing function is resolved to the
    literal first arguments of that function's calls in the same page."""
    import ast

    tree = ast.parse(source)
    parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}

    def pattern(node) -> str:
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            return node.value
        if isinstance(node, ast.JoinedStr):
            return "".join(v.value if isinstance(v, ast.Constant) else "*" for v in node.values)
        raise AssertionError(f"line {node.lineno}: a chart key that is neither a string nor an f-string")

    keys = set()
    for call in ast.walk(tree):
        if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Attribute)
                and isinstance(call.func.value, ast.Name) and call.func.value.id == "downloads"
                and call.func.attr in ("chart", "animation_exports")):
            continue
        key = next(k.value for k in call.keywords if k.arg == "key")
        if isinstance(key, ast.Name):
            func = parents[call]
            while not isinstance(func, ast.FunctionDef):
                func = parents[func]
            assert key.id in [a.arg for a in func.args.args], f"line {call.lineno}: key {key.id} unresolved"
            uses = [c.args[0] for c in ast.walk(tree) if isinstance(c, ast.Call) and isinstance(c.func, ast.Name)
                    and c.func.id == func.name]
            assert uses, func.name
            keys |= {pattern(u) for u in uses}
        else:
            keys.add(pattern(key))
    return keys


def test_every_chart_the_pages_export_is_recomputed_or_refused():
    import re

    from rlcore.commands.export import FIGURES, REFUSED, figure_matches

    root = Path(APP).parent
    found = {key for path in sorted([*root.glob("pages/*.py"), *root.glob("appkit/*.py")])
             for key in _chart_keys(path.read_text())}
    table = [k for keys in FIGURES.values() for k in keys] + list(REFUSED)
    assert len(table) == len(set(table))
    assert {"cr_trace", "mc_rmse", "control_mt_returns", "control_sweep_chart", "study_fig_*"} <= found
    for key in found:        # a page's key: the table names it, or its pattern, or a key it can be
        assert key in table or any(figure_matches(key, entry) for entry in table), key
    for entry in table:      # and the table names no chart that no page draws
        assert entry in found or any(re.fullmatch(re.escape(k).replace(r"\*", ".+"), entry) for k in found), entry


def test_a_charts_page_is_the_page_of_its_keys_prefix():
    from appkit import downloads, ui

    # the editor's link also carries the Maze page's keys: they stay the Maze page's
    assert ui.PAGE_PREFIXES["editor"] == ("edit", "maze")
    assert downloads.page_of("maze_random") == "maze" and downloads.page_of("edit_values") == "editor"
    for page, prefixes in ui.PAGE_PREFIXES.items():
        assert downloads.page_of(f"{prefixes[0]}_x") == page, page


def test_cli_and_page_refuse_the_same_sweep_by_the_same_estimate(app_py_runs_first, tmp_path, capsys):
    import re

    from appkit import ui

    link = {"env": "four-room", "ctl_fig_methods": '["struc2vec"]', "ctl_fig_dims": "[5,10,20,30,40]",
            "ctl_fig_runs": "20", "ctl_fig_walks": "300", "ctl_tab": ui.CONTROL_TABS[1]}
    at = AppTest.from_file(APP, default_timeout=240)
    at.query_params.update(link)
    at.run()
    at.switch_page("pages/control.py")
    at.run()
    at.button(key="ctl_fig_run").click()
    at.run()
    page_says = " ".join(e.value for e in at.error)
    path = tmp_path / "sweep.json"
    path.write_text(_doc("control", "four-room", ctl_fig_methods=["struc2vec"], ctl_fig_dims=[5, 10, 20, 30, 40],
                         ctl_fig_runs=20, ctl_fig_walks=300))
    assert main(["export", "--settings", str(path), "--out", str(tmp_path / "x.csv"),
                 "--figure", "control_sweep_chart"]) == 2
    cli_says = capsys.readouterr().err
    seconds = [re.search(r"This sweep would take about (\d+) s", said) for said in (page_says, cli_says)]
    assert all(seconds), (page_says, cli_says)
    assert seconds[0][1] == seconds[1][1]           # one cost model: rlcore.budgets.grpi.grpi_seconds
