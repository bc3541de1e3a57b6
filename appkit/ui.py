"""The app layer shared by every page: the environment picker and cached wrappers.

Pages read widgets, build a spec, call a cached wrapper from here and draw a plotly
figure from :mod:`rlcore.plots`.  Cached wrappers take only hashable arguments (an
:class:`EnvChoice`, a :class:`~rlcore.FeatureSpec`, strings and numbers), so
Streamlit's cache keys are exact and a rerun with the same inputs costs nothing.
"""

from __future__ import annotations

import contextlib
import json
import math
import re
import threading
import types
from dataclasses import dataclass, replace
from urllib.parse import urlencode

import numpy as np
import plotly.graph_objects as go
import streamlit as st
from streamlit.runtime.pages_manager import PagesManager

import rlcore
from rlcore import FeatureSpec, InputError, views
from rlcore.maze import cell_kinds
from rlcore.maze_edit import grid_rows, pack_maze, unpack_maze
from rlcore.text import markdown_literal
from rlcore.views import reading

from appkit import cache, chart, widgets


#: Marked by app.py around ``page.run()``: a page run without the mark was not started by app.py.
_APP_RUN = threading.local()


@contextlib.contextmanager
def running_page():
    """app.py runs the page inside this, so :func:`require_app` knows the run went through it."""
    _APP_RUN.active = True
    try:
        yield
    finally:
        _APP_RUN.active = False


def require_app() -> None:
    """First call of every page: hand a run that did not come through app.py over to it.

    With a ``pages/`` folder beside app.py, Streamlit (1.68) starts in its legacy
    multipage mode: until some run calls ``st.navigation`` it serves ``pages/*.py``
    directly, so a deep link (``/representations?env=two-room``) as the first request
    after a restart runs the page without app.py (no sidebar, no link state, a
    navigation of every file).  Several sessions can start that way at once (ten links
    opened together on a fresh server), so the check is made on every page run, not
    once per process: switch the flag ``st.navigation`` would switch and rerun, which
    runs app.py on the same URL.
    """
    if st.runtime.exists() and not getattr(_APP_RUN, "active", False) \
            and not st.session_state.get("_handed_to_app"):
        # Once per session: a page run on its own on purpose (AppTest of one page file)
        # must not rerun for ever.
        st.session_state["_handed_to_app"] = True
        PagesManager.uses_pages_directory = False
        st.rerun()

#: Size limit (bytes) of a maze file or of the Draw box's text: the parser's own limit
#: (:data:`rlcore.MAX_TEXT_CHARS`), so 10,000 cells with CRLF and trailing spaces fit.
MAX_UPLOAD_BYTES = rlcore.MAX_TEXT_CHARS
#: The uploaders' own limit is in whole megabytes (1 is the least): the help states the real one.
UPLOAD_HELP = f"A maze in the text format (as the editor downloads it), at most {MAX_UPLOAD_BYTES // 1000} kB."
BLANK_MAZE = "\n".join(["##########"] + ["#........#"] * 7 + ["#.......G#", "##########"])


@dataclass(frozen=True)
class EnvChoice:
    """What the user picked: a preset name, or maze text they drew or uploaded."""

    preset: str | None
    text: str | None = None
    name: str = "maze"
    gamma: float | None = None

    @property
    def label(self) -> str:
        return self.preset or self.name


@cache.bounded(64 * cache.MB, copy=False)
def load(choice: EnvChoice):
    """``(mdp, maze or None)`` (:func:`rlcore.views.reading.build_environment`); raises InputError for a bad maze."""
    maze = None
    if choice.preset is None:
        maze = parsed_maze(choice.text or "", choice.name)
        if isinstance(maze, InputError):
            raise InputError(str(maze))
    return reading.build_environment(choice.preset, maze, choice.gamma)


@cache.bounded(16 * cache.MB, copy=False)
def parsed_maze(text: str, name: str) -> "rlcore.Maze | InputError":
    """:func:`rlcore.parse_maze`'s answer, the maze or the InputError it raised, kept: a text
    that fails is not parsed again on every rerun (the page and the sidebar both ask)."""
    try:
        return rlcore.parse_maze(text, name)
    except InputError as err:
        return err


@cache.bounded(16 * cache.MB)
def _exact_values(choice: EnvChoice, policy: str) -> np.ndarray:
    return rlcore.state_values(load(choice)[0], policy)


def values(choice: EnvChoice, policy: str) -> np.ndarray:
    """Exact values of ``policy``; a problem the solver refuses (γ = 1 where no terminal can be
    reached) is shown with st.error and ends the run, on every page alike."""
    try:
        return _exact_values(choice, policy)
    except InputError as err:
        show_error(err)


@cache.bounded(16 * cache.MB)
def greedy(choice: EnvChoice, policy: str) -> np.ndarray:
    mdp = load(choice)[0]
    return rlcore.greedy_policy(mdp, values(choice, policy))


@cache.bounded(192 * cache.MB)
def features(choice: EnvChoice, spec: FeatureSpec) -> np.ndarray:
    return rlcore.compute_features(load(choice)[0], spec)


