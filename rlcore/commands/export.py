"""``export``: recompute a view of the app from its settings file and write a figure.

A lecturer downloads a view's settings in the app (the export menu under a figure,
"Settings (JSON)"), then makes the slide without the app::

    python -m rlcore export --settings view.json --out values.png            # 1600 x 900
    python -m rlcore export --settings view.json --out values.svg --figure maze_optimal
    python -m rlcore export --settings study.json --out fig4.6.png --scale 2  # 3200 x 1800
    python -m rlcore export --settings view.json --out values.csv             # the figure's data

The figure is recomputed, not copied: by the view's own pipeline (:mod:`rlcore.views`: one
module per view, ``rlcore.views.maze``, ``.representations``, ``.credit``, ``.control``,
``.studies``, ``.deep``, ``.editor``), on the settings' maze, with the settings checked by their
declarations.  :data:`FIGURES` is the table of what can be exported, by page (the keys of the
app's figures); :data:`REFUSED` lists the app's other figures (they depend on clicks a settings
file does not hold, or on long runs) with the reason, given as the one-line error.
A PNG or SVG is laid out for a slide (:func:`rlcore.figure_files.slide_figure`): 20 px ticks, the
figure's title with the view's settings under it (:func:`view_caption`: the maze, the representation
and d, the page's settings), an SVG's maps as one rectangle per cell.
Output format from the file's extension: .png, .svg, .csv, and .gif or .mp4 for the credit animation::

    python -m rlcore export --settings credit.json --out credit.gif
    python -m rlcore export --settings control.json --out steps.svg --figure control_steps_bars
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..figure_files import FORMATS, MAX_SETTINGS_BYTES, figure_csv, figure_image, image_size, read_settings
from ..files import write_atomic
from ..plots import MULTICHAIN_FIGURES
from ..plots_control import GRPI_FIGURES
from ..views import pipeline
from ..views import credit
from ..views.credit import ANIMATION

NAME = "export"
HELP = ("recompute a view from the app's settings file (JSON) and write its figure as PNG, SVG or CSV "
        "(the credit animation as GIF or CSV)")
#: Every figure the app exports (``pages/downloads.chart``'s keys), by page: the ones the CLI
#: recomputes from a settings file.  ``*`` stands for an index or a name the view fixes
#: (:func:`view_figures`: the Representations page's compare mode, the Studies page's study).
#: tests/test_export.py checks that every key the pages can produce is here or in :data:`REFUSED`.
FIGURES = {"maze": ("maze_random", "maze_optimal", "maze_live_map"),
           "editor": ("edit_values",),
           "representations": ("repr_chart_fit_*_*", "repr_chart_true", "repr_chart_gallery_*", "repr_pca_pick_*"),
           "credit": ("cr_anim", "cr_errors", "cr_trace", "cr_trace_exact") + MULTICHAIN_FIGURES,
           "control": GRPI_FIGURES + ("control_preview", "control_sweep_chart"),
           "studies": ("study_fig_*",),
           "deep": ("deep_curves", "deep_curves_best")}
_NO_SETTINGS = "export it from the figure's Export menu in the app (PNG, SVG, CSV)"
#: Figures the app exports that the CLI does not recompute, and why (one line each).
REFUSED = {
    "repr_chart_curve": "the MSE-against-d curves train a representation per dimension, some only after the "
                        "page's Compute button, within the page's time budget; " + _NO_SETTINGS +
                        ", or fit each d with python -m rlcore fit",
    "repr_chart_pca_map": "its highlighted states are the points selected on the PCA scatter, which a settings "
                          "file does not hold; " + _NO_SETTINGS,
    "ctl_mt_map": "the tasks' goal and danger cells are placed by clicks, which a settings file does not hold; "
                  + _NO_SETTINGS,
    "control_mt_returns": "the tasks' goal and danger cells are placed by clicks, which a settings file does not "
                          "hold; " + _NO_SETTINGS,
    "control_mt_policy_*": "the tasks' goal and danger cells are placed by clicks, which a settings file does "
                           "not hold; " + _NO_SETTINGS,
    "edit_delta": "it compares the maze with the one before the last edit, which a settings file does not hold; "
                  + _NO_SETTINGS,
    "deep_run": "the short run's form is not part of a settings file, and its networks train for minutes; "
                + _NO_SETTINGS + ", or run python -m rlcore deep",
}


def figure_matches(pattern: str, key: str) -> bool:
    """Whether ``key`` is the figure ``pattern`` of :data:`FIGURES` / :data:`REFUSED` (``*``: any index or name)."""
    from fnmatch import fnmatchcase

    return fnmatchcase(key, pattern)


def add_arguments(p):
    p.add_argument("--settings", required=True, help="a settings file downloaded from the app (JSON)")
    p.add_argument("--out", required=True, help="the file to write: .png, .svg or .csv (.gif, .mp4: the credit animation)")
    p.add_argument("--figure", default=None,
                   help="which figure of the view (its key in the app; default the page's first): e.g. "
                        "maze_optimal, repr_pca_pick_0, cr_trace, mc_rmse, control_steps_bars, "
                        "control_sweep_chart, study_fig_fig4.6, deep_curves; a wrong name lists the view's")
    p.add_argument("--width", type=int, default=None, help="image width in pixels (default 1600)")
    p.add_argument("--height", type=int, default=None, help="image height in pixels (default 900)")
    p.add_argument("--scale", type=float, default=1.0, help="pixels per layout pixel of a PNG (2 for a sharp slide)")


def view_figures(view) -> tuple[str, ...]:
    """The keys of the view's figures (:data:`FIGURES`, its ``*`` filled in), its page's first first."""
    keys = FIGURES.get(view.page)
    if keys is None:
        raise InputError(f"The CLI exports views of the {', '.join(FIGURES)} pages; these settings are of "
                         f"the {view.page or 'home'} page (use the export menu in the app).")
    module = pipeline(view.page)
    return module.figure_keys(view) if hasattr(module, "figure_keys") else keys


def figure_key(view, figure: str | None = None) -> str:
    """The key of the view's figure ``figure`` (default its page's first), checked; a figure of
    :data:`REFUSED` is refused with its reason."""
    refused = next((why for pattern, why in REFUSED.items() if figure and figure_matches(pattern, figure)), None)
    if refused is not None:
        raise InputError(f"The CLI does not recompute {figure[:40]}: {refused}.")
    keys = view_figures(view)
    key = figure or keys[0]
    if key not in keys:
        raise InputError(f"The {view.page} view has the figures {', '.join(keys)}, not {key!r:.40}.")
    return key


def view_figure(view, figure: str | None = None):
    """``(key, figure)``: the plotly figure ``figure`` (a key of :data:`FIGURES`) of the view, made by
    the view's own pipeline (:func:`rlcore.views.pipeline`); the credit animation is not a plotly
    figure here (:func:`rlcore.views.credit.animation_data`)."""
    key = figure_key(view, figure)
    return key, pipeline(view.page).figure(view, key)


def _shown(value) -> str:
    """A setting's value as the app's settings line writes it."""
    if isinstance(value, (list, tuple)):
        return ", ".join(map(str, value)) or "none"
    return f"{value:g}" if isinstance(value, float) else str(value)


def _representations(view) -> list[str]:
    """The representation(s) a Representations or Control view shows, with their dimension, as
    the page resolves them (its defaults filled in): ``"Representation node2vec, d = 10"``."""
    from ..representations import REGISTRY
    from ..views.reading import declared, environment

    if view.page == "representations":
        from ..views.representations import feature_spec

        mdp, _ = environment(view)
        specs = [feature_spec(mdp, view.settings, k) for k in range(2 if declared(view.settings, "repr_compare")
                                                                    else 1)]
        pairs = [(spec.method, spec.dim) for spec in specs]
    elif view.page == "control":
        from ..views.control import grpi_config

        mdp, _ = environment(view)
        config, _ = grpi_config(mdp, view.settings)
        pairs = [(config.method, config.dim)]
    else:
        return []
    return [f"Representation {REGISTRY[name].label if name in REGISTRY else name}, d = {dim}" for name, dim in pairs]


def view_caption(view) -> str:
    """The view's settings in one line, for a slide's title (as the app's settings line): the maze (a
    preset's name, or "drawn maze H×W"), the representation(s) and d where the page has them (its
    defaults filled in), then the page's declared settings the file sets (a link and a settings file
    leave defaults out; not its tabs or its hidden state)."""
    from ..maze import maze_rows
    from ..views import VIEWS
    from ..views.reading import declared

    if view.maze is not None:
        rows = maze_rows(view.maze)
        where = f"drawn maze {len(rows)}×{len(rows[0])}"
    else:
        where = view.env
    parts = [where, *_representations(view)]
    for decl in VIEWS[view.page].settings if view.page in VIEWS else ():
        if decl.widget in ("state", "tabs") or decl.name.endswith("_method") or decl.name not in view.settings:
            continue
        parts.append(f"{decl.label or decl.name} {_shown(declared(view.settings, decl.name))}")
    return "Settings: " + " · ".join(parts)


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
    if fmt not in FORMATS + ("csv", "gif", "mp4"):
        raise InputError(f"--out must end in .png, .svg, .gif, .mp4 or .csv, not {out.name!r}.")
    # The format and the image's size are checked before anything is computed (0 is not "the default").
    key = figure_key(view, args.figure)
    if (key == ANIMATION) != (fmt in ("gif", "mp4")) and fmt != "csv":
        raise InputError(f"The credit animation ({ANIMATION}) exports as .gif, .mp4 or .csv, not .{fmt}."
                         if key == ANIMATION else f"Only the credit animation ({ANIMATION}) exports as a GIF; "
                         f"{key} as .png, .svg or .csv.")
    for name in ("width", "height"):
        if getattr(args, name) is not None and getattr(args, name) < 1:
            raise InputError(f"--{name} must be a positive number of pixels, got {getattr(args, name)}.")
    image_size(args.width, args.height, args.scale)
    if key == ANIMATION:
        data = credit.animation_data(view, fmt)
    else:
        key, fig = view_figure(view, key)
        data = (figure_csv(fig).encode("utf-8") if fmt == "csv" else
                figure_image(fig, fmt, width=args.width, height=args.height, scale=args.scale,
                             caption=view_caption(view)))
    try:
        write_atomic(out, data)              # whole or not at all: a new temporary file, renamed
    except OSError as err:
        raise InputError(f"Cannot write {args.out}: {err.strerror}.") from None
    return {"out": str(out), "page": view.page, "figure": key, "format": fmt, "bytes": len(data)}
