"""Figures: colour scales, method colours, log axes and markers, checked on the figure objects."""

import base64
import io

import numpy as np
import pytest
from PIL import Image

import rlcore
from rlcore import plots
from rlcore.maze import cell_kinds


def value_heatmap(traces):
    return next(t for t in traces if t.name == "value")


def finite(z):
    z = np.asarray(z, dtype=float).ravel()
    return z[np.isfinite(z)]


@pytest.fixture(scope="module")
def small():
    return rlcore.load_env("two-room-small")


@pytest.fixture(scope="module")
def pvf(small):
    return rlcore.compute_features(small, rlcore.FeatureSpec.of("pvf", small.n_states))


def test_the_constant_pvf_is_one_colour_however_its_round_off_falls(small, pvf):
    # The first PVF is constant in exact arithmetic; add round-off of 1e-16 so the test
    # does not depend on the eigensolver's luck.
    rng = np.random.default_rng(0)
    first = pvf[:, 0] + 1e-16 * rng.standard_normal(small.n_states)
    assert np.ptp(first) > 0
    for scale in ("diverging", "linear", "log", "quantile"):
        heat = value_heatmap(plots.grid_traces(small, first, scale=scale))
        z = finite(heat.z)
        assert np.all(z == z[0]), scale
        assert heat.zmin < heat.zmax, scale
    # ... while a varying feature keeps its variation, and the gallery draws the first panel flat too
    assert np.ptp(finite(value_heatmap(plots.grid_traces(small, pvf[:, 1], scale="diverging")).z)) > 0
    gallery = plots.state_maps(small, [("f1", first), ("f2", pvf[:, 1])], scale="diverging")
    heats = [t for t in gallery.data if t.name == "value"]
    assert np.ptp(finite(heats[0].z)) == 0 and np.ptp(finite(heats[1].z)) > 0


def test_an_all_zero_error_is_drawn_at_the_scale_centre(small):
    heat = value_heatmap(plots.grid_traces(small, np.full(small.n_states, 3e-17), scale="diverging"))
    assert heat.zmin == -heat.zmax and heat.zmax > 0
    assert np.allclose(finite(heat.z), 3e-17)


@pytest.mark.parametrize("kwargs", [dict(scale="diverging"), dict(zmid=0.0), dict(colourscale=plots.DIVERGING)])
def test_diverging_scales_are_symmetric_about_zero(small, kwargs):
    error = np.linspace(-1.0, 3.0, small.n_states)  # lopsided: a stretched min..max would put 0 off-centre
    heat = value_heatmap(plots.grid_traces(small, error, **kwargs))
    assert heat.zmin == -3.0 and heat.zmax == 3.0
    assert heat.colorscale == value_heatmap(plots.grid_traces(small, error, scale="diverging")).colorscale
    graph = rlcore.load_env("tree")
    marker = plots.graph_traces(graph, np.linspace(-1.0, 3.0, graph.n_states), **kwargs)[1].marker
    assert marker.cmin == -3.0 and marker.cmax == 3.0


def test_log_and_quantile_scales_spread_the_random_policys_values():
    mdp = rlcore.load_env("four-room")
    v = rlcore.random_policy_values(mdp)

    def position(scale):  # where each state's colour falls on the scale, 0..1
        m = plots.colour_mapping(v, scale=scale)
        return (np.asarray(m["z"]) - m["zmin"]) / (m["zmax"] - m["zmin"]), m

    linear, _ = position("linear")
    log, m_log = position("log")
    quantile, m_q = position("quantile")
    assert np.median(linear) < 0.01  # nearly every cell at the dark end: the reported bug
    assert np.median(log) > 0.2 and np.median(quantile) == pytest.approx(0.5, abs=0.02)
    order = np.argsort(v, kind="stable")
    assert np.all(np.diff(log[order]) >= 0) and np.all(np.diff(quantile[order]) >= 0)  # order kept
    # the colourbars are labelled in the values' own units
    ticks = np.array([float(t) for t in m_log["ticktext"]])
    c = np.abs(v).max() * 10.0 ** -plots.LOG_DECADES
    assert np.allclose(m_log["tickvals"], np.sign(ticks) * np.log10(1 + np.abs(ticks) / c))
    assert float(m_q["ticktext"][2]) == pytest.approx(np.median(v), rel=1e-2)


