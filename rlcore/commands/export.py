"""``export``: recompute a view of the app from its settings file and write a figure.

A lecturer downloads a view's settings in the app (the export menu under a figure,
"Settings (JSON)"), then makes the slide without the app::

    python -m rlcore export --settings view.json --out values.png            # 1600 x 900
    python -m rlcore export --settings view.json --out values.svg --figure maze_optimal
    python -m rlcore export --settings study.json --out fig4.6.png --scale 2  # 3200 x 1800
    python -m rlcore export --settings view.json --out values.csv             # the figure's data

The figure is recomputed, not copied: the same functions as the page, on the settings' maze.
Views of the Maze & values page (figures ``maze_random`` and ``maze_optimal``, as in the app),
of the Representations page (``repr_chart_fit_K_J``: the K-th representation's true / fitted V
and error maps; ``repr_chart_true`` in compare mode; ``repr_chart_gallery_K``: its first
basis functions; ``repr_pca_pick_K``: its 2-D PCA) and of the Studies page (``study``) can be
exported; other pages' settings are refused with a message.  Output format from the file's
extension: .png, .svg, .csv.
"""

from __future__ import annotations

from pathlib import Path

from ..environments import PRESETS, load_env
from ..errors import InputError
from ..export import FORMATS, MAX_SETTINGS_BYTES, figure_csv, figure_image, image_size, read_settings

NAME = "export"
HELP = "recompute a view from the app's settings file (JSON) and write its figure as PNG, SVG or CSV"
#: The page's figures (their keys in the app) that the CLI can recompute; the
#: Representations page's depend on its compare mode (:func:`representation_figures`).
FIGURES = {"maze": ("maze_random", "maze_optimal"), "representations": (), "studies": ("study",)}
#: As on the Representations page: its first basis functions, and its largest dimension.
GALLERY = 8
MAX_APP_DIM = 200


def add_arguments(p):
    p.add_argument("--settings", required=True, help="a settings file downloaded from the app (JSON)")
    p.add_argument("--out", required=True, help="the file to write: .png, .svg or .csv")
    p.add_argument("--figure", default=None,
                   help="which figure of the view (its key in the app; default the first): maze_random or "
                        "maze_optimal (Maze & values); repr_chart_fit_0_1 and the others listed in the "
                        "message for a wrong name (Representations); study (Studies)")
    p.add_argument("--width", type=int, default=None, help="image width in pixels (default 1600)")
    p.add_argument("--height", type=int, default=None, help="image height in pixels (default 900)")
    p.add_argument("--scale", type=float, default=1.0, help="pixels per layout pixel of a PNG (2 for a sharp slide)")


def _setting(settings: dict, key: str, default, kind, allowed=None):
    value = settings.get(key, default)
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
        raise InputError(f"{key} must be {kind.__name__}, not {value!r:.40}.")
    if allowed is not None and value not in allowed:
        raise InputError(f"{key} must be one of {', '.join(map(str, allowed))}, not {value!r:.40}.")
    return value


def _environment(view):
    """``(mdp, maze or None)`` of the settings' environment and discount (the sidebar's)."""
    from .. import maze as maze_module

    gamma = None
    if not _setting(view.settings, "env_own_gamma", True, bool):
        gamma = _setting(view.settings, "env_gamma", 0.9, float)
        if not 0.0 < gamma <= 1.0:
            raise InputError(f"env_gamma must be in (0, 1], not {gamma}.")
    if view.maze is not None:
        maze = maze_module.parse_maze(view.maze, "maze")
        dyn = maze_module.GridDynamics() if gamma is None else maze_module.GridDynamics(gamma=gamma)
        return maze_module.maze_to_mdp(maze, dyn), maze
    if view.env not in PRESETS:
        raise InputError(f"Unknown environment {view.env[:40]!r}; one of {', '.join(PRESETS)}.")
    preset = PRESETS[view.env]
    return load_env(view.env, gamma), (preset.maze() if preset.maze is not None else None)


def representation_figures(settings: dict) -> tuple[str, ...]:
    """The Representations page's figure keys for these settings (one or two representations)."""
    compare = _setting(settings, "repr_compare", False, bool)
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

    name = _setting(settings, f"repr_{k}_method", "pvf" if k == 0 else "node2vec", str, sorted(REGISTRY))
    method = REGISTRY[name]
    params = {p.name: settings.get(f"repr_{k}_{name}_{p.name}", p.default) for p in method.params}
    seed = _setting(settings, f"repr_{k}_{name}_seed", 0, int)
    if name == "onehot":
        return FeatureSpec.of(name, mdp.n_states, seed, **params)
    top = min(method.max_dim(mdp, FeatureSpec.of(name, method.min_dim, seed, **params).kwargs), MAX_APP_DIM)
    dim = _setting(settings, f"repr_{k}_{name}_dim", min(10, top), int)
    if not method.min_dim <= dim <= max(top, method.min_dim):
        raise InputError(f"repr_{k}_{name}_dim must be in {method.min_dim}..{top} here, not {dim}.")
    return FeatureSpec.of(name, dim, seed, **params)


