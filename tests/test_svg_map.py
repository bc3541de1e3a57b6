"""The landing page's SVG map: the same colours, walls, marks and ticks as the plotly maps."""

import base64
import io
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from PIL import Image

import rlcore
from rlcore import plots, svg_map
from rlcore.maze import cell_kinds

SVG = "{http://www.w3.org/2000/svg}"


def cell_pixels(svg: str) -> tuple[np.ndarray, np.ndarray]:
    """The embedded one-pixel-per-cell picture as RGB ``(h, w, 3)``, and the SVG's root."""
    root = ET.fromstring(svg)
    (image,) = root.iter(SVG + "image")
    head, data = image.get("href").split(",", 1)
    assert head == "data:image/png;base64"
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(data))).convert("RGB")), root


def expected_rgb(values, scale: str) -> np.ndarray:
    """Each value's colour worked out from the plotly maps' mapping and plotly's own Viridis stops."""
    from plotly.colors import sequential

    mapping = plots.colour_mapping(values, scale=scale)
    u = np.clip((mapping["z"] - mapping["zmin"]) / (mapping["zmax"] - mapping["zmin"]), 0, 1)
    u = np.round(u * (plots.COLOUR_LEVELS - 1)) / (plots.COLOUR_LEVELS - 1)
    stops = np.array([[int(c[i:i + 2], 16) for i in (1, 3, 5)] for c in sequential.Viridis], float)
    at = np.linspace(0, 1, len(stops))
    return np.stack([np.interp(u, at, stops[:, k]) for k in range(3)], axis=-1).round()


@pytest.mark.parametrize("preset, scale", [("four-room", "log"), ("two-room-small", "linear"), ("three-room", "log")])
def test_cells_have_the_plotly_maps_colours_and_walls_are_wall_grey(preset, scale):
    mdp = rlcore.load_env(preset)
    v = rlcore.random_policy_values(mdp)
    pixels, _ = cell_pixels(svg_map.state_map_svg(mdp, v, "t", scale=scale))
    assert pixels.shape[:2] == mdp.grid_shape
    cells = np.flatnonzero(mdp.coords[:, 0] >= 0)
    rows, cols = mdp.coords[cells].T
    np.testing.assert_array_equal(pixels[rows, cols], expected_rgb(v[cells], scale))
    wall = np.ones(mdp.grid_shape, bool)
    wall[rows, cols] = False
    assert wall.any()
    assert (pixels[wall] == [0x3B, 0x3B, 0x3B]).all()


def test_a_constant_map_is_one_colour():
    mdp = rlcore.load_env("two-room-small")
    pixels, _ = cell_pixels(svg_map.state_map_svg(mdp, np.full(mdp.n_states, 3.0) + 1e-15 * np.arange(mdp.n_states)))
    cells = mdp.coords[mdp.coords[:, 0] >= 0]
    assert len(np.unique(pixels[cells[:, 0], cells[:, 1]], axis=0)) == 1


def test_marks_sit_on_their_cells_and_the_colour_bar_has_the_log_ticks():
    maze = rlcore.PRESETS["four-room"].maze()
    mdp = rlcore.load_env("four-room")
    kinds = cell_kinds(maze)
    v = rlcore.random_policy_values(mdp)
    svg = svg_map.state_map_svg(mdp, v, "four-room", kinds=kinds, scale="log")
    _, root = cell_pixels(svg)
    (image,) = root.iter(SVG + "image")
    cell = float(image.get("width")) / mdp.grid_shape[1]
    top = float(image.get("y"))
    stars = [p for p in root.iter(SVG + "polygon")]
    (goal,) = np.flatnonzero(kinds == "G")
    assert len(stars) == 1
    xy = np.array([[float(c) for c in p.split(",")] for p in stars[0].get("points").split()])
    r, c = mdp.coords[goal]
    np.testing.assert_allclose(xy.mean(axis=0), [(c + 0.5) * cell, top + (r + 0.5) * cell], atol=0.6)
    labels = [t.text for t in root.iter(SVG + "text")]
    assert labels[0] == "four-room"
    assert labels[1:] == plots.colour_mapping(v, scale="log")["ticktext"]
    # ticks in order along the bar, the first at its left end (the value 0)
    (bar,) = [e for e in root.iter(SVG + "rect") if e.get("fill") == "url(#bar)"]
    ticks = [float(line.get("x1")) for line in root.iter(SVG + "line")]
    assert ticks == sorted(ticks) and ticks[0] == pytest.approx(float(bar.get("x")), abs=0.1)


def test_a_title_longer_than_the_map_widens_the_picture_not_cut():
    mdp = rlcore.load_env("two-room-small")
    title = "a title much longer than a seven by eight maze is wide"
    root = ET.fromstring(svg_map.state_map_svg(mdp, np.arange(mdp.n_states, dtype=float), title))
    assert float(root.get("width")) >= svg_map.TITLE_CHAR_PX * len(title)


def test_a_graph_environment_is_drawn_as_coloured_nodes():
    mdp = rlcore.load_env("multichain")
    v = rlcore.random_policy_values(mdp)
    root = ET.fromstring(svg_map.state_map_svg(mdp, v, "multichain", scale="log"))
    nodes = list(root.iter(SVG + "circle"))
    assert len(nodes) == mdp.n_states
    fills = np.array([[int(n.get("fill")[i:i + 2], 16) for i in (1, 3, 5)] for n in nodes])
    np.testing.assert_array_equal(fills, expected_rgb(v, "log"))
    # inside the picture, above the colour bar
    cx = np.array([float(n.get("cx")) for n in nodes])
    cy = np.array([float(n.get("cy")) for n in nodes])
    assert cx.min() >= 0 and cx.max() <= float(root.get("width"))
    assert cy.min() >= 0 and cy.max() <= float(root.get("height")) - svg_map.BAR_PX


@pytest.mark.parametrize("scale", plots.VALUE_SCALES)
def test_a_signed_map_paints_negative_cells_blue_and_zero_white_as_the_plotly_maps(scale):
    from plotly.colors import sample_colorscale

    mdp = rlcore.load_env("two-room-small")
    v = rlcore.random_policy_values(mdp)
    v = v - 0.4 * v.max()                               # cells well below 0
    v[np.argmin(np.abs(v))] = 0.0
    pixels, _ = cell_pixels(svg_map.state_map_svg(mdp, v, "t", scale=scale))
    cells = np.flatnonzero(mdp.coords[:, 0] >= 0)
    rows, cols = mdp.coords[cells].T
    colours = pixels[rows, cols].astype(int)
    zero, lowest = colours[np.flatnonzero(v[cells] == 0.0)[0]], colours[np.argmin(v[cells])]
    white = np.array(plots.hex_rgb("#f7f7f7"))
    assert np.abs(zero - white).max() <= 2                         # 0: the diverging scale's middle
    assert lowest[2] > lowest[0] + 40                              # the most negative cell: blue
    mapping = plots.colour_mapping(v, scale=scale)
    u = np.clip((mapping["z"][cells] - mapping["zmin"]) / (mapping["zmax"] - mapping["zmin"]), 0, 1)
    u = np.round(u * (plots.COLOUR_LEVELS - 1)) / (plots.COLOUR_LEVELS - 1)
    expected = np.array([[float(c) for c in s[4:-1].split(",")] for s in
                         sample_colorscale(plots.DIVERGING, u.tolist(), colortype="rgb")])
    assert np.abs(colours - expected).max() <= 1