def test_a_log_colour_bar_under_a_decade_labels_the_range_s_ends():
    m = plots.colour_mapping(np.array([0.31, 1.2, 2.47]), scale="log")
    assert m["ticktext"] == ["0.31", "1", "2.4"]         # ends to two digits, inside the range
    c = 2.47 * 10.0 ** -plots.LOG_DECADES
    assert np.allclose(m["tickvals"], np.log10(1 + np.array([0.31, 1, 2.4]) / c))
    assert m["zmin"] <= min(m["tickvals"]) and max(m["tickvals"]) <= m["zmax"]
    # a range over decades keeps its powers of ten only
    assert plots.colour_mapping(np.array([0.0, 45.1]), scale="log")["ticktext"] == ["0", "0.1", "10"]


def test_every_registered_method_has_its_own_colour():
    colours = [plots.method_colour(name) for name in rlcore.REGISTRY]
    assert len(set(colours)) == len(colours)
    assert plots.method_colour("pvf") != plots.method_colour("node2vec")
    assert all(name in plots.METHOD_COLOURS for name in rlcore.REGISTRY)


def test_sixteen_lines_get_sixteen_styles():
    series = {f"line {k}": np.arange(5.0) + k for k in range(16)}
    fig = plots.curves(np.arange(5), series, "t", "x", "y")
    styles = {(t.line.color, t.line.dash) for t in fig.data}
    assert len(styles) == 16
    assert {plots.line_style(k)["color"] for k in range(8)} == set(plots.PALETTE)


def test_log_axes_are_labelled_in_plain_powers_of_ten():
    fig = plots.curves([1, 2, 3], {"a": [1e-3, 1e-2, 1e-1]}, "t", "x", "y", log_y=True, log_x=True)
    assert fig.layout.yaxis.type == "log" and fig.layout.yaxis.exponentformat in ("power", "e")
    assert fig.layout.xaxis.exponentformat in ("power", "e")


def test_mse_curve_leaves_the_exact_fit_off_its_line_and_marks_it(small, pvf):
    v = rlcore.random_policy_values(small)
    dims = np.array([2, 5, 10, 20, small.n_states])
    mses = rlcore.mse_by_dimension(pvf, v, dims)
    assert mses[-1] < 1e-20 < mses[-2]  # the exact fit at d = |S|: round-off
    fig = plots.mse_curves(dims, {"PVF": mses}, small.n_states, colours={"PVF": plots.method_colour("pvf")})
    line = next(t for t in fig.data if t.name == "PVF")
    assert np.isnan(line.y[-1]) and np.allclose(line.y[:-1], mses[:-1])
    assert line.line.color == plots.method_colour("pvf")
    exact = [t for t in fig.data if "exact" in t.name]
    assert exact and list(exact[0].x) == [small.n_states]
    low, high = fig.layout.yaxis.range
    assert np.log10(mses[:-1].min()) - 1 < low < np.log10(mses[:-1].min())  # the axis floor is the useful range
    assert any(s.x0 == s.x1 == small.n_states for s in fig.layout.shapes)
    assert fig.layout.yaxis.exponentformat in ("power", "e")


def test_mse_curve_marks_the_current_dimension_of_each_representation(small, pvf):
    v = rlcore.random_policy_values(small)
    dims = np.array([2, 5, 10, 20])
    mses = rlcore.mse_by_dimension(pvf, v, dims)
    now = rlcore.least_squares_fit(pvf[:, :7], v).mse
    fig = plots.mse_curves(dims, {"PVF": mses, "node2vec": mses * 2}, small.n_states,
                           current=[("PVF", 7, now), ("node2vec", 12, 2 * now)],
                           colours={"PVF": "#0072B2", "node2vec": "#D55E00"})
    assert [s.x0 for s in fig.layout.shapes if s.x0 == s.x1] == [7, 12]
    marks = [t for t in fig.data if "current d" in t.name]
    assert [(t.x[0], t.y[0], t.marker.color) for t in marks] == [(7, now, "#0072B2"), (12, 2 * now, "#D55E00")]


def test_policy_arrows_lie_under_the_marks():
    maze = rlcore.parse_maze("#######\n#S..~.#\n#.X.~.#\n#....G#\n#######", "marks")
    mdp, kinds = rlcore.maze_to_mdp(maze, rlcore.GridDynamics()), cell_kinds(maze)
    policy = rlcore.greedy_policy(mdp, rlcore.optimal_values(mdp))
    names = [t.name for t in plots.grid_traces(mdp, rlcore.optimal_values(mdp), kinds=kinds, policy=policy)]
    assert max(names.index("greedy policy"), names.index("policy outline")) < names.index("start")