@cache.bounded(512 * cache.MB, copy=False)
def _view_data(path: str, choice: EnvChoice, settings: tuple, options: tuple):
    return views.pipeline(path).compute(load(choice), dict(settings), **dict(options))


def view_data(view: "views.View", choice: EnvChoice, settings: dict, **options):
    """The data of ``view`` on ``choice`` at ``settings`` (its pipeline's ``compute``, given
    ``options`` such as a time budget), kept in the app's cache keyed by the settings it reads (its
    ``compute_settings``, all of them where it declares none); a problem it refuses is shown with
    st.error and ends the run.  Read-only: the figures are drawn from it on every rerun."""
    pipeline = views.pipeline(view.path)
    read = getattr(pipeline, "compute_settings", dict)(settings)
    try:
        return _view_data(view.path, choice, tuple(sorted(read.items())), tuple(sorted(options.items())))
    except InputError as err:
        show_error(err)


#: The views' figures drawn lately, shared by every session (:func:`view_figures`).
_FIGURES = cache.ByteLRU("appkit.ui.view_figures", 128 * cache.MB)
cache.CACHES[_FIGURES.name] = _FIGURES


def _frozen(value):
    """``value`` as a hashable key part: containers as tuples, arrays by their bytes."""
    if isinstance(value, dict):
        return tuple(sorted((k, _frozen(v)) for k, v in value.items()))
    if isinstance(value, (list, tuple)):
        return tuple(_frozen(v) for v in value)
    if isinstance(value, (set, frozenset)):
        return tuple(sorted(value))
    if isinstance(value, np.ndarray):
        return value.shape, value.dtype.str, value.tobytes()
    if isinstance(value, np.generic):
        return value.item()
    hash(value)                       # a value with no key form fails here, never a wrong hit
    return value


def view_figures(view: "views.View", choice: EnvChoice, env, settings: dict, data: dict, *args,
                 **kwargs) -> types.MappingProxyType:
    """``figures(env, settings, data, *args, **kwargs)`` of ``view``'s pipeline, from the app's cache when
    the view drew them before on ``choice`` (whose environment ``env`` is) with the same settings, parts of
    data and arguments.

    The data need not be in the key: a page's data is its view's ``compute`` on the same environment
    and settings (:func:`view_data`), so the same key is the same data and the same figures.  A hit
    skips plotly's figure building, most of a cached rerun's time on the server (0.05-0.1 s on the
    Credit page) and of a new tab's run.  Shared by every session, so read-only: a read-only mapping
    (a page that combines two calls makes a dict of its own), whose figures a chart serialises and an
    export copies."""
    key = (view.path, choice, _frozen(settings), tuple(sorted(data)), _frozen(args), _frozen(kwargs))
    figures = _FIGURES.get_or_compute(key, lambda: views.pipeline(view.path).figures(env, settings, data, *args,
                                                                                      **kwargs))
    return types.MappingProxyType(figures)      # the cached dict itself is every session's


def cached_figure(build, *args, **kwargs):
    """``build(*args, **kwargs)``, a figure of a pure function of small arguments (curves, not a
    view's data), from the same cache as :func:`view_figures`: keyed by the function and its
    arguments (arrays by their bytes).  Shared by every session: read-only."""
    key = (f"{build.__module__}.{build.__qualname__}", _frozen(args), _frozen(kwargs))
    return _FIGURES.get_or_compute(key, lambda: build(*args, **kwargs))


def session_settings(view: "views.View") -> dict:
    """Every setting of ``view`` in this session, as a link or a settings file holds them: its declared
    settings (their defaults where not set) and its methods' (``ctl_pvf_dim``, ...)."""
    ss = st.session_state
    mine = {k: ss[k] for k in ss if isinstance(k, str) and _key_prefix(k) in view.prefixes and is_view_state(k, ss[k])}
    return {**view_settings(view), **mine}


def view_settings(view: "views.View") -> dict:
    """The values of the view's declared settings in this session (their defaults where not set)."""
    ss = st.session_state
    return {s.name: ss.get(s.name, s.default) for s in view.settings if s.widget not in ("tabs", "state")}


def kinds(choice: EnvChoice) -> np.ndarray | None:
    maze = load(choice)[1]
    if maze is None:
        return None
    return cell_kinds(maze)


def show_error(err: Exception) -> None:
    """Show a user error and end this run; the widgets above stay usable."""
    st.error(str(err))
    st.stop()


def environment_label() -> str:
    """The session's environment in words: its name, and the discount when it is not its own."""
    choice = st.session_state.get("env_choice") or EnvChoice("four-room")
    return choice.label + (f" (γ = {choice.gamma:g})" if choice.gamma is not None else "")


def current_env() -> tuple[EnvChoice, rlcore.FiniteMDP]:
    """The environment chosen in the sidebar, loaded; shows st.error on a bad maze."""
    choice = st.session_state.get("env_choice") or EnvChoice("four-room")
    try:
        mdp, _ = load(choice)
    except InputError as err:
        show_error(err)
    return choice, mdp


