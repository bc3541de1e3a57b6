"""The maze editor's state changes, on any session-state mapping (the app's, or a test's).

The editor page calls these from widget callbacks, which run before the script body,
so they may set the sidebar's widgets (its source and its drawn maze).
"""

from appkit import ui
from rlcore.maze_edit import paint

UNDO_DEPTH = 50
#: Most cells a side the editor draws at once: each cell is a marker (clicks and boxes need
#: one), and plotly.js draws every marker as its own SVG element (~0.1 ms apiece); cells of a
#: larger maze would also be too small to click.  A larger maze is edited a window at a time.
EDIT_WINDOW = 40


def _get(ss, key, default=None):
    return ss[key] if key in ss else default


def current_text(ss) -> str:
    """The maze being edited: the sidebar's drawn or uploaded one, or its preset's layout."""
    choice = _get(ss, "env_choice") or ui.EnvChoice("four-room")
    if choice.preset is None:
        return choice.text or ""
    return ui.preset_text(choice.preset)


def set_maze(ss, text: str, record: bool = True) -> None:
    """Make ``text`` the sidebar's drawn maze; ``record`` keeps the old one for undo."""
    before = current_text(ss)
    if record:
        ss["editor_undo"] = (_get(ss, "editor_undo", []) + [before])[-UNDO_DEPTH:]
        ss["editor_redo"] = []
    ss["editor_before"], ss["editor_after"] = before, text
    ss["env_source"] = "Draw / edit"
    ss[ui.draft_key(_get(ss, "env_preset", "four-room"))] = text
    choice = ui.EnvChoice(None, text=text, name="drawn maze", gamma=_get(ss, "env_choice").gamma
                          if _get(ss, "env_choice") else None)
    ui.follow_own_maze(ss, choice)
    ss["env_choice"] = choice
    ss["editor_chart"] = _get(ss, "editor_chart", 0) + 1  # a fresh chart: no stale selection


def cells_from_selection(selection: dict) -> list[tuple[int, int]]:
    """``(row, col)`` of the cell markers (the figure's trace 1) a click or a box selected."""
    return [(int(round(p["y"])), int(round(p["x"]))) for p in (selection or {}).get("points", [])
            if p.get("curve_number") == 1 and "x" in p and "y" in p]


def click(ss, cells, kind: str, reward: float | None = None) -> bool:
    """Paint ``cells`` with ``kind`` (a goal or danger cell with its own ``reward``, :func:`rlcore.paint`);
    True when the maze changed (InputError on a bad kind)."""
    before = current_text(ss)
    text = paint(before, cells, kind, reward)
    if text == before:
        return False
    set_maze(ss, text)
    return True


def undo(ss) -> None:
    if _get(ss, "editor_undo"):
        *rest, last = ss["editor_undo"]
        ss["editor_undo"] = rest
        ss["editor_redo"] = _get(ss, "editor_redo", []) + [current_text(ss)]
        set_maze(ss, last, record=False)


def redo(ss) -> None:
    if _get(ss, "editor_redo"):
        *rest, last = ss["editor_redo"]
        ss["editor_redo"] = rest
        ss["editor_undo"] = _get(ss, "editor_undo", []) + [current_text(ss)]
        set_maze(ss, last, record=False)
