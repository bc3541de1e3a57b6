"""Exports for slides: a figure's title names the quantity, the method, d and the maze; its type is
readable at 1600 x 900 (ticks >= 20 px); an SVG's map is one rectangle per cell, not a picture; the
share link's QR code reads back as the link."""

import io
import json
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from PIL import Image

import rlcore
from rlcore import figure_files, plots
from rlcore.commands.export import view_caption
from rlcore.maze import cell_kinds, parse_maze
from golden_views import TWELVE

needs_chromium = pytest.mark.skipif(figure_files.chromium_path() is None, reason="no Chromium installed")
SVG = "{http://www.w3.org/2000/svg}"
CAPTION = "Settings: drawn maze 12×12 · Representation node2vec, d = 10 · Value colour scale log"


@pytest.fixture(scope="module")
def drawn():
    """The issue's drawn 12 x 12 two-room, its random V and a fit that goes below 0 there."""
    maze = parse_maze(TWELVE, "drawn")
    mdp = rlcore.maze_to_mdp(maze)
    V = rlcore.random_policy_values(mdp)
    phi = rlcore.compute_features(mdp, rlcore.FeatureSpec.of("pvf", 3))
    fitted = rlcore.least_squares_fit(phi, V).fitted
    assert fitted.min() < 0
    return mdp, cell_kinds(maze), V, fitted


def settings(page: str, **values) -> figure_files.ViewSettings:
    doc = {"kind": "rlcore view settings", "version": 1, "page": page, "settings": values}
    doc |= {"maze": TWELVE.split("\n")}
    return figure_files.read_settings(json.dumps(doc))


def test_a_slides_type_is_20_px_and_its_title_carries_the_caption(drawn):
    mdp, kinds, V, fitted = drawn
    fig = plots.fit_maps(mdp, V, fitted, "log", kinds=kinds)[1]
    slide = figure_files.slide_figure(fig, caption=CAPTION)
    layout = slide["layout"]
    assert layout["title"]["text"] == "<b>fitted V</b>" and layout["title"]["font"]["size"] >= 28
    assert layout["title"]["subtitle"]["text"] == CAPTION and layout["title"]["subtitle"]["font"]["size"] >= 20
    bars = [t["colorbar"] for t in slide["data"] if t.get("showscale", True) and "colorbar" in t]
    assert bars and all(b["tickfont"]["size"] >= 20 for b in bars)
    assert layout["font"]["size"] >= 20 and layout["template"]["layout"]["paper_bgcolor"] == "white"
    curve = figure_files.slide_figure(plots.curves([1, 2], {"a": [1.0, 2.0]}, "MSE", "d", "MSE"), caption=CAPTION)
    for axis in ("xaxis", "yaxis"):
        assert curve["layout"][axis]["tickfont"]["size"] >= 20 and curve["layout"][axis]["title"]["font"]["size"] >= 20
    # the top margin holds the title and every line of a long caption
    long = " · ".join(f"setting {k} value {k}" for k in range(30))
    lines = figure_files.wrap_caption(long)
    assert len(lines) > 2 and all(len(line) <= figure_files.CAPTION_LINE for line in lines)
    assert " ".join(lines).replace("· ", "") == long.replace("· ", "")
    tall = figure_files.slide_figure(fig, caption=long)["layout"]["margin"]["t"]
    assert tall >= figure_files.SLIDE_TITLE_PX + figure_files.SLIDE_CAPTION_PX * len(lines)


def test_a_slides_map_has_its_colour_bar_no_wider_than_the_map(drawn):
    mdp, kinds, V, fitted = drawn
    fig = plots.fit_maps(mdp, V, fitted, "log", kinds=kinds)[1]
    app_bar = next(t.colorbar for t in fig.data if t.name == "value")
    margin = fig.layout.margin
    plot_h = fig.layout.height - margin.t - margin.b
    assert app_bar.lenmode == "pixels" and app_bar.len <= plot_h * 12 / 12       # the map is plot_h square
    slide = figure_files.slide_figure(fig, caption=CAPTION)
    m = slide["layout"]["margin"]
    bar = next(t["colorbar"] for t in slide["data"] if t.get("name") == "value")
    assert bar["len"] == pytest.approx(plots.BAR_SHARE * (900 - m["t"] - m["b"]))


def test_the_cli_caption_names_the_maze_the_method_and_d():
    assert view_caption(settings("representations", repr_0_method="node2vec", repr_0_node2vec_dim=10)) == \
        "Settings: drawn maze 12×12 · Representation node2vec, d = 10"
    compared = view_caption(settings("representations", repr_compare=True, repr_value_scale="linear"))
    assert compared == ("Settings: drawn maze 12×12 · Representation Proto-value functions, d = 10 · "
                        "Representation node2vec, d = 10 · Value colour scale linear · Compare two methods True")
    assert view_caption(settings("control", ctl_seed=3)).startswith(
        "Settings: drawn maze 12×12 · Representation Proto-value functions, d = 30 · ")
    assert view_caption(settings("maze")) == "Settings: drawn maze 12×12"


def svg_root(data: bytes):
    return ET.fromstring(data.decode("utf-8"))