def environment_sidebar() -> None:
    """The sidebar picker shared by every page (rendered by app.py on each run).

    Its state goes into the link like every other page's (see :func:`restore_state`):
    a preset as ``env=four-room``, a drawn or uploaded maze as ``maze=<packed text>``.
    """
    presets = list(rlcore.PRESETS)
    # Defaults live in the session state (not in value=), so that writing the state
    # back (restore_state) never conflicts with a widget default.
    st.session_state.setdefault("env_preset", "four-room")
    with st.sidebar:
        st.header("Environment")
        source = st.radio("Source", SOURCES, horizontal=True, key="env_source",
                          help="A preset of the thesis, a maze you draw (Maze editor) or type, or a maze file "
                               "(# . ~ G X S).")
        if source == "Preset":
            preset = st.selectbox("Preset", presets, key="env_preset",
                                  format_func=lambda n: f"{n} — {rlcore.PRESETS[n].description}")
        else:   # the drawn or uploaded maze is in use: no preset box that would say otherwise
            preset = st.session_state["env_preset"] if st.session_state["env_preset"] in presets else "four-room"
        own_gamma = widgets.setting(views.SIDEBAR, "env_own_gamma")
        gamma = None if own_gamma else widgets.setting(views.SIDEBAR, "env_gamma")
        choice = EnvChoice(preset, gamma=gamma)
        if source == "Draw / edit":
            st.page_link("pages/editor.py", label="Open the maze editor", icon=":material/edit_square:")
            key = draft_key(preset)
            st.session_state.setdefault(key, preset_text(preset))
            text = st.text_area("Maze (one character per cell)", height=260, key=key,
                                help="Paste or type a maze: # wall, . free, ~ difficult access (entered w.p. 0.2), "
                                     "G goal (+100, terminal), X danger (-10), S start. Rows of equal length. Under the grid, "
                                     "a line 'reward <row>,<col> <value>' gives one goal or danger cell its own reward "
                                     "(e.g. reward 9,10 50).")
            size = text_bytes(text)
            if size > MAX_UPLOAD_BYTES:  # refused before parsing: a 10 MB paste costs nothing more
                st.error(f"The maze text is {size:,} bytes; at most {MAX_UPLOAD_BYTES:,} are accepted (a maze "
                         f"has at most {rlcore.MAX_CELLS:,} cells). The pages show the preset {preset} meanwhile.")
            else:
                choice = EnvChoice(None, text=text, name="drawn maze", gamma=gamma)
        elif source == "Upload":
            upload = st.file_uploader("Maze file (.txt)", type=["txt"], key="maze_upload", max_upload_size=1,
                                      help=UPLOAD_HELP)
            if upload is not None:
                raw = upload.getvalue()
                if len(raw) > MAX_UPLOAD_BYTES:
                    st.error(f"The file is larger than {MAX_UPLOAD_BYTES // 1000} kB; a maze may have at most "
                             f"{rlcore.MAX_CELLS:,} cells. The pages show the preset {preset} meanwhile.")
                else:
                    choice = EnvChoice(None, text=raw.decode("utf-8", errors="replace"),
                                       name=upload.name.rsplit(".", 1)[0], gamma=gamma)
        if gamma is not None and gamma <= 0.0:
            st.error("γ must be greater than 0.")
            choice = EnvChoice(preset)
        if choice.preset is None:
            try:
                load(choice)
            except InputError as err:
                st.error(str(err))
        st.caption(f"Mazes up to {rlcore.MAX_CELLS:,} cells.")
    follow_own_maze(st.session_state, choice)
    st.session_state["env_choice"] = choice


def follow_own_maze(ss, choice: EnvChoice) -> None:
    """When the environment becomes the user's own maze (drawn, typed or uploaded), the Credit page
    learns on it: its environment setting turns to the sidebar's, unless a link set it."""
    before = ss.get("env_choice")
    if choice.preset is None and (before is None or before.preset is not None) \
            and "cr_env" not in ss.get("_link_values", {}):
        ss["cr_env"] = views.credit_env_default(own_maze=True)


SOURCES = ["Preset", "Draw / edit", "Upload"]


def text_bytes(text: str) -> int:
    """Size of ``text`` in UTF-8 bytes, without encoding a text that is already too long."""
    if len(text) > MAX_UPLOAD_BYTES:
        return len(text)  # at least that many bytes
    return len(text.encode("utf-8", errors="surrogatepass"))


def maze_param(text: str) -> str | None:
    """The link form of a drawn or uploaded maze: its rows as read (a byte-order mark, CR or
    CRLF line ends, trailing spaces dropped), packed; None for a text with no rows to carry."""
    try:
        return pack_maze("\n".join(grid_rows(text)))
    except InputError:
        return None


def draft_key(preset: str) -> str:
    """Session key of the drawn maze that started from ``preset`` (the sidebar's text box)."""
    return f"maze_text_{preset}"


DRAFT_KEY = re.compile(r"maze_text_.+")


def preset_text(preset: str) -> str:
    """The maze text of a preset; a blank room for graph environments."""
    maze = rlcore.PRESETS[preset].maze if preset in rlcore.PRESETS else None
    return maze().text if maze is not None else BLANK_MAZE