def test_the_toolbar_has_a_row_above_every_title(small, pvf):
    v = rlcore.random_policy_values(small)
    figures = [plots.state_map(small, v, "fitted V", height=300),
               plots.state_maps(small, [("a", v), ("b", v)], title="gallery", height=400),
               plots.curves([1, 2], {"a": [1, 2]}, "curve", "x", "y"),
               plots.mse_curves([1, 2], {"a": [1.0, 0.5]}, 26, title="mse"),
               plots.embedding_scatter(pvf[:, 1:3], v, small.state_names(), "pca")]
    for fig in figures:
        height = fig.layout.height
        assert fig.layout.title.yref == "container" and fig.layout.title.yanchor == "top"
        assert (1 - fig.layout.title.y) * height >= plots.TOOLBAR_PX - 1e-9
        assert fig.layout.margin.t >= plots.TOOLBAR_PX + plots.TITLE_PX


def test_long_curves_draw_their_errors_as_a_band_that_a_log_axis_can_show():
    x = np.arange(1, 201)
    y, err = 1.0 / x, 2.0 / x  # errors larger than the values: y - err < 0
    fig = plots.curves(x, {"TD": y}, "t", "episode", "RMSE", log_y=True, errors={"TD": err})
    band, line = fig.data
    assert band.fill == "toself" and line.mode == "lines" and line.error_y.array is None
    assert np.all(np.asarray(band.y) > 0)
    assert np.allclose(band.y[:200], y + err)
    short = plots.curves(x[:5], {"TD": y[:5]}, "t", "x", "y", errors={"TD": err[:5]})
    assert len(short.data) == 1 and np.allclose(short.data[0].error_y.array, err[:5])


def test_arrow_polygons_point_along_the_greedy_action_and_clear_the_marks():
    maze = rlcore.parse_maze("#######\n#S..~.#\n#.X.~.#\n#....G#\n#######", "marks")
    mdp, kinds = rlcore.maze_to_mdp(maze, rlcore.GridDynamics()), cell_kinds(maze)
    cells = [s for s in range(mdp.n_states) if mdp.coords[s, 0] >= 0 and not mdp.terminal[s]]
    for a, delta in enumerate(mdp.action_deltas):
        policy = np.zeros((mdp.n_states, len(mdp.action_deltas)))
        policy[:, a] = 1.0
        x, y = plots.arrow_polygons(mdp, policy, kinds)
        polygons = np.stack([x, y], axis=1).reshape(len(cells), 8, 2)
        assert np.isnan(polygons[:, 7]).all() and not np.isnan(polygons[:, :7]).any()
        step = np.array([delta[1], delta[0]], dtype=float)                      # (x, y) of the action
        for poly, s in zip(polygons[:, :7], cells):
            rel = poly - [mdp.coords[s, 1], mdp.coords[s, 0]]
            along, across = rel @ step, rel @ [-step[1], step[0]]
            # The tip is the one vertex furthest along the action, on the axis; the rest is symmetric.
            assert np.argmax(along) == 3 and abs(across[3]) < 1e-12 and along[3] > 0
            np.testing.assert_allclose(np.sort(across), -np.sort(across)[::-1], atol=1e-12)
            if kinds[s] in plots.MARK_STYLE:                                    # clears the mark
                assert along.min() >= plots.MARKED_ARROW_START - 1e-12 > plots.MARK_FRACTION["S"] / 2
        outline = np.stack(plots.arrow_polygons(mdp, policy, kinds, grow=0.06), axis=1).reshape(len(cells), 8, 2)
        assert np.all(np.abs(outline[:, :7] - polygons[:, :7]).max(axis=2) > 0.05)     # wider all round


def test_large_grids_draw_the_arrows_as_one_picture_small_ones_as_two_polygon_paths():
    big = rlcore.load_env("three-room")
    policy = rlcore.greedy_policy(big, rlcore.optimal_values(big))
    fig = plots.state_map(big, np.zeros(big.n_states), policy=policy)
    assert not [t for t in fig.data if "policy" in (t.name or "")]
    (image,) = fig.layout.images
    h, w = big.grid_shape
    assert (image.x, image.y, image.sizex, image.sizey, image.layer) == (-0.5, -0.5, w, h, "above")
    png = Image.open(io.BytesIO(base64.b64decode(image.source.split(",", 1)[1])))
    np.testing.assert_array_equal(np.asarray(png), plots.arrow_raster(big, policy))   # the raster, losslessly
    small = rlcore.load_env("four-room")
    policy = rlcore.greedy_policy(small, rlcore.optimal_values(small))
    fig = plots.state_map(small, np.zeros(small.n_states), policy=policy)
    arrows = [t for t in fig.data if "policy" in t.name]                   # two SVG paths, vector
    cells = int(((small.coords[:, 0] >= 0) & ~small.terminal).sum())
    assert not fig.layout.images and [(t.mode, t.fill, len(t.x)) for t in arrows] == [("none", "toself", 8 * cells)] * 2


