"""The Representations view: one or two representations of the environment's states, how well each
fits the exact values (least squares, eq. 4.10), its basis functions (Fig 4.4) and a 2-D PCA of its
features (Fig 5.2), from the page's ``repr_...`` settings (with its defaults).

``compute(env, settings) -> data`` builds the features and the fits (the app keeps ``data`` in its
cache, keyed by :func:`compute_settings`: a colour scale or a tab does not rebuild features);
``figures(env, settings, data, keys)`` draws the figures asked for; ``figure(view, key)`` is the same
for a settings document (``rlcore export``).  :func:`curve_plan` chooses the dimensions and the builds
of the MSE-against-d curves (Fig 4.6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from . import GALLERY, MAX_APP_DIM, default_dim, dimension_top, method_key
from .reading import declared, environment, setting

#: Points of an MSE curve at most.
CURVE_POINTS = 10
_OWNERS = ("repr_0", "repr_1")


@dataclass(frozen=True)
class Shown:
    """The k-th representation built: its spec, features and least-squares fit."""
    k: int
    spec: object
    phi: np.ndarray
    fit: object


@dataclass(frozen=True)
class Refused:
    """The k-th representation could not be built (bad settings, or over the time budget): why."""
    k: int
    message: str


def n_shown(settings: dict) -> int:
    """How many representations the settings show: two when comparing."""
    return 2 if declared(settings, "repr_compare") else 1


def figure_keys(view) -> tuple[str, ...]:
    """The Representations page's figure keys for these settings (one or two representations)."""
    compare = declared(view.settings, "repr_compare")
    keys = ["repr_chart_true"] if compare else []
    for k in range(n_shown(view.settings)):
        keys += [f"repr_chart_fit_{k}_{j}" for j in range(2 if compare else 3)]
        keys += [f"repr_chart_gallery_{k}", f"repr_pca_pick_{k}"]
    return tuple(keys)


def compute_settings(settings: dict) -> dict:
    """The settings :func:`compute` reads: the target policy, compare, and the shown representations'
    own (their method, dimension, seed and hyperparameters)."""
    owners = _OWNERS[:n_shown(settings)]
    return {k: v for k, v in settings.items()
            if k in ("repr_policy", "repr_compare") or any(k.startswith(o + "_") for o in owners)}


def feature_spec(mdp, settings: dict, k: int):
    """The K-th representation of the Representations page's settings, with the page's defaults
    (PVF first, node2vec second, d = 10 or the method's largest, seed 0, the registry's
    hyperparameters), checked by the registry as the page's widgets are."""
    from ..representations import REGISTRY, FeatureSpec

    name = declared(settings, f"repr_{k}_method")
    method = REGISTRY[name]
    owner = _OWNERS[k]
    params = {p.name: settings.get(method_key(owner, name, p.name), p.default) for p in method.params}
    seed = setting(settings, method_key(owner, name, "seed"), 0, int)
    if name == "onehot":
        return FeatureSpec.of(name, mdp.n_states, seed, **params)
    top = dimension_top(mdp, method, FeatureSpec.of(name, method.min_dim, seed, **params).kwargs)
    dim_key = method_key(owner, name, "dim")
    dim = setting(settings, dim_key, default_dim(method, top, 10), int)
    if not method.min_dim <= dim <= top:
        raise InputError(f"{dim_key} must be in {method.min_dim}..{top} here, not {dim}.")
    return FeatureSpec.of(name, dim, seed, **params)


def over_budget(mdp, spec, budget_seconds: float) -> str | None:
    """Why ``spec`` is refused before any work: its estimated seconds (:mod:`rlcore.budgets`) over
    ``budget_seconds``; None when it fits."""
    from .. import budgets
    from ..representations import REGISTRY

    seconds = budgets.feature_seconds(spec.method, mdp.n_states, spec.dim, spec.kwargs)
    if seconds <= budget_seconds:
        return None
    return (f"{REGISTRY[spec.method].label} at d = {spec.dim} with these settings would take about {seconds:,.0f} s "
            f"here, over the {budget_seconds:.0f} s one request may take: lower d or the hyperparameters that "
            "multiply the work (walks, steps, epochs), or compute the features from the command line "
            "(python -m rlcore features --help).")


def compute(env, settings: dict, budget_seconds: float | None = None) -> dict:
    """``{"V": exact values of the target policy, "shown": [Shown | Refused per representation]}``.
    A representation whose settings are refused, or whose estimated work is over ``budget_seconds``
    (the app's budget of one request; None: no limit), is a :class:`Refused`, the other still built."""
    from ..approximation import least_squares_fit
    from ..representations import compute_features
    from ..solvers import state_values

    mdp = env[0]
    V = state_values(mdp, declared(settings, "repr_policy"))
    shown = []
    for k in range(n_shown(settings)):
        try:
            spec = feature_spec(mdp, settings, k)
            refusal = None if budget_seconds is None else over_budget(mdp, spec, budget_seconds)
            if refusal is not None:
                shown.append(Refused(k, refusal))
                continue
            phi = compute_features(mdp, spec)
            shown.append(Shown(k, spec, phi, least_squares_fit(phi, V)))
        except InputError as err:
            shown.append(Refused(k, str(err)))
    return {"V": V, "shown": shown}


def built(data: dict) -> list[Shown]:
    return [s for s in data["shown"] if isinstance(s, Shown)]


def pca_points(phi: np.ndarray) -> np.ndarray:
    """The features' first two principal components (Fig 5.2)."""
    from sklearn.decomposition import PCA

    return np.asarray(PCA(n_components=2).fit_transform(phi))


