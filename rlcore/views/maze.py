"""The Maze & values view: the exact values of the random and the optimal policy (eq. 2.13-2.14,
policy iteration), each map with its greedy policy (§2.4), from the view's settings; with
``maze_live`` on, ``V_k`` after ``maze_sweeps`` sweeps of policy evaluation or value iteration
(:mod:`rlcore.bellman`), the values written in the cells.

``compute(env, settings) -> data`` solves the environment (the app keeps ``data`` in its cache);
``figures(env, settings, data) -> {key: figure}`` draws the page's two maps; ``figure(view, key)``
is the same for a settings document (``rlcore export``).
"""

from __future__ import annotations

from ..bellman import OPERATORS
from .reading import declared, environment

POLICIES = ("random", "optimal")
#: The exact map each live operator converges to: policy evaluation of the random policy, value iteration to V*.
LIMITS = dict(zip(OPERATORS, POLICIES))
#: Sweeps past the shown one that the live map carries for the browser to step through.
FRAMES_AHEAD = 30
#: A sweep that changes no value by more than this ends the frames: the values have settled.
STILL = 1e-6
#: Actions whose values differ by at most this tie: a cell where all do gets no arrow.
TIE = 1e-9
#: Milliseconds a sweep while the live map plays in the browser.
PLAY_MS = 500


def compute(env, settings: dict) -> dict:
    """``{policy: (values, greedy or None)}``: the exact values of both policies and, with the
    view's arrows on, the greedy policy of each (:func:`rlcore.greedy_policy`); with ``maze_live``
    on, ``"live"``: :func:`live_sweeps` of the chosen operator."""
    from ..solvers import greedy_policy, state_values

    mdp = env[0]
    arrows = declared(settings, "maze_arrows")
    data = {}
    for policy in POLICIES:
        v = state_values(mdp, policy)
        data[policy] = (v, greedy_policy(mdp, v) if arrows else None)
    if declared(settings, "maze_live"):
        operator = declared(settings, "maze_operator")
        limit = data[LIMITS[operator]][0]
        data["live"] = live_sweeps(mdp, operator, declared(settings, "maze_sweeps"), limit)
    return data


def live_sweeps(mdp, operator: str, k: int, fixed_point) -> dict:
    """``V_k`` (k sweeps of ``operator`` from 0, :func:`rlcore.bellman.sweeps`; policy evaluation
    evaluates the random policy, the left map's), its greedy policy (no action where all tie), the
    change the last sweep made
    and the distance to the operator's fixed point (the exact map beside it); ``frames``:
    ``(j, V_j, greedy)`` for ``j = k, k + 1, ...``, up to :data:`FRAMES_AHEAD` sweeps ahead or until
    a sweep changes no value by more than :data:`STILL` (the browser steps through them)."""
    import numpy as np

    from ..bellman import MAX_SWEEPS, BellmanArrays, expectation_sweep, greedy_actions, optimality_sweep, sweeps

    arrays = BellmanArrays.of(mdp)
    pi = mdp.uniform_policy() if operator == OPERATORS[0] else None
    before = sweeps(arrays, operator, max(k - 1, 0), pi)
    values = sweeps(arrays, operator, 1, pi, V0=before) if k > 0 else before
    def arrows(v):
        """The greedy policy of ``v``; a zero row where every action ties (no value has reached the cell)."""
        q = arrays.action_values(v)
        return np.where((q.max(axis=1) - q.min(axis=1) > TIE)[:, None], greedy_actions(arrays, v), 0.0)

    frames = [(k, values, arrows(values))]
    v = values
    for j in range(k + 1, min(k + FRAMES_AHEAD, MAX_SWEEPS) + 1):
        new = expectation_sweep(arrays, pi, v) if pi is not None else optimality_sweep(arrays, v)
        frames.append((j, new, arrows(new)))
        still, v = np.max(np.abs(new - v)) < STILL, new
        if still:
            break
    return dict(values=values, greedy=frames[0][2], operator=operator, k=k, frames=frames,
                last_change=float(np.max(np.abs(values - before))), fixed_point=fixed_point,
                distance=float(np.max(np.abs(values - fixed_point))))


def figures(env, settings: dict, data: dict) -> dict:
    """The two value maps on the view's colour scale (:func:`rlcore.plots.value_map`)."""
    from .. import plots
    from ..maze import cell_kinds

    mdp, maze = env
    scale = declared(settings, "maze_value_scale")
    kinds = cell_kinds(maze) if maze is not None else None
    out = {f"maze_{policy}": plots.value_map(mdp, data[policy][0], policy, scale, kinds=kinds,
                                             greedy=data[policy][1]) for policy in POLICIES if policy in data}
    if "live" in data:
        from ..plots_live import live_value_map

        live = data["live"]
        name = "V of the random policy" if LIMITS[live["operator"]] == "random" else "V*"
        out["maze_live_map"] = live_value_map(
            mdp, live["frames"], lambda k: f"{live['operator']}: V after {k} sweeps (towards {name})",
            fixed_point=live["fixed_point"], kinds=kinds, duration_ms=PLAY_MS)
    return out


def figure_keys(view) -> tuple:
    """The view's figures: the two exact maps, and the live map when ``maze_live`` is on."""
    return tuple(f"maze_{p}" for p in POLICIES) + (("maze_live_map",) if declared(view.settings, "maze_live") else ())


def figure(view, key: str):
    env = environment(view)
    return figures(env, view.settings, compute(env, view.settings))[key]