def test_the_arrow_picture_points_each_cell_along_its_action_and_clears_the_marks():
    maze = rlcore.parse_maze("#######\n#S..~.#\n#.X.~.#\n#....G#\n#######", "marks")
    mdp, kinds = rlcore.maze_to_mdp(maze, rlcore.GridDynamics()), cell_kinds(maze)
    px = 24
    cells = [s for s in range(mdp.n_states) if mdp.coords[s, 0] >= 0 and not mdp.terminal[s]]
    centre = (np.arange(px) + 0.5) / px - 0.5                                    # pixel centres, in cells
    for a, (dr, dc) in enumerate(mdp.action_deltas):
        policy = np.zeros((mdp.n_states, len(mdp.action_deltas)))
        policy[:, a] = 1.0
        raster = plots.arrow_raster(mdp, policy, kinds, px=px).astype(float)
        h, w = mdp.grid_shape
        blocks = raster.reshape(h, px, w, px, 4).transpose(0, 2, 1, 3, 4)
        for s in range(mdp.n_states):
            r, c = mdp.coords[s]
            if r < 0:
                continue
            block = blocks[r, c]
            if s not in cells:                                                  # the goal: no arrow
                assert block[..., 3].max() == 0
                continue
            white = (block[..., 3] > 200) & (block[..., :3].min(axis=2) > 200)
            dark = (block[..., 3] > 0) & ~white
            ys, xs = np.nonzero(white)
            along = centre[xs] * dc + centre[ys] * dr
            across = -centre[xs] * dr + centre[ys] * dc
            assert white.sum() > 10 and along.max() > 0.2 and abs(across.mean()) < 0.02    # along the action
            assert dark.sum() > 0.3 * white.sum()                               # the outline
            if kinds[s] in plots.MARK_STYLE:                                    # clears the mark
                dist = np.hypot(centre[xs], centre[ys])
                assert dist.min() >= plots.MARK_FRACTION[kinds[s]] / 2

def test_only_grids_small_enough_to_click_get_a_click_layer():
    for name, clickable in (("four-room", True), ("three-room", False)):
        mdp = rlcore.load_env(name)
        names = [t.name for t in plots.grid_traces(mdp, np.zeros(mdp.n_states), clickable=True)]
        assert ("cells" in names) == clickable == plots.clickable_grid(mdp), name
        assert plots.clickable_grid(mdp) == (int((mdp.coords[:, 0] >= 0).sum()) < plots.CLICKABLE_CELLS)


def test_the_animation_sends_colour_levels_under_its_walls():
    from rlcore.figure_files import _array

    mdp = rlcore.load_env("two-room-small")
    rng = np.random.default_rng(0)
    values = rng.normal(size=(4, 3, mdp.n_states))
    zrange = (-1.0, 2.0)
    fig = plots.animated_state_maps(mdp, values, ["a", "b", "c"], ["f0", "f1", "f2", "f3"], zrange=zrange, start=2)
    spec = fig.to_dict()
    cells = np.flatnonzero(mdp.coords[:, 0] >= 0)
    r, c = mdp.coords[cells, 0], mdp.coords[cells, 1]
    names = [t["name"] for t in spec["data"]]
    for f, frame in enumerate(spec["frames"]):
        # a frame's entries carry no type: each updates the trace it targets
        maps = [_array(d["z"]) for d, i in zip(frame["data"], frame["traces"]) if names[i] == "value"]
        assert [m.dtype for m in maps] == [np.uint8] * 3
        for p, z in enumerate(maps):
            np.testing.assert_array_equal(z[r, c], plots.colour_levels(values[f, p, cells], zrange))
    values_at = [i for i, n in enumerate(names) if n == "value"]
    walls_at = [i for i, n in enumerate(names) if n == "walls"]
    # each panel: its values, then its walls over them
    assert len(values_at) == len(walls_at) == 3 and all(w == v + 1 for v, w in zip(values_at, walls_at))
    assert all(spec["data"][i]["hoverongaps"] is False for i in walls_at)    # free cells hover their state
    # signed: the levels' colours centre at 0 (white), -1 the colour of -1 on the diverging scale of [-2, 2]
    from plotly.colors import sample_colorscale

    scale = [list(stop) for stop in fig.data[values_at[0]].colorscale]
    at = lambda v: sample_colorscale(scale, [(v + 1.0) / 3.0])[0]                  # noqa: E731
    assert at(0.0) == sample_colorscale(plots.DIVERGING, [0.5])[0]
    assert at(-1.0) == sample_colorscale(plots.DIVERGING, [0.25])[0]
    assert at(2.0) == sample_colorscale(plots.DIVERGING, [1.0])[0]
    np.testing.assert_array_equal(_array(spec["data"][values_at[0]]["z"])[r, c],
                                  plots.colour_levels(values[2, 0, cells], zrange))   # opens on frame 2
    # levels: 0 at the bottom of the range, the last at its top, clipped outside
    np.testing.assert_array_equal(plots.colour_levels([-1.0, 2.0, 0.5, -5.0, 9.0, np.nan], zrange),
                                  [0, plots.COLOUR_LEVELS - 1, round(0.5 * (plots.COLOUR_LEVELS - 1)), 0,
                                   plots.COLOUR_LEVELS - 1, 0])