def figures(env, settings: dict, data: dict, keys=None, highlight=()) -> dict:
    """The figures ``keys`` (all of :func:`figure_keys` and ``repr_chart_pca_map`` by default) of the
    representations built; ``highlight``: the states picked on a PCA plot, marked on its map."""
    from .. import plots
    from ..maze import cell_kinds, room_labels
    from ..representations import REGISTRY

    mdp, maze = env
    kinds = cell_kinds(maze) if maze is not None else None
    scale = declared(settings, "repr_value_scale")
    compare = declared(settings, "repr_compare")
    target = declared(settings, "repr_policy")
    V = data["V"]
    # Beside one true V (compare), every value map is on one scale: centred at 0 when any has a sign.
    signed = (plots.is_signed(V) or any(plots.is_signed(s.fit.fitted) for s in built(data))) if compare else None
    wanted = None if keys is None else set(keys)
    out = {}

    def want(key):
        return wanted is None or key in wanted

    if compare and want("repr_chart_true"):
        out["repr_chart_true"] = plots.state_map(mdp, V, f"true V ({target} policy)", kinds=kinds, height=330,
                                                 scale=scale, signed=signed)
    by_room = declared(settings, "repr_pca_colour")
    for s in built(data):
        label = REGISTRY[s.spec.method].label
        fit_keys = [f"repr_chart_fit_{s.k}_{j}" for j in range(2 if compare else 3)]
        if any(want(key) for key in fit_keys):
            maps = plots.fit_maps(mdp, V, s.fit.fitted, scale, kinds=kinds, compare=compare, signed=signed)
            out.update({key: fig for key, fig in zip(fit_keys, maps) if want(key)})
        if want(f"repr_chart_gallery_{s.k}"):
            out[f"repr_chart_gallery_{s.k}"] = plots.basis_gallery(mdp, s.phi, label, kinds=kinds, n_shown=GALLERY)
        if want(f"repr_pca_pick_{s.k}"):
            if s.phi.shape[1] < 2:
                raise InputError(f"PCA of {label} needs at least two dimensions; this view has d = {s.spec.dim}.")
            if by_room == "room" and maze is None:
                raise InputError("repr_pca_colour = room needs a maze (its rooms); this view's environment is a graph.")
            colour = room_labels(maze) if by_room == "room" else V
            out[f"repr_pca_pick_{s.k}"] = plots.embedding_scatter(
                pca_points(s.phi), colour, mdp.state_names(), f"PCA of {label} (d = {s.spec.dim})",
                categorical=by_room == "room", highlight=list(highlight), scale=scale, height=400)
    if want("repr_chart_pca_map") and keys is not None:
        out["repr_chart_pca_map"] = plots.state_map(mdp, V, "selected states", kinds=kinds, highlight=list(highlight),
                                                    scale=scale, height=330 if compare else 400)
    return out


def figure(view, key: str):
    """The Representations page's figure ``key``, recomputed as the page computes it (no time budget:
    the command line decides its own)."""
    env = environment(view)
    data = compute(env, view.settings)
    refused = [s.message for s in data["shown"] if isinstance(s, Refused)]
    if refused and key != "repr_chart_true":
        raise InputError(refused[0])
    return figures(env, view.settings, data, keys=[key])[key]


def curve_plan(mdp, methods: list[str], bases: dict) -> tuple[np.ndarray, list, list, list]:
    """The MSE curves' plan (Fig 4.6) for ``methods`` (registry names, in the plot's order), each at
    the settings ``bases[name]`` (a FeatureSpec) or its defaults: ``(dims, specs, nested builds,
    other builds)``.  A nested basis (PVFs, NetMF) is one build at the largest dimension, whose
    columns give every d; the others are one build per dimension.  Nested bases on graphs within
    PVFs' dense limit reach :data:`MAX_APP_DIM` (one decomposition gives every d at once), the
    others half of it; at most :data:`CURVE_POINTS` dimensions on the methods' common step."""
    from ..representations import REGISTRY, FeatureSpec
    from ..representations.pvf import DENSE_LIMIT

    cheap = all(REGISTRY[m].nested for m in methods) and mdp.n_states <= DENSE_LIMIT
    cap = MAX_APP_DIM if cheap else MAX_APP_DIM // 2
    top = min([REGISTRY[m].max_dim(mdp, REGISTRY[m].defaults()) for m in methods] + [cap])
    step = max(REGISTRY[m].dim_step for m in methods) if methods else 1
    dims = np.unique(np.linspace(step, top, min(CURVE_POINTS, top)) // step * step).astype(int)
    specs = [bases.get(name, FeatureSpec.of(name, REGISTRY[name].min_dim)) for name in methods]
    nested = [FeatureSpec(b.method, int(dims[-1]), b.seed, b.params) for b in specs if REGISTRY[b.method].nested]
    others = [FeatureSpec(b.method, int(d), b.seed, b.params) for b in specs if not REGISTRY[b.method].nested
              for d in dims]
    return dims, specs, nested, others


def share_budget(mdp, specs: list, budget_seconds: float) -> tuple[float, dict[str, float]]:
    """Methods join a curve in the plot's order while the estimated work of their builds ``specs``
    (:func:`rlcore.budgets.work_seconds`) fits ``budget_seconds``: ``(seconds of those kept,
    {refused method: its seconds})``."""
    from .. import budgets

    work = budgets.work_seconds(mdp.n_states, [(s.method, s.dim, s.kwargs) for s in specs])
    kept, refused = 0.0, {}
    for name, seconds in work.by_method:
        if kept + seconds > budget_seconds:
            refused[name] = seconds
        else:
            kept += seconds
    return kept, refused
