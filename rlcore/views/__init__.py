"""The app's views declared once: each screen's settings, tabs, bounds and defaults.

A view is what a page shows and what a link, a settings file, ``rlcore export`` and the
guided tour name: its settings are :class:`Setting` records (a :class:`rlcore.Param` with
a label and a widget kind), declared here the way a representation declares its
hyperparameters.  The pages draw their widgets from these records (appkit/widgets.py),
the link reader checks a link's values against them, a link carries only the settings
that differ from their defaults, and the tour and ``export`` use the same names and
choices, so a bound or a label changed here changes all of them.

Settings that are not declared here are a method's hyperparameters (declared by the
method itself, :mod:`rlcore.representations.registry`) and a few widgets whose bounds
depend on the environment (the Representations dimension slider), which their widgets check
when drawn; the editor's window is declared with the largest bounds (:data:`DRAWN_RANGES`).

No Streamlit: rlcore knows the views by name, never the app's widgets.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from ..bellman import MAX_SWEEPS as MAX_BELLMAN_SWEEPS, OPERATORS as BELLMAN_OPERATORS
from ..control.collection import ON_GOAL
from ..control.grpi import GRPIConfig
from ..control.lstd import STARTS
from ..control.multitask import EXPLORATION_LENGTH, EXPLORATION_WALKS
from ..control.steps_sweep import FIG_DIMS
from ..environments import MAZE_PRESETS
from ..maze import MAX_CELLS
from ..representations import REGISTRY
from ..representations.pvf import TIE_READINGS
from ..errors import InputError
from ..representations.registry import Param
from ..studies import STUDY_MODULES

#: Largest dimension the app offers (the Representations and Control sliders, their links and
#: ``export``): keeps a rerun interactive on the largest mazes and LSPI's 4 d system small
#: (README, "Size limits").
MAX_APP_DIM = 200
#: Basis functions shown by the Representations page's gallery (and ``export``'s).
GALLERY = 8
#: Largest whole number a number input holds (JavaScript's safe integers): a seed's top.
MAX_WIDGET_INT = 2 ** 53 - 1
#: Control's sample widgets (N walks, T steps) take at most this many.
MAX_WALKS = 10_000


@dataclass(frozen=True)
class Setting(Param):
    """A view's setting: a :class:`Param` (kind, default, bounds, choices, help) with the
    label and the kind of widget that shows it.

    ``widget`` is one of ``slider``, ``select_slider``, ``number``, ``radio``, ``selectbox``,
    ``checkbox``, ``toggle``, ``multiselect``, ``range`` (a slider of two ends, ``[low end, high end]``),
    ``tabs`` (the page's tab bar) or ``state`` (no widget: view state the page keeps, e.g. "a run was
    shown").  ``step`` is a slider's or a number input's step.  A ``multiselect``'s default is a tuple of
    its choices.  ``kind=object`` takes exactly one of ``choices`` of mixed types ("auto" or a number).
    ``env_bounds``: the widget's bounds or options depend on the environment (the page draws it and
    checks them; the declaration bounds what any environment allows); a default of None is then the
    environment's own (e.g. the episodes around the first reward).
    """

    label: str = ""
    widget: str = "number"
    step: float | None = None
    format: str | None = None
    env_bounds: bool = False

    def check(self, value: Any) -> Any:
        """As :meth:`Param.check`; a multiselect's value is a list of distinct choices, a range's a list of
        two ends in order, a mixed choice (``kind=object``) one of the choices with its own type."""
        if value is None and self.default is None and self.env_bounds:
            return None
        if self.widget == "range":
            if not isinstance(value, (list, tuple)) or len(value) != 2:
                raise InputError(f"{self.name} must be two values [first, last], not {value!r:.40}.")
            ends = [Param.check(self, v) for v in value]
            if ends[0] > ends[1]:
                raise InputError(f"{self.name} must be two values [first, last] in order, not {value!r:.40}.")
            return ends
        if self.kind is object:
            if isinstance(value, bool) or not any(type(value) is type(c) and value == c for c in self.choices):
                raise InputError(f"{self.name} must be one of {', '.join(map(str, self.choices))}, not {value!r:.40}.")
            return value
        if self.widget == "multiselect":
            if not isinstance(value, (list, tuple)) or len(set(map(repr, value))) != len(value) \
                    or not all(type(v) is self.kind and v in self.choices for v in value):
                raise InputError(f"{self.name} must be a list of distinct values of {', '.join(map(str, self.choices))}, "
                                 f"not {value!r:.60}.")
            return list(value)
        return super().check(value)


@dataclass(frozen=True)
class View:
    """One screen: its URL path, its page file, the key prefixes of its settings, its settings."""

    path: str
    page: str
    title: str
    prefixes: tuple
    settings: tuple = ()

    def __post_init__(self):
        names = [s.name for s in self.settings]
        assert len(names) == len(set(names)), f"{self.path}: a setting declared twice"
        assert all(n.split("_")[0] in self.prefixes for n in names), f"{self.path}: a setting without its prefix"

    def setting(self, name: str) -> Setting | None:
        return next((s for s in self.settings if s.name == name), None)

    def defaults(self) -> dict:
        return {s.name: s.default for s in self.settings}


def _tabs(name: str, labels: dict) -> Setting:
    choices = tuple(labels.values())
    return Setting(name, choices[0], "the open tab (only it runs)", str, choices=choices, widget="tabs")


def _probability(name: str, default: float, label: str, help: str = "") -> Setting:
    return Setting(name, default, help, float, low=0.0, high=1.0, label=label, widget="slider", step=0.05)


def _seed(name: str, label: str = "seed", help: str = "") -> Setting:
    return Setting(name, 0, help, int, low=0, high=MAX_WIDGET_INT, label=label, step=1)


# ------------------------------------------------------------------ the sidebar's environment
SIDEBAR = View("", "app.py", "Environment", ("env",), (
    Setting("env_own_gamma", True, "0.9 for mazes and graphs (§4.3.1, §5.1); 1 for the open world and "
            "multi-chain (§6.4).", bool, label="Environment's own discount", widget="checkbox"),
    Setting("env_gamma", 0.9, "Must be in (0, 1].", float, low=0.0, high=1.0, low_open=True,
            label="Discount γ", step=0.05),
))

# ------------------------------------------------------------------ Maze & values
#: The value maps' colour scales (:func:`rlcore.plots.value_colour_scale`).
VALUE_SCALES = ("linear", "log", "quantile")
MAZE = View("maze", "pages/maze.py", "Maze & values", ("maze",), (
    Setting("maze_arrows", True, "The greedy action of each cell with respect to the value function shown.",
            bool, label="Greedy-policy arrows", widget="toggle"),
    Setting("maze_value_scale", "log", "log: symmetric log, four decades below the largest value, so the random "
            "policy's diffusion away from the goal shows; quantile: colour by rank. Values below 0 (danger cells) "
            "put the map on a scale centred at 0: blue below, red above.", str, choices=VALUE_SCALES,
            label="Colour scale", widget="radio"),
    # Live stepping (rlcore.bellman): k sweeps of one operator from V = 0, one more per click.
    Setting("maze_live", False, "Policy evaluation or value iteration one sweep at a time, the values written in "
            "the cells.", bool, label="Step live", widget="toggle"),
    Setting("maze_operator", BELLMAN_OPERATORS[0], "Policy evaluation: V <- T_pi V for the random policy (eq. 2.13). "
            "Value iteration: V <- max_a Q (the optimality operator).", str, choices=BELLMAN_OPERATORS,
            label="Operator", widget="radio"),
    Setting("maze_sweeps", 0, "Sweeps applied so far, from V = 0 (type a number to jump there).", int, low=0,
            high=MAX_BELLMAN_SWEEPS, label="Sweeps k", step=1),
))

# ------------------------------------------------------------------ Maze editor
#: The cells the editor paints (the maze format's characters, README "Mazes").
EDITOR_KINDS = ("#", ".", "~", "G", "X", "S")
EDITOR = View("editor", "pages/editor.py", "Maze editor", ("edit", "maze"), (
    Setting("edit_kind", "#", "A maze has one start at most: painting S moves it. G is terminal (its value, +100 unless set), X costs "
            "its cost (10 unless set).",
            str, choices=EDITOR_KINDS, label="Paint", widget="radio"),
    Setting("edit_mouse", "click a cell", "Click: one cell per click. Box: drag over a rectangle of cells to paint "
            "them all.", str, choices=("click a cell", "drag a box"), label="Mouse", widget="radio"),
    Setting("edit_start", "four-room", "A preset maze of the thesis, or a blank room.", str,
            choices=("blank",) + tuple(MAZE_PRESETS), label="Start from", widget="selectbox"),
    Setting("edit_policy", "random", "The exact value function of the random policy or the optimal one.", str,
            choices=("random", "optimal"), label="Values of", widget="radio"),
    # A painted G or X cell's own reward (a reward line of the maze text, rlcore.maze); at the
    # kind's own (+100, -10) none is written, so a maze drawn without them is unchanged.
    Setting("edit_goal_reward", 100.0, "Paid on entering a goal painted now (the episode ends there).", float,
            low=1.0, high=1000.0, label="Goal value", widget="slider", step=1.0),
    Setting("edit_danger_reward", -10.0, "Paid on entering a danger cell painted now (the episode goes on).",
            float, low=-1000.0, high=-1.0, label="Danger cost", widget="slider", step=1.0),
    # The maze's size (the Resize button applies it) and, on a maze over EDIT_WINDOW a side, the
    # drawn window's first row and column; their bounds are the maze's, checked when drawn.
    Setting("edit_rows", 10, "Rows", int, low=1, high=MAX_CELLS, label="rows", step=1),
    Setting("edit_cols", 10, "Columns", int, low=1, high=MAX_CELLS, label="cols", step=1),
    Setting("edit_row0", 0, "", int, low=0, high=MAX_CELLS, label="rows from", widget="slider", step=1),
    Setting("edit_col0", 0, "", int, low=0, high=MAX_CELLS, label="columns from", widget="slider", step=1),
))
#: Declared settings whose widget's range is the page's when drawn, within the declared one: the
#: editor's window (the maze's size less the window), the §5.4 tab's task (the tasks there are).
DRAWN_RANGES = ("edit_row0", "edit_col0", "ctl_mt_task")

# ------------------------------------------------------------------ Representations
REPR_TABS = {"curve": "MSE vs dimension", "pca": "2-D PCA of the features", "gallery": "Basis functions"}
REPRESENTATIONS = View("representations", "pages/representations.py", "Representations",
                       ("rep", "repr", "pca", "curve"), (
    Setting("repr_policy", "random", "Least squares (eq. 4.10) against the exact value function of this policy.",
            str, choices=("random", "optimal"), label="Fit the values of", widget="radio"),
    Setting("repr_value_scale", "log", "log: symmetric log, four decades below the largest value, so the random "
            "policy's diffusion away from the goal shows; quantile: colour by rank. A fit or a V below 0 puts "
            "the value maps on a scale centred at 0 (blue below, red above); errors stay on a linear one.", str, choices=VALUE_SCALES, label="Value colour scale", widget="radio"),
    Setting("repr_compare", False, "Side by side in every tab: fit, MSE curves, PCA and basis functions.", bool,
            label="Compare two methods", widget="toggle"),
    _tabs("repr_tab", REPR_TABS),
    *[Setting(f"repr_{k}_method", method, "", str, choices=tuple(sorted(REGISTRY)), label="Representation",
              widget="selectbox") for k, method in enumerate(("pvf", "node2vec"))],
    Setting("repr_pca_colour", "value", "", str, choices=("value", "room"), label="Colour by", widget="radio"),
    Setting("repr_curve_methods", (), "At their default settings; the representations above are always on the "
            "plot, at the settings chosen there.", str, choices=tuple(m for m in sorted(REGISTRY) if m != "onehot"), label="More representations on the plot",
            widget="multiselect"),
))

# ------------------------------------------------------------------ Control (GRPI)
CONTROL_TABS = {"learn": "Learn a policy (Alg. 1)", "sweep": "Steps vs d (Fig 4.8)",
                "tasks": "Several tasks, one representation (§5.4)"}
#: The §5.4 tab's editing tools (its radio, and the links that set it).
CONTROL_TOOLS = ("goal (+100, ends the episode)", "danger (-10)", "clear")
#: Most tasks the §5.4 tab holds.
MAX_TASKS = 6
_GRPI = GRPIConfig()


def _samples(tab: str, walks: int = _GRPI.num_walks, length: int = _GRPI.walk_length) -> tuple:
    return (Setting(f"{tab}_walks", walks, "Walks of the random policy collected (§4.3.1: 100).", int, low=1,
                    high=MAX_WALKS, label="N walks", step=10),
            Setting(f"{tab}_length", length, "Steps per walk (§4.3.1: 100).", int, low=1, high=MAX_WALKS,
                    label="T steps per walk", step=10))


def _control_settings(methods: tuple) -> tuple:
    return (
        _tabs("ctl_tab", CONTROL_TABS),
        Setting("ctl_method", _GRPI.method, "", str, choices=methods, label="Representation", widget="selectbox"),
        Setting("ctl_mt_method", "state2vec", "§5.4 uses state2vec (state-action embeddings, eq. 5.12).", str,
                choices=methods, label="Representation", widget="selectbox"),
        Setting("ctl_graph", _GRPI.graph, "Estimated: the graph of the collected samples (Alg. 1). True: the maze's.",
                str, choices=("estimated", "true"), label="State graph", widget="radio"),
        Setting("ctl_on_goal", _GRPI.on_goal, "stop: end the walk (Alg. 1: 'terminating earlier'); reset: restart "
                "from a random cell and go on (§4.3.1).", str, choices=ON_GOAL, label="At the goal", widget="radio"),
        Setting("ctl_lspi_start", _GRPI.lspi_start, "uniform: the random policy; zero: weights 0 (action 0 everywhere).",
                str, choices=STARTS, label="LSPI starts from", widget="radio"),
        Setting("ctl_ties", _GRPI.ties, "When lambda_d = lambda_(d+1): keep the solver's d eigenvectors, or take the "
                "whole tied eigenspace (more than d).", str, choices=TIE_READINGS, label="Tie at the cut",
                widget="radio"),
        *_samples("ctl"), _seed("ctl_seed", "Seed", "Same seed, same walks, features and rollouts."),
        *_samples("ctl_fig"), _seed("ctl_fig_seed", "First seed"),
        Setting("ctl_fig_runs", 3, "§4.3.1 averages 20 runs; a few are enough to see the trend here.", int, low=1,
                high=20, label="Runs per point"),
        Setting("ctl_fig_methods", ("pvf", "random"), "", str, choices=methods, label="Representations",
                widget="multiselect"),
        Setting("ctl_fig_dims", (10, 20, 30, 50), "", int, choices=FIG_DIMS, label="Dimensions d",
                widget="multiselect"),
        *_samples("ctl_mt", 50, 200), _seed("ctl_mt_seed", "Seed"),
        Setting("ctl_mt_explore_walks", EXPLORATION_WALKS, "Reward-free random walks the representation learns from "
                "(§5.4: 300).", int, low=1, high=5000, label="Exploration walks"),
        Setting("ctl_mt_explore_length", EXPLORATION_LENGTH, "§5.4: 100.", int, low=1, high=5000,
                label="Exploration walk length"),
        Setting("ctl_mt_tool", CONTROL_TOOLS[0], "", str, choices=CONTROL_TOOLS, label="Tool", widget="radio"),
        Setting("ctl_mt_task", 0, "The task the map edits (one radio option per task).", int, low=0,
                high=MAX_TASKS - 1, label="Task", widget="radio"),
        # Not widgets: the view showed a run, a finished sweep, at its settings (the page redoes them).
        Setting("ctl_shown", False, "", bool, widget="state"),
        Setting("ctl_fig_shown", False, "", bool, widget="state"),
    )


# ------------------------------------------------------------------ Credit assignment
CREDIT_TABS = {"maps": "Open world and mazes (Fig 6.1-6.2)", "chain": "Multi-chain (Fig 6.3-6.6)"}
CREDIT_ENVS = ("open world (Fig 6.1)", "the sidebar's environment")
#: Step-size schedules (thesis §6.4.1, §6.4.2).
CREDIT_SCHEDULES = ("1/√k per episode (thesis §6.4.1)", "constant", "n(s)^-d per visit (thesis §6.4.2)")
CREDIT_VIEWS = ("every step of a window of episodes", "one frame per episode (its end)")
CREDIT_STRIDES = ("auto", 1, 2, 5, 10, 20, 50, 100)
#: Frames per second of the animation's play button.
CREDIT_SPEEDS = (1, 2, 4, 8, 16, 32)
MULTICHAIN_CHAINS = (1, 2, 4, 8, 16, 32, 64, 128)
#: Most episodes one credit run learns from (the page also stops at its time budget).
MAX_CREDIT_EPISODES = 2000
#: Episodes on a maze of at most 1,000 states: enough that the error panel separates ET(λ) from TD(λ)
#: and TD(0) on every preset (measured, bench/bench_credit_errors.py; REPRODUCTION.md, Fig 6.1-6.2).
MAZE_EPISODES = 50


def _schedule(prefix: str, label: str, default: int) -> tuple:
    """A step-size schedule's widgets: its kind, a constant's value, a per-visit exponent."""
    return (Setting(f"{prefix}_kind", CREDIT_SCHEDULES[default], "k is the episode number; n(s) counts visits to the "
                    "state, the current one included.", str, choices=CREDIT_SCHEDULES, label=f"{label} schedule",
                    widget="selectbox"),
            Setting(f"{prefix}_value", 0.1, "", float, low=0.0, high=1.0, label=label, step=0.01, format="%.3f"),
            Setting(f"{prefix}_d", 0.8, "", float, low=0.0, high=1.0, label="exponent d", step=0.05))


def credit_env_default(own_maze: bool) -> str:
    """The Credit page's environment: the open world of Fig 6.1, or the user's own maze once there is one."""
    return CREDIT_ENVS[1] if own_maze else CREDIT_ENVS[0]


def _episodes(name: str, default: int) -> Setting:
    return Setting(name, default, "Learning stops at the page's time budget per run; the page says how many "
                   "episodes fit.", int, low=1, high=MAX_CREDIT_EPISODES, label="episodes", step=10)


def maze_episodes(n_states: int) -> Setting:
    """The Credit page's episodes on a maze: fewer by default on a large one (its episodes are longer)."""
    return replace(CREDIT.setting("cr_n_env"), default=MAZE_EPISODES if n_states <= 1000 else 10)