# --- Links: the whole view in the URL ---------------------------------------------------
#
# Every session-state key named "<page prefix>_<name>" is the state of a view: kept across
# page changes (restore_state) and mirrored in the link (write_link, read_link).  Pages only
# need keyed widgets with these prefixes:
#   env_ (sidebar), maze_ (Maze & values), edit_ (Maze editor), rep_/rep0_/repr_/pca_/curve_
#   (Representations), cr_/mc_ (Credit assignment), study_/st_ (Studies), ctl_ (Control).
LINK_KEY = re.compile(r"(env|maze|edit|repr?\d*|pca|curve|cr|mc|study|st|ctl)_[A-Za-z0-9_.-]{1,60}")
#: Each page's prefixes (by its URL path): the keys its link carries, beside the env_ ones.
PAGE_PREFIXES = {v.path: v.prefixes for v in views.VIEWS.values() if v.path and v.path not in ("deep", "tour")}
#: Keys with a prefix that are not view state: buttons and uploaders (keys ending _go, _run,
#: _btn, _upload; Streamlit refuses to set them; tests/test_widget_keys.py checks every page),
#: the sidebar's drafts and its uploader (the link carries the maze itself), the
#: sidebar's source and preset (carried by env= / maze=), a click's memory.
NOT_LINKED = re.compile(r".*_(go|run|btn|upload)|maze_text_.*|env_source|env_preset|cr_last_click")
#: Keys never written back (Streamlit refuses to set a button's or an uploader's state).
NOT_SETTABLE = re.compile(r".*_(go|run|btn|upload)")
#: Query parameters that are not session keys.
LINK_PARAMS = {"env", "maze", "lecture", "method", "dim"}
#: Parameters Streamlit itself may add to a URL.
STREAMLIT_PARAMS = {"embed", "embed_options"}
MAX_LINK_PARAMS = 80
MAX_VALUE_CHARS = 200
MAX_LIST_ITEMS = 32
_INT = re.compile(r"-?[0-9]{1,15}")
#: Decimal floats as ``repr`` writes them (``0.5``, ``1000000000000000.0``, ``0.00012345678901234568``,
#: ``1e-05``, ``1.5e+16``), and ``.5``.
_FLOAT = re.compile(r"-?(?:[0-9]{1,16}\.[0-9]{0,20}|\.[0-9]{1,20}|[0-9]{1,16}(?:\.[0-9]{0,20})?e[-+]?[0-9]{1,3})")


def is_settable_view_key(key) -> bool:
    """True for a session key of a view (its prefix) that the app may write (not a button's or an uploader's)."""
    return isinstance(key, str) and LINK_KEY.fullmatch(key) is not None and not NOT_SETTABLE.fullmatch(key)


def is_view_state(key, value) -> bool:
    """True for a session entry that is part of a view: a prefixed key with a plain value."""
    if not isinstance(key, str) or not LINK_KEY.fullmatch(key) or NOT_LINKED.fullmatch(key):
        return False
    return encode_value(value) is not None


def encode_value(value) -> str | None:
    """A widget value as link text (None when it has no link form).

    ``true``/``false``, integers of at most 15 digits, finite floats (``repr``), JSON lists
    of those and strings; a string that would read as something else gets a leading ``'``.
    Every text returned decodes back to the value (:func:`decode_value`; a tuple comes
    back as a list).
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value)) if abs(int(value)) < 10 ** 15 else None
    if isinstance(value, (float, np.floating)):
        return repr(float(value)) if math.isfinite(value) else None
    if isinstance(value, str):
        if len(value) > MAX_VALUE_CHARS or not value.isprintable():
            return None
        plain = not (value in ("true", "false") or _INT.fullmatch(value) or _FLOAT.fullmatch(value)
                     or value[:1] in ("'", "[") or _number_like(value))
        text = value if plain else "'" + value
        return text if len(text) <= MAX_VALUE_CHARS else None
    if isinstance(value, (list, tuple)) and len(value) <= MAX_LIST_ITEMS:
        items = [v.item() if isinstance(v, np.generic) else v for v in value]
        if all(isinstance(v, (bool, int, float, str)) and (not isinstance(v, float) or math.isfinite(v))
               for v in items):
            text = json.dumps(items, separators=(",", ":"), ensure_ascii=False)
            return text if len(text) <= MAX_VALUE_CHARS and text.isprintable() else None
    return None


def decode_value(text: str):
    """The value of :func:`encode_value`'s text; :class:`InputError` for anything else."""
    if len(text) > MAX_VALUE_CHARS:
        raise InputError(f"a value of {len(text):,} characters (at most {MAX_VALUE_CHARS})")
    if not text.isprintable():
        raise InputError("a value with control characters")
    if text in ("true", "false"):
        return text == "true"
    if _INT.fullmatch(text):
        return int(text)
    if _FLOAT.fullmatch(text):
        value = float(text)
        if not math.isfinite(value):
            raise InputError(f"a number out of range ({text})")
        return value
    if text.startswith("'"):
        return text[1:]
    if text.startswith("["):
        def refuse(name):
            raise ValueError(name)
        try:
            items = json.loads(text, parse_constant=refuse)
        except ValueError:
            raise InputError(f"a list that is not JSON ({text[:40]})") from None
        if not isinstance(items, list) or len(items) > MAX_LIST_ITEMS or not all(
                isinstance(v, (bool, int, str)) or isinstance(v, float) and math.isfinite(v) for v in items):
            raise InputError(f"a list of other things than numbers and words ({text[:40]})")
        return items
    if _number_like(text):
        raise InputError(f"a malformed number ({text[:20]})")
    return text


