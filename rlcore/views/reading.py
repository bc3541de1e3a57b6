"""Reading a view's settings (a link's or a settings file's, decoded) the way its page reads its widgets.

Every value is checked: a declared setting by its declaration (:data:`rlcore.views.SETTINGS`), the
others (a method's choice, its dimension, a clicked state) by the rule given here, so that a
settings file gets the same one-line message a link would."""

from __future__ import annotations

from ..environments import PRESETS, load_env
from ..errors import InputError
from . import CREDIT_SCHEDULES, SETTINGS


def _typed(key: str, value, kind):
    """``value`` as ``kind``: a whole number stands for a float, a bool is never a number."""
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or (kind is not bool and isinstance(value, bool)):
        raise InputError(f"{key} must be {kind.__name__}, not {value!r:.40}.")
    return value


def setting(settings: dict, key: str, default, kind, allowed=None):
    """A setting that is not declared (a method's choice, its seed and dimension, a clicked state):
    ``default`` when absent, of ``kind`` and among ``allowed`` when given."""
    value = _typed(key, settings.get(key, default), kind)
    if allowed is not None and value not in allowed:
        raise InputError(f"{key} must be one of {', '.join(map(str, allowed))}, not {value!r:.40}.")
    return value


def declared(settings: dict, key: str, decl=None):
    """The value of the declared setting ``key`` (:data:`rlcore.views.SETTINGS`, or ``decl`` where the
    default depends on the environment: its default when the file leaves it out), checked by its
    declaration, as the link reader checks it."""
    decl = decl or SETTINGS[key]
    value = settings.get(key, decl.default)
    if decl.widget in ("multiselect", "range") or value is None:
        return decl.check(value)
    return decl.check(_typed(key, value, decl.kind))


def build_environment(preset: str | None, maze=None, gamma: float | None = None):
    """``(mdp, maze or None)`` of a preset (by name) or of a parsed maze, at discount ``gamma``
    (None: the environment's own): the one place the app's sidebar and a settings document build
    their environment."""
    from .. import maze as maze_module

    if maze is not None:
        dyn = maze_module.GridDynamics() if gamma is None else maze_module.GridDynamics(gamma=gamma)
        return maze_module.maze_to_mdp(maze, dyn), maze
    if preset not in PRESETS:
        raise InputError(f"Unknown environment {str(preset)[:40]!r}; one of {', '.join(PRESETS)}.")
    spec = PRESETS[preset]
    return load_env(preset, gamma), (spec.maze() if spec.maze is not None else None)


def environment(view):
    """``(mdp, maze or None)`` of the settings' environment and discount (the sidebar's)."""
    from ..maze import parse_maze

    gamma = None
    if not declared(view.settings, "env_own_gamma"):
        gamma = declared(view.settings, "env_gamma")
        if not 0.0 < gamma <= 1.0:
            raise InputError(f"env_gamma must be in (0, 1], not {gamma}.")
    maze = parse_maze(view.maze, "maze") if view.maze is not None else None
    return build_environment(view.env, maze, gamma)


def schedule(settings: dict, prefix: str):
    """A step-size schedule of the Credit page's widgets ``<prefix>_kind``, ``_value``, ``_d``."""
    from ..credit import constant, per_episode, per_visit

    kind = declared(settings, f"{prefix}_kind")
    if kind == CREDIT_SCHEDULES[1]:
        return constant(declared(settings, f"{prefix}_value"))
    if kind == CREDIT_SCHEDULES[2]:
        return per_visit(declared(settings, f"{prefix}_d"))
    return per_episode()