CREDIT = View("credit", "pages/credit.py", "Credit assignment", ("cr", "mc"), (
    _tabs("cr_tab", CREDIT_TABS),
    Setting("cr_env", CREDIT_ENVS[0], "The open world: the agent moves right or down at random; the bottom-right "
            "cell ends the episode with +1 w.p. 0.2.", str, choices=CREDIT_ENVS, label="Environment",
            widget="radio"),
    _episodes("cr_n", 100),
    # Random-walk episodes in a maze are ~50x longer than in the open world: fewer by default.
    _episodes("cr_n_env", MAZE_EPISODES),
    _seed("cr_seed"),
    *_schedule("cr_alpha", "α", 0),
    # On a maze: random-walk episodes revisit each cell many times, and λ = 0.9's accumulating traces
    # with the open world's 1/√k overshoot (RMSE ~2x TD(0)'s); the per-visit n(s)^-0.8 of §6.4.2 does not.
    *_schedule("cr_maze_alpha", "α", 2),
    Setting("cr_beta_same", True, "", bool, label="β follows α", widget="checkbox"),
    *_schedule("cr_beta", "β", 0),
    Setting("cr_view", CREDIT_VIEWS[0], "Steps: how each reward spreads. Episodes: how the values converge.", str,
            choices=CREDIT_VIEWS, label="Frames", widget="radio"),
    Setting("cr_speed", 8, "The player's opening speed (its own speed buttons change it in the browser, "
            "without a rerun) and the exported GIF's and MP4's.", int, choices=CREDIT_SPEEDS,
            label="speed (frames/s)", widget="select_slider"),
    Setting("cr_window", None, "Episodes whose every step is a frame; it opens around the first reward.", int,
            low=1, high=MAX_CREDIT_EPISODES, label="episodes shown", widget="range", env_bounds=True),
    Setting("cr_stride", "auto", "Rewards and episode ends always get a frame; 'auto' shows every step when "
            "the window's steps fit the animation's frames.", object, choices=CREDIT_STRIDES,
            label="one frame every … steps", widget="select_slider"),
    Setting("cr_state", None, "z(s): how much credit each state receives when a TD error occurs in s — an "
            "estimate of the discounted, λ-weighted visits of its predecessors.", int, low=0, high=MAX_WIDGET_INT,
            label="State", widget="selectbox", env_bounds=True),
    _probability("cr_lam", 0.9, "λ"),
    _probability("cr_eta", 0.0, "η (ET only; η = 1 is TD(λ))"),
    _probability("mc_lam", 0.9, "λ"),
    _probability("mc_eta", 0.0, "η (ET)"),
    Setting("mc_m", 8, "", int, choices=MULTICHAIN_CHAINS, label="chains m", widget="select_slider"),
    Setting("mc_n", 4, "", int, low=1, high=32, label="chain length n"),
    *_schedule("mc_alpha", "α", 2),
    Setting("mc_k", 256, "", int, low=1, high=2048, label="episodes"),
    Setting("mc_seeds", 5, "", int, low=1, high=20, label="seeds"),
))

