"""The Representations view's figures from its settings: the fit maps, the basis functions and the PCA
of one or two representations (the page's ``repr_...`` settings, with its defaults)."""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from . import GALLERY, default_dim, dimension_top, method_key
from .reading import declared, environment, setting


def figure_keys(view) -> tuple[str, ...]:
    """The Representations page's figure keys for these settings (one or two representations)."""
    compare = declared(view.settings, "repr_compare")
    keys = ["repr_chart_true"] if compare else []
    for k in range(2 if compare else 1):
        keys += [f"repr_chart_fit_{k}_{j}" for j in range(2 if compare else 3)]
        keys += [f"repr_chart_gallery_{k}", f"repr_pca_pick_{k}"]
    return tuple(keys)


def feature_spec(mdp, settings: dict, k: int):
    """The K-th representation of the Representations page's settings, with the page's defaults
    (PVF first, node2vec second, d = 10 or the method's largest, seed 0, the registry's
    hyperparameters), checked by the registry as the page's widgets are."""
    from ..representations import REGISTRY, FeatureSpec

    name = declared(settings, f"repr_{k}_method")
    method = REGISTRY[name]
    owner = f"repr_{k}"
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


def figure(view, key: str):
    """The Representations page's figure ``key``, recomputed as the page computes it."""
    from .. import plots
    from ..approximation import least_squares_fit
    from ..maze import cell_kinds, room_labels
    from ..representations import REGISTRY, compute_features
    from ..solvers import state_values

    s = view.settings
    mdp, maze = environment(view)
    kinds = cell_kinds(maze) if maze is not None else None
    target = declared(s, "repr_policy")
    scale = declared(s, "repr_value_scale")
    compare = declared(s, "repr_compare")
    V = state_values(mdp, target)
    if key == "repr_chart_true":
        return plots.state_map(mdp, V, f"true V ({target} policy)", kinds=kinds, height=330, scale=scale)
    k = int(key.rsplit("_", 2)[-2] if key.startswith("repr_chart_fit_") else key.rsplit("_", 1)[-1])
    spec = feature_spec(mdp, s, k)
    phi = compute_features(mdp, spec)
    label = REGISTRY[spec.method].label
    if key.startswith("repr_chart_fit_"):
        maps = plots.fit_maps(mdp, V, least_squares_fit(phi, V).fitted, scale, kinds=kinds, compare=compare)
        return maps[int(key.rsplit("_", 1)[-1])]
    if key.startswith("repr_chart_gallery_"):
        return plots.basis_gallery(mdp, phi, label, kinds=kinds, n_shown=GALLERY)
    from sklearn.decomposition import PCA

    if phi.shape[1] < 2:
        raise InputError(f"PCA of {label} needs at least two dimensions; this view has d = {spec.dim}.")
    by_room = declared(s, "repr_pca_colour")
    if by_room == "room" and maze is None:
        raise InputError("repr_pca_colour = room needs a maze (its rooms); this view's environment is a graph.")
    colour = room_labels(maze) if by_room == "room" else V
    points = PCA(n_components=2).fit_transform(phi)
    return plots.embedding_scatter(np.asarray(points), colour, mdp.state_names(), f"PCA of {label} (d = {spec.dim})",
                                   categorical=by_room == "room", scale=scale, height=400)
