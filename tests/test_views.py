"""The views headless (rlcore.views): each view's pipeline makes every one of its figures from a settings
document on two presets and a drawn maze, and every declared setting round-trips, at a value other
than its default, through a link and through a settings file, checked by its declaration both ways."""

import math

import plotly.graph_objects as go
import pytest

from appkit import ui
from rlcore import InputError, views
from rlcore.commands.export import view_figures
from rlcore.figure_files import ViewSettings, read_settings
from test_links import TWELVE

ENVS = {"two-room-small": dict(env="two-room-small"), "four-room": dict(env="four-room"), "drawn": dict(maze=TWELVE)}
#: Small settings per view so that each run takes well under a second (the defaults otherwise).
SMALL = {"maze": {}, "editor": {"maze_value_scale": "linear"},
         "representations": {"repr_compare": True, "repr_1_method": "sr", "repr_1_sr_dim": 6},
         "credit": {"cr_env": views.CREDIT_ENVS[1], "cr_n_env": 3, "cr_n": 5, "mc_k": 16, "mc_seeds": 1, "mc_m": 2},
         "control": {"ctl_walks": 100, "ctl_length": 100, "ctl_pvf_dim": 8, "ctl_fig_methods": ["pvf"],
                     "ctl_fig_dims": [5], "ctl_fig_runs": 1, "ctl_fig_walks": 100, "ctl_fig_length": 100}}


@pytest.mark.parametrize("env", sorted(ENVS))
@pytest.mark.parametrize("path", sorted(SMALL))
def test_a_views_pipeline_makes_each_of_its_figures(path, env):
    doc = ViewSettings(path, dict(SMALL[path]), **ENVS[env])
    module = views.pipeline(path)
    keys = [k for k in view_figures(doc) if k != "cr_anim"]
    assert keys
    for key in keys:
        fig = module.figure(doc, key)
        assert isinstance(fig, go.Figure) and fig.data, (path, env, key)
    if path == "credit":                             # the animation is frames, not a plotly figure
        frames = module.credit_animation(doc)[1]
        assert len(frames.values) and math.isfinite(float(frames.values.max()))


def changed(decl: views.Setting):
    """A value of ``decl`` other than its default, within its bounds."""
    if decl.widget == "multiselect":
        return [c for c in decl.choices if c not in decl.default][:1] or list(decl.choices[:1])
    if decl.widget == "range":                        # the environment's own default: any valid pair
        return [int(decl.low), int(decl.low) + 1]
    if decl.default is None:
        return decl.kind(decl.low)
    if decl.choices is not None:
        return next(c for c in decl.choices if c != decl.default)
    if decl.kind is bool:
        return not decl.default
    if decl.kind is int:
        return decl.default + 1 if decl.high is None or decl.default < decl.high else decl.default - 1
    return decl.high if decl.default != decl.high else decl.low


@pytest.mark.parametrize("name", sorted(views.SETTINGS))
def test_a_declared_setting_round_trips_through_a_link_and_a_settings_file(name):
    decl = views.SETTINGS[name]
    value = changed(decl)
    assert value != decl.default
    link = ui.read_link({name: ui.encode_value(value)})
    assert not link.problems and link.values[name] == value
    page = next(v.path for v in views.VIEWS.values() if decl in v.settings) or "maze"
    doc = read_settings(ViewSettings(page, {name: value}, env="four-room").to_json())
    assert doc.settings[name] == value
    if decl.widget != "multiselect":
        assert decl.check(doc.settings[name]) == value
    if decl.kind is not bool and decl.choices is None and decl.high is not None:
        too_big = decl.high + (1 if decl.kind is int else 0.5)
        assert ui.read_link({name: ui.encode_value(too_big)}).problems        # the declaration bounds it
        with pytest.raises(InputError):
            decl.check(too_big)


def test_a_settings_file_of_version_1_of_today_opens_in_the_pipeline():
    text = ('{"kind": "rlcore view settings", "version": 1, "page": "maze", "env": "two-room-small", '
            '"settings": {"maze_value_scale": "quantile", "maze_arrows": false}}')
    doc = read_settings(text)
    fig = views.pipeline("maze").figure(doc, "maze_optimal")
    assert fig.data and not any(getattr(t, "mode", None) == "markers+text" for t in fig.data[1:])