# ------------------------------------------------------------------ Studies, deep traces, tour
def thesis_order(study_id: str) -> tuple:
    """fig4.4 < tab4.1 < fig4.6 < ... < fig6.6 < figA.1 < studies of our own design."""
    import re

    found = re.fullmatch(r"(?:fig|tab)([0-9A-Z]+)\.(\d+)", study_id)
    if not found:
        return (99, 0, study_id)
    chapter = int(found[1]) if found[1].isdigit() else 50
    return (chapter, int(found[2]), study_id)


#: Every study's id in the thesis's order (the Studies page's list; the first is its default).
STUDY_IDS = tuple(sorted(STUDY_MODULES, key=thesis_order))

STUDIES = View("studies", "pages/studies.py", "Studies", ("study", "st"), (
    Setting("study_id", STUDY_IDS[0], "", str, choices=STUDY_IDS, label="Study", widget="selectbox"),
    Setting("study_quick", True, "Fewer seeds, walks and dimensions: the same study, smaller.", bool,
            label="Quick settings", widget="toggle"),
    _seed("study_seed", "Root seed"),
))
DEEP = View("deep", "pages/deep.py", "Deep traces", ("deep",))
TOUR = View("tour", "pages/tour.py", "Guided tour", ("tour",))


CONTROL = View("control", "pages/control.py", "Control (GRPI)", ("ctl",), _control_settings(tuple(sorted(REGISTRY))))
#: Every view by its URL path (the sidebar's is ``""``: its settings belong to every view).
VIEWS = {v.path: v for v in (SIDEBAR, MAZE, EDITOR, REPRESENTATIONS, CONTROL, CREDIT, STUDIES, DEEP, TOUR)}
#: Every declared setting by name (names are unique across views: a prefix is one view's).
SETTINGS = {s.name: s for v in VIEWS.values() for s in v.settings}
assert len(SETTINGS) == sum(len(v.settings) for v in VIEWS.values()), "a setting declared in two views"


