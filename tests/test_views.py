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