def drawn_colour(trace, z: float) -> str:
    """The colour the heatmap ``trace`` paints a cell whose ``z`` is ``z``: its colour scale at
    ``(z - zmin) / (zmax - zmin)``, clipped to the range as plotly.js clips it."""
    from plotly.colors import sample_colorscale

    u = float(np.clip((z - trace.zmin) / (trace.zmax - trace.zmin), 0.0, 1.0))
    return sample_colorscale([list(stop) for stop in trace.colorscale], [u])[0]


@pytest.fixture(scope="module")
def undershooting_fit(small):
    """A two-PVF least-squares fit of the random policy's V on the small two-room: it goes below 0
    (about -0.25) where V is small, the issue's fitted V = -2.523 in miniature."""
    V = rlcore.random_policy_values(small)
    phi = rlcore.compute_features(small, rlcore.FeatureSpec.of("pvf", 2))
    fitted = rlcore.least_squares_fit(phi, V).fitted
    assert V.min() >= 0 and fitted.min() < -0.2
    return V, fitted


@pytest.mark.parametrize("scale", plots.VALUE_SCALES)
def test_a_fitted_map_paints_its_negative_cells_apart_from_zero_on_every_scale(small, undershooting_fit, scale):
    V, fitted = undershooting_fit
    true_map, fitted_map, _ = plots.fit_maps(small, V, fitted, scale)
    heat = value_heatmap(fitted_map.data)
    z = np.asarray(heat.z, dtype=float)
    lowest = np.nanmin(z)                        # the most negative cell, as the scale sees it
    zero = plots.colour_mapping(np.r_[0.0, fitted], scale=scale, reference=V, signed=True)["z"][0]
    assert heat.zmin <= lowest < zero == 0.0
    assert drawn_colour(heat, lowest) != drawn_colour(heat, zero)
    assert heat.zmin == -heat.zmax                                   # centred: 0 is the middle colour
    # the reported bug: a range from the true V's 0 up clipped every negative cell to 0's colour
    assert drawn_colour(heat, zero) == drawn_colour(heat, (heat.zmin + heat.zmax) / 2)
    # the true V shares the fit's scale, so a colour means one value on both maps
    true_heat = value_heatmap(true_map.data)
    assert (true_heat.zmin, true_heat.zmax, true_heat.colorscale) == (heat.zmin, heat.zmax, heat.colorscale)
    assert z.shape == small.grid_shape


@pytest.mark.parametrize("scale", plots.VALUE_SCALES)
def test_a_negative_value_and_its_opposite_get_opposite_sides_of_the_scale(scale):
    values = np.array([-2.523, -0.5, 0.0, 0.01, 1.0, 54.0])
    m = plots.colour_mapping(values, scale=scale)
    z = np.asarray(m["z"])
    assert m["signed"] and m["zmin"] == -m["zmax"]
    assert np.all(np.sign(z) == np.sign(values))                 # below 0's colour, at it, above it
    assert plots.colourscale_of(m) == plots.DIVERGING