def _number_like(text: str) -> bool:
    """Digits and signs only (``10**5000``, ``²``, ``1e99999``) but not a number we read."""
    return any(ch.isdigit() for ch in text) and re.fullmatch(r"[^A-Za-df-z]+", text) is not None


def _same(a, b) -> bool:
    """Equal as link values: a range slider gives a tuple where the link has a list, and
    a number input may hold 3.0 where the link says 3; a bool is never a number here."""
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, bool) or isinstance(b, bool):
        return type(a) is type(b) and a == b
    if isinstance(a, (int, float, np.number)) and isinstance(b, (int, float, np.number)):
        return a == b
    return type(a) is type(b) and a == b


@dataclass(frozen=True)
class LinkState:
    """What a link asks for: session values, lecture mode, and why it was refused."""

    values: dict
    lecture: bool = False
    problems: tuple = ()


#: The declared settings' limits (:mod:`rlcore.views`), named here for the widgets that use them.
MAX_APP_DIM, MAX_WIDGET_INT, MAX_WALKS = views.MAX_APP_DIM, views.MAX_WIDGET_INT, views.MAX_WALKS
#: View state that is not a widget's: Control showed a GRPI run / a finished Fig 4.8 sweep at its
#: settings, so a link of that view computes it again on arrival.
SHOWN_KEYS = tuple(s.name for s in views.SETTINGS.values() if s.widget == "state")
#: The tabs of the pages whose tabs run only when open (``st.tabs(..., on_change="rerun")``);
#: the open one is view state (a link can open a tab, the tour too).
CREDIT_TABS = views.CREDIT.setting("cr_tab").choices
REPR_TABS = views.REPRESENTATIONS.setting("repr_tab").choices
CONTROL_TABS = views.CONTROL.setting("ctl_tab").choices
#: Link settings with fixed bounds: every view's declared settings (:mod:`rlcore.views`), which
#: the widgets are drawn from (appkit/widgets.py).  Settings not declared there and not a
#: method's (:func:`link_rule`) are checked by their widgets when drawn (:func:`link_guard`,
#: :func:`check_link_values`).
LINK_SETTINGS = {k: s for k, s in views.SETTINGS.items() if s.widget != "multiselect"}
#: Link settings that are lists (multiselects): their options; a value is a list of distinct ones.
LINK_LISTS = {k: s.choices for k, s in views.SETTINGS.items() if s.widget == "multiselect"}
#: ``<owner>_<method>_<name>``: a method's widgets on the Representations (repr_0, repr_1)
#: and Control (ctl, ctl_mt) pages (:func:`param_widgets` and the dimension slider).
_METHOD_KEY = re.compile(r"(repr_[0-9]{1,2}|ctl_mt|ctl)_([a-z0-9]{1,20})_([a-z0-9_]{1,40})")
_METHOD_CHOICE = re.compile(r"(repr_[0-9]{1,2}|ctl_mt|ctl)_method")


def link_rule(key: str) -> "rlcore.Param | None":
    """The check of link setting ``key``, or None where only its widget can check it.

    A method's hyperparameter (``repr_0_node2vec_p``) is checked by the :class:`rlcore.Param`
    the method registers (what the CLI and the widgets of :func:`param_widgets` use); its
    dimension (``repr_0_pvf_dim``) lies in ``[min_dim, MAX_APP_DIM]`` on the method's step
    (the slider's; the environment's own top is checked by the slider itself); its seed is
    a whole number >= 0; a method choice is a registered method; the rest is
    :data:`LINK_SETTINGS`.
    """
    if key in LINK_SETTINGS:
        return LINK_SETTINGS[key]
    if _METHOD_CHOICE.fullmatch(key):
        return rlcore.Param(key, "pvf", "", str, choices=tuple(rlcore.REGISTRY))
    found = _METHOD_KEY.fullmatch(key)
    if found is None or found[2] not in rlcore.REGISTRY:
        return None
    method, name = rlcore.REGISTRY[found[2]], found[3]
    if name == "dim":
        return rlcore.Param(key, method.min_dim, "", int, low=method.min_dim, high=MAX_APP_DIM)
    if name == "seed":
        return rlcore.Param(key, 0, "", int, low=0, high=MAX_WIDGET_INT)
    return next((replace(p, name=key) for p in method.params if p.name == name), None)


