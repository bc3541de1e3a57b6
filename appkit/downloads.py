"""A figure with its export menu: PNG and SVG for slides, its data as CSV, the view's settings.

Pages call :func:`chart` instead of ``st.plotly_chart`` (it draws with
:func:`appkit.chart.plotly_chart`).  Under the figure, a compact "Export" popover (filled only while
open, :func:`export_menu`) offers:

* PNG / SVG at a slide's size (1600 x 900, or twice as sharp), drawn by plotly.js in the
  system's Chromium (:func:`rlcore.figure_files.figure_image`), laid out for a slide: 20 px
  ticks, the title with the view's settings line under it (the maze, the method and d:
  :func:`slide_caption`), an SVG's maps as one rectangle per cell.  Each is made on the click
  (Streamlit's deferred download data, so a rerun costs nothing) and kept in a small cache
  keyed by the figure's JSON, bounded in bytes;
* the figure's data as CSV (its traces' x / y / z, or the table the page passes);
* the share link as a QR code (:func:`rlcore.figure_files.qr_code`), for a slide;
* the page's settings as JSON (the link's keys, :func:`appkit.ui.link_params`, plus the maze),
  and an upload that restores such a file through the link's own checks (:func:`apply_settings`).
  The same file drives ``python -m rlcore export --settings view.json --out fig.png``.
"""

from __future__ import annotations

import hashlib

import streamlit as st

import rlcore
from urllib.parse import urlencode

from appkit import cache, ui, widgets
from appkit.chart import plotly_chart
from rlcore import InputError, figure_files

#: Bytes of rendered images kept (all sessions of the server together).
CACHE_BYTES = 64 * 2**20
SIZES = {"slide 1600×900": 1.0, "sharp slide 3200×1800": 2.0}
DRAWN_ON_CLICK = ("Drawn when you click, by plotly in the system's Chromium: about a second, a few seconds "
                  "on the largest mazes (the button spins meanwhile).")
#: Rendered images keyed by the figure's JSON digest: one of the app's byte-bounded caches.
_IMAGES = cache.ByteLRU("appkit.downloads.images", CACHE_BYTES)
cache.CACHES[_IMAGES.name] = _IMAGES
#: A chart key's page, from its prefix (keys are the pages' own: maze_..., repr_..., cr_...).  A
#: page may also carry another page's keys in its link (the editor the Maze page's colour scale):
#: the prefix stays the first page's that lists it.
_PAGE_OF_PREFIX = {p: page for page, prefixes in reversed(ui.PAGE_PREFIXES.items()) for p in prefixes}


def _cached_image(fig, fmt: str, scale: float, caption: str | None = None) -> bytes:
    """The figure's image as a slide, ``caption`` under its title, from the cache when the same
    figure was drawn before with the same caption."""
    digest = hashlib.sha256(f"{fmt} {scale} {caption} ".encode() + fig.to_json().encode()).hexdigest()
    return _IMAGES.get_or_compute(digest, lambda: figure_files.figure_image(fig, fmt, scale=scale, caption=caption))


def slide_caption() -> str:
    """The open view's settings in one line (:func:`appkit.widgets.settings_line`: the environment and
    each setting this run drew so far, the method and d among them), for an exported figure's title."""
    return widgets.settings_line(ui.environment_label())


def share_url(page: str) -> str:
    """The link to the open view of ``page`` (the sidebar's "Share this view" link)."""
    return f"{ui.page_url(st.context.url or '', page)}?{urlencode(ui.link_params(page))}"


def _deferred(make):
    """Download data made on the click; a failure downloads a text file that says why
    (the callable runs outside the script, where ``st.error`` would not show)."""
    def data():
        try:
            return make()
        except InputError as err:
            return f"The export failed: {err}\n".encode()
    return data


def page_of(key: str) -> str:
    """The URL path of the page a widget key belongs to (``maze_random`` -> ``maze``)."""
    return _PAGE_OF_PREFIX.get(ui._key_prefix(key), "")


def view_settings(page: str) -> figure_files.ViewSettings:
    """The current view of ``page`` as a settings document (:func:`settings_of_params`)."""
    return settings_of_params(page, ui.link_params(page))


def settings_of_params(page: str, params: dict) -> figure_files.ViewSettings:
    """A link's query parameters (:func:`appkit.ui.link_params`) as a settings document, decoded."""
    settings = {k: ui.decode_value(v) for k, v in params.items() if k not in ui.LINK_PARAMS}
    maze = rlcore.unpack_maze(params["maze"]) if "maze" in params else None
    return figure_files.ViewSettings(page, settings, env=params.get("env"), maze=maze)


def settings_params(view: figure_files.ViewSettings) -> dict:
    """A settings document as a link's query parameters (the same encoding, the same checks)."""
    params = {"env": view.env} if view.env is not None else {"maze": rlcore.pack_maze(view.maze)}
    for key, value in view.settings.items():
        text = ui.encode_value(value)
        if text is None:
            raise InputError(f"{key[:40]}: a value with no link form")
        params[key] = text
    return params


def apply_settings(upload_key: str) -> None:
    """Uploader callback: restore a settings file as a link would be restored, or say why not.

    Nothing changes unless every value passes :func:`appkit.ui.read_link`; the widgets then
    check them as they check a link's (:func:`appkit.ui.check_link_values`).
    """
    ss = st.session_state
    upload = ss.get(upload_key)
    if upload is None:
        return
    try:
        view = figure_files.read_settings(upload.getvalue())
        link = ui.read_link(settings_params(view))
        problems = link.problems
    except InputError as err:
        problems = (str(err).rstrip("."),)
    if problems:
        ss["_link_notice"] = ("The settings file could not be opened (" + "; ".join(problems[:4]) +
                              "), so the view is unchanged.")
        return
    ss.update(link.values)
    ss["_link_values"] = dict(link.values)
    ss["_link_unchecked"] = set(link.values)
    ss["_export_open_page"] = view.page