def _representations_figure(view, key: str):
    """The Representations page's figure ``key``, recomputed as the page computes it."""
    import numpy as np

    from .. import plots
    from ..approximation import least_squares_fit
    from ..maze import cell_kinds, room_labels
    from ..representations import REGISTRY, compute_features
    from ..solvers import state_values

    s = view.settings
    mdp, maze = _environment(view)
    kinds = cell_kinds(maze) if maze is not None else None
    target = _setting(s, "repr_policy", "random", str, ("random", "optimal"))
    scale = _setting(s, "repr_value_scale", list(plots.VALUE_SCALES)[1], str, plots.VALUE_SCALES)
    compare = _setting(s, "repr_compare", False, bool)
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
    by_room = _setting(s, "repr_pca_colour", "value", str, ("value", "room") if maze is not None else ("value",))
    colour = room_labels(maze) if by_room == "room" else V
    points = PCA(n_components=2).fit_transform(phi)
    return plots.embedding_scatter(np.asarray(points), colour, mdp.state_names(), f"PCA of {label} (d = {spec.dim})",
                                   categorical=by_room == "room", scale=scale, height=400)


def view_figure(view, figure: str | None = None):
    """``(key, figure)``: the plotly figure ``figure`` (a key of :data:`FIGURES`) of the view."""
    from .. import plots

    keys = FIGURES.get(view.page)
    if keys is None:
        raise InputError(f"The CLI exports views of the {', '.join(FIGURES)} pages; these settings are of "
                         f"the {view.page or 'home'} page (use the export menu in the app).")
    if view.page == "representations":
        keys = representation_figures(view.settings)
    key = figure or keys[0]
    if key not in keys:
        raise InputError(f"The {view.page} view has the figures {', '.join(keys)}, not {key!r:.40}.")
    s = view.settings
    if view.page == "representations":
        return key, _representations_figure(view, key)
    if view.page == "studies":
        from ..studies import STUDIES

        study_id = _setting(s, "study_id", sorted(STUDIES)[0], str, list(STUDIES))
        quick = _setting(s, "study_quick", True, bool)
        seed = _setting(s, "study_seed", 0, int)
        if seed < 0:
            raise InputError(f"study_seed must be at least 0, not {seed}.")
        study = STUDIES[study_id]
        return key, study.figure(study.run(quick=quick, seed=seed))
    from ..maze import cell_kinds
    from ..solvers import greedy_policy, state_values

    mdp, maze = _environment(view)
    arrows = _setting(s, "maze_arrows", True, bool)
    scale = _setting(s, "maze_value_scale", "log", str, plots.VALUE_SCALES)
    policy = key.removeprefix("maze_")
    v = state_values(mdp, policy)
    kinds = cell_kinds(maze) if maze is not None else None
    return key, plots.value_map(mdp, v, policy, scale, kinds=kinds, greedy=greedy_policy(mdp, v) if arrows else None)


def run(args):
    path = Path(args.settings)
    try:
        with open(path, "rb") as f:         # at most one byte past the limit: /dev/zero never ends
            raw = f.read(MAX_SETTINGS_BYTES + 1)
    except OSError as err:
        raise InputError(f"Cannot read the settings file {args.settings}: {err.strerror}.") from None
    view = read_settings(raw)
    out = Path(args.out)
    fmt = out.suffix.lower().lstrip(".")
    if fmt not in FORMATS + ("csv",):
        raise InputError(f"--out must end in .png, .svg or .csv, not {out.name!r}.")
    # The image's size is checked before the figure is computed (0 is not "the default").
    for name in ("width", "height"):
        if getattr(args, name) is not None and getattr(args, name) < 1:
            raise InputError(f"--{name} must be a positive number of pixels, got {getattr(args, name)}.")
    image_size(args.width, args.height, args.scale)
    key, fig = view_figure(view, args.figure)
    data = (figure_csv(fig).encode("utf-8") if fmt == "csv" else
            figure_image(fig, fmt, width=args.width, height=args.height, scale=args.scale))
    try:
        out.write_bytes(data)
    except OSError as err:
        raise InputError(f"Cannot write {args.out}: {err.strerror}.") from None
    return {"out": str(out), "page": view.page, "figure": key, "format": fmt, "bytes": len(data)}