def decode_param(key: str, text: str):
    """The value of link setting ``key`` from its text, checked; :class:`InputError` otherwise.

    The one reader of a link's settings: :func:`decode_value` (data only, bounded size),
    then :func:`link_rule`'s :meth:`rlcore.Param.check` (NaN, infinities, a fraction for a
    whole number, a dimension of 0 or 10**9 are refused here with the registry's message,
    before any widget sees them); a bool is only ever a checkbox's value.
    """
    if not LINK_KEY.fullmatch(key) or NOT_LINKED.fullmatch(key):
        raise InputError(f"unknown setting {key[:40]!r}")
    value = decode_value(text)
    if key in LINK_LISTS:
        options = LINK_LISTS[key]
        if not isinstance(value, list) or len(set(map(str, value))) < len(value) or \
                not all(type(v) is type(options[0]) and v in options for v in value):
            raise InputError(f"{key} must be a list of distinct options of its control, not {text[:40]!r}")
        return value
    if getattr(views.SETTINGS.get(key), "widget", None) == "range":      # two ends: the declaration checks them
        try:
            return views.SETTINGS[key].check(value)
        except InputError as err:
            raise InputError(str(err).rstrip(".")) from None
    rule = link_rule(key)
    if rule is None:
        return value
    if rule.kind is str and not isinstance(value, (str, list)):
        value = text  # a choice that reads as a number or a bool ("true" of graph = true)
    if isinstance(value, bool) != (rule.kind is bool) or isinstance(value, list):
        raise InputError(f"{key} must be {_KIND_NAMES.get(rule.kind, rule.kind.__name__)}, not {text[:20]!r}")
    try:
        value = rule.check(value)
    except InputError as err:
        raise InputError(str(err).rstrip(".")) from None
    if key.endswith("_dim") and _METHOD_KEY.fullmatch(key):
        step = rlcore.REGISTRY[_METHOD_KEY.fullmatch(key)[2]].dim_step
        if (value - rule.low) % step:
            raise InputError(f"{key} must be {rule.low} plus a multiple of {step}, got {value}")
    return value


_KIND_NAMES = {bool: "true or false", int: "a whole number", float: "a number", str: "a word"}


def read_link(params: dict) -> LinkState:
    """Parse query parameters into session values; nothing is used when anything is wrong.

    Pure (no Streamlit) and total: any dict of strings gives a :class:`LinkState`, never
    an exception.  Every value is parsed as data (never evaluated, never a path), each
    bounded in size and checked by :func:`decode_param`; a maze is unpacked within
    :data:`rlcore.MAX_CELLS`; the short form ``method=...&dim=...`` is read as the
    settings ``repr_0_method`` and ``repr_0_<method>_dim``.
    """
    problems, values = [], {}
    params = {k: v for k, v in params.items() if k not in STREAMLIT_PARAMS}
    if len(params) > MAX_LINK_PARAMS:
        return LinkState({}, problems=(f"{len(params)} settings (at most {MAX_LINK_PARAMS})",))
    if not all(isinstance(k, str) and isinstance(v, str) for k, v in params.items()):
        return LinkState({}, problems=("settings that are not text",))
    lecture = params.get("lecture") in ("1", "true")
    if "lecture" in params and not lecture and params["lecture"] not in ("0", "false"):
        problems.append("lecture must be 1 or 0")
    env = params.get("env")
    preset = "four-room"
    if env is not None:
        if env in rlcore.PRESETS:
            preset = env
            values.update(env_source="Preset", env_preset=env)
        else:
            problems.append(f"unknown environment {env[:40]!r}")
    if "maze" in params:
        try:
            text = "\n".join(grid_rows(unpack_maze(params["maze"])))
        except InputError as err:
            problems.append(str(err).rstrip("."))
        else:
            values.update(env_source="Draw / edit", env_preset=preset, **{draft_key(preset): text})
    settings = {k: v for k, v in params.items() if k not in LINK_PARAMS}
    method = params.get("method")
    if method is not None:
        settings["repr_0_method"] = method
    if "dim" in params:
        settings[views.method_key("repr_0", method if method in rlcore.REGISTRY else "pvf", "dim")] = params["dim"]
    for key, text in settings.items():
        try:
            values[key] = decode_param(key, text)
        except InputError as err:
            message = str(err).rstrip(".")
            problems.append(message if message.startswith(("unknown setting", key)) else f"{key}: {message}")
    if problems:
        return LinkState({}, problems=tuple(problems))
    return LinkState(values, lecture=lecture)


def restore_state() -> None:
    """Start of every run: keep the view state, and read the link on a session's first run.

    Streamlit drops the state of widgets it did not draw in the previous run, which
    would reset a page's settings on a page switch; writing each value back keeps them.
    """
    ss = st.session_state
    for key in [k for k in ss if is_settable_view_key(k) and (encode_value(ss[k]) is not None or DRAFT_KEY.fullmatch(k))]:
        # Written back, a value also reaches a widget the browser has not drawn yet: a click
        # that interrupts a session's first run would otherwise leave the sidebar's text box
        # empty in the browser (a maze from a link, which has no link form as a value) and
        # its next message would empty the maze.
        ss[key] = ss[key]
    linked = ss.get("_link_values", {})
    for key in [k for k, v in linked.items() if not _same(ss.get(k), v)]:
        linked.pop(key)  # the user has changed it since: no longer the link's
    if "_link_read" in ss:
        return
    ss["_link_read"] = True
    link = read_link(st.query_params.to_dict())
    if link.problems:
        ss["_link_notice"] = ("The link could not be opened (" + "; ".join(link.problems[:4]) +
                              "), so this is the default view.")
        st.query_params.clear()
        return
    ss.update(link.values)
    ss["_lecture"] = link.lecture
    ss["_link_values"] = dict(link.values)
    ss["_link_unchecked"] = set(link.values)