def _open_uploaded_page() -> None:
    page = st.session_state.pop("_export_open_page", None)
    if page and page in ui.PAGE_PREFIXES:
        st.switch_page(f"pages/{page}.py")


def export_menu(label: str, key: str):
    """The popover of an export menu, which the page fills only while it is open.

    A closed menu's buttons and upload would be a dozen elements a chart for every run to send and
    every new tab to build (a third of a page's elements with four charts); opening it reruns the
    page, from its caches, and draws them."""
    return st.popover(label, icon=":material/download:", key=f"_export_{key}", on_change="rerun")


def chart(fig, key: str, data: dict | None = None, page: str | None = None, **plotly_chart_kwargs):
    """:func:`appkit.chart.plotly_chart` (``fig``, ``key`` and its ``on_select``, ``selection_mode``,
    ``config``, ``width``) with an export menu under it; returns its value.

    ``data`` (column name -> equal-length sequence) is the CSV offered instead of the
    traces' arrays: e.g. a map's values themselves where the colours are on a log scale.
    ``page`` (a URL path) is the page whose settings the menu offers, by default the one of
    the key's prefix (:func:`page_of`; the Control page's result keys, ``control_...``, are not
    link keys, so it names itself).
    """
    _open_uploaded_page()
    event = plotly_chart(fig, key=key, **plotly_chart_kwargs)
    if ui.lecture_mode():
        return event
    menu = export_menu("Export", key)
    if not menu.open:
        return event
    page = page or page_of(key)
    with menu:
        size = st.radio("Size", list(SIZES), horizontal=True, key=f"_export_size_{key}",
                        help="The figure is redrawn at a slide's size (16:9); SVG is vector.")
        scale = SIZES[size]
        caption = slide_caption()      # now: the settings drawn above this figure, in this run
        png, svg = st.columns(2)
        png.download_button("PNG", _deferred(lambda: _cached_image(fig, "png", scale, caption)), file_name=f"{key}.png",
                            mime="image/png", on_click="ignore", key=f"_export_png_{key}", icon=":material/image:",
                            help=DRAWN_ON_CLICK)
        svg.download_button("SVG", _deferred(lambda: _cached_image(fig, "svg", scale, caption)), file_name=f"{key}.svg",
                            mime="image/svg+xml", on_click="ignore", key=f"_export_svg_{key}",
                            icon=":material/draw:", help=DRAWN_ON_CLICK)
        csv_data = (lambda: figure_files.table_csv(data)) if data is not None else (lambda: figure_files.figure_csv(fig))
        st.download_button("Data (CSV)", _deferred(lambda: csv_data().encode()), file_name=f"{key}.csv",
                           mime="text/csv", on_click="ignore", key=f"_export_csv_{key}", icon=":material/table:")
        st.download_button("Settings (JSON)", view_settings(page).to_json(), file_name=f"{page or 'view'}.json",
                           mime="application/json", on_click="ignore", key=f"_export_json_{key}",
                           icon=":material/tune:",
                           help="This view's settings and maze: upload them here later, or make the figure "
                                "without the app: python -m rlcore export --settings FILE --out fig.png")
        link = share_url(page)
        st.download_button("QR code of the link (PNG)", _deferred(lambda: figure_files.qr_code(link, "png")),
                           file_name=f"{page or 'view'}-link.png", mime="image/png", on_click="ignore",
                           key=f"_export_qr_{key}", icon=":material/qr_code_2:",
                           help="The link to this view as a QR code, for a slide: the room opens the same view.")
        upload_key = f"_export_upload_{key}"
        st.file_uploader("Upload settings (JSON)", type=["json"], key=upload_key, on_change=apply_settings,
                         args=(upload_key,), max_upload_size=1)
    return event


def animation_exports(frames, mdp: rlcore.FiniteMDP, maze, fps: float, key: str) -> None:
    """An "Export animation" popover: the frames as a GIF and an MP4 with the goal, start, agent path
    and reward marks (:func:`rlcore.credit.movie.animation_movie`), and their values as CSV, each made
    on the click."""
    from rlcore.credit import movie

    if ui.lecture_mode():
        return
    menu = export_menu("Export animation", key)
    if not menu.open:
        return
    labels = figure_files.animation_labels(frames)
    with menu:
        gif, mp4, csv_col = st.columns(3)
        for column, fmt, mime in ((gif, "gif", "image/gif"), (mp4, "mp4", "video/mp4")):
            column.download_button(
                fmt.upper(), _deferred(lambda fmt=fmt: movie.animation_movie(mdp, frames, maze, fmt, fps)),
                file_name=f"{key}.{fmt}", mime=mime, on_click="ignore", key=f"_export_{fmt}_{key}",
                icon=":material/animated_images:",
                help=f"{len(labels)} frames at {fps:g} frames/s: the three learners and the true V, the goal (star), "
                     "the start (ring), the agent's recent path and a ring at each reward.")
        csv_col.download_button(
            "Data (CSV)", _deferred(lambda: figure_files.frames_csv(frames, mdp.state_names(), labels).encode()),
            file_name=f"{key}.csv", mime="text/csv", on_click="ignore", key=f"_export_csv_{key}",
            icon=":material/table:", help="One row per frame and state: each learner's value and the true value.")
        page = page_of(key)
        st.download_button("Settings (JSON)", view_settings(page).to_json(), file_name=f"{page}.json",
                           mime="application/json", on_click="ignore", key=f"_export_json_{key}",
                           icon=":material/tune:")