@pytest.mark.parametrize("scale", plots.VALUE_SCALES)
def test_a_non_negative_quantity_keeps_the_sequential_scale_from_its_minimum(scale):
    values = rlcore.random_policy_values(rlcore.load_env("two-room-small"))
    m = plots.colour_mapping(values, scale=scale)
    assert not m["signed"] and plots.colourscale_of(m) == plots.COLOURSCALE
    assert m["zmin"] == pytest.approx(float(np.min(m["z"])))
    # round-off below 0 does not make a quantity signed
    assert not plots.colour_mapping(np.r_[values, -1e-15], scale=scale)["signed"]


def test_errors_basis_functions_traces_and_scatters_of_signed_quantities_are_centred(small, pvf):
    signed = np.linspace(-1.0, 3.0, small.n_states)
    for trace in (value_heatmap(plots.grid_traces(small, signed)),                    # scale left unnamed
                  value_heatmap(plots.grid_traces(small, signed, scale="log")),
                  value_heatmap(plots.basis_gallery(small, pvf, "PVF").data)):
        assert trace.zmin == -trace.zmax
        assert trace.colorscale == value_heatmap(plots.grid_traces(small, signed, scale="diverging")).colorscale
    trace_map = plots.expected_trace_maps(small, 3, signed, None, 10)["cr_trace"]
    assert value_heatmap(trace_map.data).zmin == -3.0
    scatter = plots.embedding_scatter(np.zeros((small.n_states, 2)), signed, small.state_names(), "PCA")
    assert scatter.data[0].marker.cmin == -scatter.data[0].marker.cmax


def contrast(a: str, b: str) -> float:
    """WCAG 2 contrast ratio of two ``#rrggbb`` colours."""
    def luminance(colour):
        c = np.array(plots.hex_rgb(colour)) / 255
        c = np.where(c <= 0.03928, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
        return float(c @ [0.2126, 0.7152, 0.0722])
    hi, lo = sorted((luminance(a), luminance(b)), reverse=True)
    return (hi + 0.05) / (lo + 0.05)


def test_every_line_colour_reads_on_the_light_and_the_dark_themes_backgrounds():
    import json
    from pathlib import Path

    theme_file = Path(__file__).parent.parent / "assets" / "streamlit_plotly_theme.json"
    if not theme_file.exists():      # the app's file: a checkout has it, the installed package (.ci/package-check) not
        pytest.skip("the app's Streamlit theme (assets/) is not beside the tests")
    themes = json.loads(theme_file.read_text())
    backgrounds = {base: themes[base]["layout"]["plot_bgcolor"] for base in ("light", "dark")}
    for colour in {*plots.PALETTE, *plots.METHOD_COLOURS.values()}:
        for base, background in backgrounds.items():
            assert contrast(colour, background) >= 2.0, (colour, base)


def test_curves_and_scatters_leave_their_background_to_the_theme(small, pvf):
    """No white plot area in the dark theme: a curve, the MSE curve and the PCA scatter set no
    background of their own (the theme's template gives it: the dark theme's is dark), maps a
    transparent one."""
    figures = [plots.curves([1, 2], {"a": [1.0, 2.0]}, "t", "x", "y"),
               plots.mse_curves([1, 2], {"pvf": [1.0, 0.5]}, small.n_states),
               plots.embedding_scatter(pvf[:, 1:3], pvf[:, 1], small.state_names(), "PCA"),
               plots.embedding_scatter(pvf[:, 1:3], ["a"] * small.n_states, small.state_names(), "PCA",
                                       categorical=True)]
    for fig in figures:
        assert fig.layout.plot_bgcolor is None and fig.layout.paper_bgcolor is None
    assert plots.state_map(small, pvf[:, 1]).layout.plot_bgcolor == plots.MAP_BACKGROUND == "rgba(0,0,0,0)"


def test_the_gif_and_the_animation_colour_a_signed_range_alike():
    from plotly.colors import sample_colorscale, unlabel_rgb

    from rlcore.figure_files import gif_palette

    zrange = (-1.0, 3.0)
    table = gif_palette(zrange)[:plots.COLOUR_LEVELS].astype(int)
    scale = plots.centred_colourscale(*zrange)
    for level in (0, 63, 125, 200, plots.COLOUR_LEVELS - 1):
        drawn = unlabel_rgb(sample_colorscale(scale, [level / (plots.COLOUR_LEVELS - 1)])[0])
        assert np.abs(table[level] - np.array(drawn)).max() <= 1
    zero = plots.colour_levels([0.0], zrange)[0]
    assert np.abs(table[zero] - np.array(plots.hex_rgb("#f7f7f7"))).max() <= 3     # 0 is white
    np.testing.assert_array_equal(gif_palette((0.0, 2.0))[:plots.COLOUR_LEVELS], plots.colour_table())