def lecture_mode() -> bool:
    """True when the link asked for a lecture view: no controls, the view locked."""
    return bool(st.session_state.get("_lecture"))


def reject_link(reason: str) -> None:
    """Drop everything a link set, say why, and rerun on the default view."""
    ss = st.session_state
    for key in list(ss.get("_link_values", {})):
        ss.pop(key, None)
    ss["_link_values"], ss["_lecture"] = {}, False
    ss["_link_notice"] = f"The link could not be opened ({reason}), so this is the default view."
    st.query_params.clear()
    st.rerun()


@contextlib.contextmanager
def link_guard():
    """Run the sidebar and a page; if a value from the link breaks a widget, reject the link.

    A widget refuses some values by raising (a slider below its minimum) and others by
    falling back to its default (an option it does not have): both end on the default
    view with a notice instead of a traceback.
    """
    try:
        yield
    except Exception as err:  # noqa: BLE001 - re-raised unless a link value can be the cause
        if not st.session_state.get("_link_values"):
            raise
        reject_link(f"{type(err).__name__}: {str(err)[:120]}")


def check_link_values(url_path: str) -> None:
    """End of a run: each link value of this page must have survived its widget."""
    ss = st.session_state
    unchecked = ss.get("_link_unchecked", set())
    prefixes = ("env",) + PAGE_PREFIXES.get(url_path, ())
    for key in [k for k in unchecked if _key_prefix(k) in prefixes or DRAFT_KEY.fullmatch(k)]:
        unchecked.discard(key)
        wanted = ss.get("_link_values", {}).get(key)
        if key in ss.get("_link_values", {}) and not _same(ss.get(key), wanted):
            reject_link(f"{key} = {encode_value(wanted)} is not a setting of its control")


def _key_prefix(key: str) -> str:
    found = re.match(r"[a-z]+", key)
    return found[0] if found else ""


def link_params(url_path: str, lecture: bool = False) -> dict:
    """The query parameters of the current view of page ``url_path``."""
    ss = st.session_state
    params = {"lecture": "1"} if lecture else {}
    choice = ss.get("env_choice") or EnvChoice("four-room")
    if choice.preset is not None:
        params["env"] = choice.preset
    elif (token := maze_param(choice.text or "")) is not None:
        params["maze"] = token
    prefixes = ("env",) + PAGE_PREFIXES.get(url_path, ())
    for key in sorted(k for k in ss if isinstance(k, str)):
        if _key_prefix(key) in prefixes and is_view_state(key, ss[key]) and not _left_out(key, ss[key], ss):
            params[key] = encode_value(ss[key])
    return params


#: The method each method-widget owner starts on (the Representations page's two, Control's two tabs).
OWNER_METHODS = {"repr_0": "pvf", "repr_1": "node2vec", "ctl": "pvf", "ctl_mt": "state2vec"}


def _left_out(key: str, value, ss) -> bool:
    """True for a setting a link need not carry: a declared setting at its default, a method's
    hyperparameter at the method's default (or its seed at 0), and any setting of a method that its
    owner does not show now (another method's, or the second representation's when not compared)."""
    if key == "cr_env":           # its default follows the environment (follow_own_maze)
        choice = ss.get("env_choice") or EnvChoice("four-room")
        return _same(value, views.credit_env_default(own_maze=choice.preset is None))
    if key in views.SETTINGS:
        return _same(value, views.SETTINGS[key].default)
    found = _METHOD_KEY.fullmatch(key) or _METHOD_CHOICE.fullmatch(key)
    if found is None:
        return False
    owner = found[1]
    if owner == "repr_1" and not ss.get("repr_compare", False):
        return True
    shown = ss.get(f"{owner}_method", OWNER_METHODS.get(owner))
    if _METHOD_CHOICE.fullmatch(key):
        return _same(value, OWNER_METHODS.get(owner))
    if found[2] != shown:
        return True
    if found[3] == "seed":
        return _same(value, 0)
    rule = link_rule(key)
    return found[3] != "dim" and rule is not None and _same(value, rule.default)


def write_link(url_path: str) -> None:
    """Mirror the view in the browser's URL (only when it changed)."""
    params = link_params(url_path, lecture_mode())
    if st.query_params.to_dict() != params:
        st.query_params.from_dict(params)


#: Whether the sidebar's "Share this view" expander is open (not part of a view's state).
SHARE_OPEN_KEY = "_share_open"


def page_url(browser_url: str, url_path: str) -> str:
    """The address of page ``url_path`` from the browser's address of the current page
    (``st.context.url``, which ends in the page's own path, e.g. ``http://host/maze``)."""
    base = browser_url.split("?")[0].rstrip("/")
    if url_path and base.endswith("/" + url_path):
        base = base[: -len(url_path) - 1]
    return f"{base}/{url_path}" if url_path else f"{base}/"


def share_links(url_path: str) -> None:
    """The link to this view, to copy: as it is, and as a lecture view."""
    path = page_url(st.context.url or "", url_path)
    st.caption("Link to this view (copy with the icon on the right):")
    st.code(f"{path}?{urlencode(link_params(url_path))}", language=None, wrap_lines=True)
    st.caption("Lecture view: the same figures, controls hidden, view locked:")
    st.code(f"{path}?{urlencode(link_params(url_path, lecture=True))}", language=None, wrap_lines=True)