@needs_chromium
def test_an_svg_map_is_one_rectangle_per_cell_in_the_cells_colour(drawn):
    from plotly.colors import sample_colorscale

    mdp, kinds, V, fitted = drawn
    fig = plots.fit_maps(mdp, V, fitted, "linear", kinds=kinds)[1]
    svg = figure_files.figure_image(fig, "svg", caption=CAPTION)
    root = svg_root(svg)
    assert not list(root.iter(SVG + "image"))                          # no picture anywhere
    cells = [p for group in root.iter(SVG + "g") if group.get("class") == "shape-group" for p in group.iter(SVG + "path")]
    assert len(cells) == 12 * 12                                       # a rectangle a cell, walls too
    fills = [re.search(r"fill: ?([^;]+)", p.get("style")).group(1).replace(" ", "") for p in cells]
    wall = "rgb(%d,%d,%d)" % plots.hex_rgb(plots.WALL_COLOUR)
    assert fills.count(wall) == 12 * 12 - mdp.n_states + int(np.sum(mdp.coords[:, 0] < 0))
    value = next(t for t in fig.data if t.name == "value")
    lowest = float(fitted.min())
    u = (lowest - value.zmin) / (value.zmax - value.zmin)
    blue = sample_colorscale(plots.DIVERGING, [u])[0].replace(" ", "")
    zero = sample_colorscale(plots.DIVERGING, [0.5])[0].replace(" ", "")
    assert blue in fills and blue != zero                               # the undershoot is drawn blue
    sizes = [float(re.search(r"font-size: ?([\d.]+)px", t.get("style")).group(1))
             for t in root.iter(SVG + "text") if "font-size" in (t.get("style") or "")]
    assert sizes and min(sizes) >= 20
    text = " ".join("".join(t.itertext()) for t in root.iter(SVG + "text"))
    assert "fitted V" in text and "node2vec, d = 10" in text and "drawn maze 12×12" in text


@needs_chromium
def test_the_cli_writes_a_slide_whose_title_names_method_d_and_maze(tmp_path, capsys):
    from rlcore.cli import main

    doc = {"kind": "rlcore view settings", "version": 1, "page": "representations", "env": "two-room-small",
           "settings": {"repr_0_method": "pvf", "repr_0_pvf_dim": 6}}
    (tmp_path / "view.json").write_text(json.dumps(doc))
    out = tmp_path / "fit.svg"
    assert main(["export", "--settings", str(tmp_path / "view.json"), "--out", str(out),
                 "--figure", "repr_chart_fit_0_1"]) == 0
    root = svg_root(out.read_bytes())
    text = " ".join("".join(t.itertext()) for t in root.iter(SVG + "text"))
    assert "fitted V" in text and "two-room-small" in text and "Proto-value functions, d = 6" in text
    assert not list(root.iter(SVG + "image"))
    png = tmp_path / "fit.png"
    assert main(["export", "--settings", str(tmp_path / "view.json"), "--out", str(png),
                 "--figure", "repr_chart_fit_0_1"]) == 0
    assert Image.open(png).size == (1600, 900)


def test_the_qr_code_reads_back_as_the_share_link():
    zxingcpp = pytest.importorskip("zxingcpp")
    link = ("http://lecture.example.org:8501/representations?env=two-room&repr_0_method=node2vec"
            "&repr_0_node2vec_dim=10&repr_value_scale=log")
    image = Image.open(io.BytesIO(figure_files.qr_code(link, "png"))).convert("L")
    assert image.size[0] == image.size[1] >= 300
    (found,) = zxingcpp.read_barcodes(image)
    assert found.format == zxingcpp.BarcodeFormat.QRCode and found.text == link
    root = svg_root(figure_files.qr_code(link, "svg"))
    assert root.tag == SVG + "svg"
    with pytest.raises(rlcore.InputError):
        figure_files.qr_code("x" * (figure_files.MAX_QR_CHARS + 1))
    with pytest.raises(rlcore.InputError):
        figure_files.qr_code(link, "gif")


def test_the_apps_export_menu_offers_the_links_qr_code_and_a_caption_naming_method_and_d(app_py_runs_first):
    from pathlib import Path

    from streamlit.testing.v1 import AppTest

    from appkit import widgets

    at = AppTest.from_file(str(Path(__file__).resolve().parent.parent / "app.py"), default_timeout=120)
    at.run()
    at.switch_page("pages/representations.py")
    at.run()
    assert not at.exception
    # A closed menu is empty (its buttons would be a dozen elements a chart for every run to send);
    # opening it reruns the page and fills it.
    assert not at.get("download_button") and not at.get("file_uploader")
    at.session_state["_export_repr_chart_fit_0_1"] = True
    at.run()
    assert not at.exception
    qr = [e for e in at.get("download_button") if e.proto.id.endswith("_export_qr_repr_chart_fit_0_1")]
    assert len(qr) == 1 and qr[0].proto.label.startswith("QR code")
    assert len(at.get("file_uploader")) == 1            # the open menu's upload, the only one drawn
    shown = dict(at.session_state[widgets.SHOWN])           # what the settings line (the slide's caption) lists
    assert shown["Representation"] == "Proto-value functions" and "10" in shown.values(), shown