def method_key(owner: str, method: str, name: str) -> str:
    """The session key (and link setting) of method ``method``'s setting ``name`` (a hyperparameter,
    ``dim`` or ``seed``) as ``owner`` shows it: ``repr_0`` / ``repr_1`` (the Representations page's
    two), ``ctl`` / ``ctl_mt`` (Control's run and §5.4's tasks); e.g. ``repr_0_pvf_dim``."""
    return f"{owner}_{method}_{name}"


def dimension_top(mdp, method, params: dict) -> int:
    """The largest dimension the app offers for ``method`` on ``mdp``: the method's own largest
    (``max_dim``, which may raise InputError) within :data:`MAX_APP_DIM`, and at least its smallest."""
    return max(min(method.max_dim(mdp, params), MAX_APP_DIM), method.min_dim)


def default_dim(method, top: int, preferred: int) -> int:
    """The dimension a slider opens on: ``preferred`` on the method's step, within ``[min_dim, top]``."""
    return min(max(preferred - preferred % method.dim_step, method.min_dim), top)


def pipeline(path: str):
    """The module that computes and draws the figures of the view at ``path`` (``rlcore.views.maze``,
    ``...credit`` ...), imported when first asked for: the declarations stay light to import."""
    import importlib

    if path not in VIEWS or not path:
        raise KeyError(path)
    return importlib.import_module(f"{__name__}.{path}")


def view_of_page(page: str) -> View:
    """The view a page file shows (``pages/credit.py`` -> :data:`CREDIT`)."""
    return next(v for v in VIEWS.values() if v.page == page)