#: Streamlit's widget elements, hidden in a lecture view.
_WIDGETS = ("stSlider", "stSelectbox", "stRadio", "stCheckbox", "stNumberInput", "stMultiSelect",
            "stTextArea", "stTextInput", "stButton", "stDownloadButton", "stFileUploader", "stSelectSlider",
            "stExpander", "stPageLink", "stToggle", "stColorPicker", "stDateInput", "stTimeInput",
            "stSegmentedControl", "stPills", "stFormSubmitButton", "stForm")


def lecture_style() -> None:
    """Hide the sidebar and every control: students see the figures the link shows.

    Also the boxes that hold controls, each in a wrapper of its own (they would show as empty
    boxes): every pop-over (their content is drawn only when open), the expanders with a setting
    inside (not those of text: the maze's, the Studies page's numbers), the tab bar (the
    link's tab stays open) and the captions about controls (:func:`appkit.widgets.control_caption`);
    app.py states the settings in use in one line instead."""
    # settings, not buttons: the Maze page's text box would vanish on opening (its download button)
    widgets_ = ", ".join(f".{w}" for w in _WIDGETS if "Button" not in w and w != "stPageLink")
    hidden = ", ".join([f"div.stElementContainer:has(.{w})" for w in _WIDGETS] +
                       [f"div[data-testid='stLayoutWrapper']:has(> .stExpander :is({widgets_}))",
                        "div.stElementContainer:has(> .stPopover)", ".stPopover",
                        "[data-testid='stTabs'] [role='tablist']", f"div[class*='st-key-{widgets.CONTROL_CAPTION}_']",
                        "section[data-testid='stSidebar']", "[data-testid='stSidebarCollapsedControl']",
                        "[data-testid='stExpandSidebarButton']", "div[data-testid='stToolbar']"])
    st.html(f"<style>{hidden} {{display: none !important;}}</style>")


def mono_style() -> None:
    """Mazes in text boxes line up only in a monospaced font."""
    st.html("<style>.stTextArea textarea {font-family: 'DejaVu Sans Mono', Menlo, Consolas, monospace;"
                " line-height: 1.2;}</style>")


#: The hidden chart's container (Streamlit gives a keyed container the class ``st-key-<key>``).
CHART_CODE_KEY = "chart_code"


def load_chart_code() -> None:
    """An empty chart out of sight, once a session, at the end of a page without charts
    (About, whose map is a picture, and the tour).

    The charts' plotly.js (:mod:`appkit.chart`, 1.5 MB; 0.4-0.5 s with compiling it on this
    2-core machine, 1-2 s for Streamlit's own bundle) is fetched when a chart first arrives in
    a tab.  A tab opened on About or the tour loads it while the reader reads, not after the
    click to the first page with a chart.  It comes last because compiling the bundle holds
    the browser's main thread: ahead of About's picture it delayed the picture by up to 1.5 s
    (measured with Streamlit's bundle).
    """
    if st.session_state.get("_chart_code_sent"):
        return
    st.session_state["_chart_code_sent"] = True
    st.html(f"<style>.st-key-{CHART_CODE_KEY} {{position: absolute; left: -10000px; width: 40px; height: 40px;"
            " overflow: hidden;}</style>")
    with st.container(key=CHART_CODE_KEY):
        chart.plotly_chart(go.Figure(layout=dict(width=40, height=40, margin=dict(l=0, r=0, t=0, b=0))),
                            key="_chart_code_chart", width="content", config={"staticPlot": True})


def show_link_notice() -> None:
    notice = st.session_state.pop("_link_notice", None)
    if notice:
        st.warning(markdown_literal(notice), icon=":material/link_off:")  # it quotes the link's text


def param_widgets(method: rlcore.Method, key: str) -> dict:
    """One widget per hyperparameter, defaults and help from the registry."""
    out = {}
    for p in method.params:
        wkey = views.method_key(key, method.name, p.name)
        if p.choices is not None:
            out[p.name] = st.selectbox(p.name, p.choices, index=p.choices.index(p.default), help=p.help, key=wkey)
        elif p.kind is bool:
            out[p.name] = st.checkbox(p.name, value=bool(p.default), help=p.help, key=wkey)
        elif p.kind is int:
            lo = int(p.low) + (1 if p.low_open else 0) if p.low is not None else None
            hi = int(p.high) if p.high is not None else None
            out[p.name] = int(st.number_input(p.name, min_value=lo, max_value=hi, value=int(p.default), step=1,
                                              help=p.help, key=wkey))
        else:
            lo = float(p.low) if p.low is not None and not p.low_open else None
            hi = float(p.high) if p.high is not None else None
            out[p.name] = float(st.number_input(p.name, min_value=lo, max_value=hi, value=float(p.default),
                                                help=p.help, key=wkey, format="%.4g"))
    return out


@cache.bounded(64 * cache.MB)
def study_data(study_id: str, quick: bool, seed: int) -> dict:
    from rlcore.studies import get_study

    return get_study(study_id).run(quick=quick, seed=seed)