def test_representations_curve_plan_builds_nested_bases_once_and_others_per_dimension():
    from rlcore import FeatureSpec, load_env
    from rlcore.views import representations as repr_view

    mdp = load_env("two-room-small")
    dims, specs, nested, others = repr_view.curve_plan(mdp, ["pvf", "sr"], {"sr": FeatureSpec.of("sr", 6, seed=3)})
    assert list(dims) == sorted(set(dims)) and 1 <= dims[0] and len(dims) <= repr_view.CURVE_POINTS
    assert dims[-1] <= views.MAX_APP_DIM // 2                    # SR is not nested: half the app's range
    assert [s.method for s in specs] == ["pvf", "sr"] and specs[1].seed == 3
    assert [(s.method, s.dim) for s in nested] == [("pvf", int(dims[-1]))]
    assert [(s.method, s.dim, s.seed) for s in others] == [("sr", int(d), 3) for d in dims]


def test_representations_budget_admits_methods_in_order_while_they_fit():
    from rlcore import FeatureSpec, budgets, load_env
    from rlcore.views import representations as repr_view

    mdp = load_env("four-room")
    specs = [FeatureSpec.of("node2vec", 10), FeatureSpec.of("pvf", 10), FeatureSpec.of("sr", 10)]
    seconds = dict(budgets.work_seconds(mdp.n_states, [(s.method, s.dim, s.kwargs) for s in specs]).by_method)
    assert repr_view.share_budget(mdp, specs, 1e9) == (pytest.approx(sum(seconds.values())), {})
    budget = seconds["node2vec"] * 0.99                           # node2vec alone is over it; the others fit
    kept, refused = repr_view.share_budget(mdp, specs, budget)
    assert refused == {"node2vec": seconds["node2vec"]}
    assert kept == pytest.approx(seconds["pvf"] + seconds["sr"]) and kept <= budget


def test_representations_view_refuses_one_representation_over_the_budget_and_builds_the_other():
    from rlcore.views import representations as repr_view
    from rlcore.views.reading import build_environment

    env = build_environment("two-room-small")
    settings = {"repr_compare": True, "repr_1_method": "node2vec"}
    data = repr_view.compute(env, settings, budget_seconds=1e-9)
    assert all(isinstance(s, repr_view.Refused) and "over the" in s.message for s in data["shown"])
    data = repr_view.compute(env, settings)                       # no budget: both built, fits exact least squares
    first, second = repr_view.built(data)
    assert (first.spec.method, second.spec.method) == ("pvf", "node2vec")
    import numpy as np

    coef = np.linalg.lstsq(first.phi, data["V"], rcond=None)[0]
    assert np.allclose(first.fit.fitted, first.phi @ coef)


def test_representations_compare_draws_every_value_map_on_one_scale():
    """Beside one true V, both fits' value maps and the true V share their colour scale and range, so a
    colour means one value on all three (centred at 0 as soon as one fit goes below 0)."""
    from rlcore import plots
    from rlcore.views import representations as repr_view
    from rlcore.views.reading import build_environment

    env = build_environment("four-room")
    settings = {"repr_compare": True, "repr_1_method": "sr", "repr_1_sr_dim": 3}
    data = repr_view.compute(env, settings)
    assert any(plots.is_signed(s.fit.fitted) for s in repr_view.built(data))   # SR at d = 3 undershoots below 0
    figs = repr_view.figures(env, settings, data, ["repr_chart_true", "repr_chart_fit_0_0", "repr_chart_fit_1_0"])

    def scale(fig):
        heat = next(t for t in fig.data if t.type == "heatmap" and t.name == "value")
        return heat.colorscale, heat.zmin, heat.zmax

    first = scale(figs["repr_chart_true"])
    assert first[0] == go.Heatmap(colorscale=plots.DIVERGING).colorscale
    assert scale(figs["repr_chart_fit_0_0"])[0] == first[0] == scale(figs["repr_chart_fit_1_0"])[0]
