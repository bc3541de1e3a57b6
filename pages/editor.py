"""Maze editor: click or drag on the grid to draw; every page then uses the edited maze."""

import functools

import numpy as np
import plotly.graph_objects as go
import streamlit as st

import rlcore
from appkit import chart, downloads, editing, tour_banner, ui, widgets
from appkit.editing import EDIT_WINDOW
from rlcore import InputError, plots
from rlcore.maze_edit import KIND_REWARDS, changed_cells, grid_rows, resize, split_maze, value_change
from rlcore.views import EDITOR

ui.require_app()
tour_banner.show("pages/editor.py")

#: The palette: cell character, label, colour on the grid.
KINDS = {"#": ("wall", "#3b3b3b"), ".": ("free", "#f4f4f4"), "~": ("difficult access", "#9fd3ff"),
         "G": ("goal", "#ffd700"), "X": ("danger", "#ff5a5a"), "S": ("start", "#7bd389")}
CODES = {ch: i for i, ch in enumerate(KINDS)}


def editor_figure(rows: list[str], box: bool = False, origin: tuple[int, int] = (0, 0),
                  window: int = EDIT_WINDOW, rewards: dict | None = None) -> go.Figure:
    """The maze's cells from ``origin = (row, col)``, at most ``window`` a side, coloured,
    with an invisible marker per cell for clicks and boxes (plotly heatmaps report no
    selections; markers do), at the cells' own coordinates in the whole maze.  ``box``: a
    drag selects a box of cells; otherwise a drag does nothing, so that a click selects one
    cell (in plotly's box mode a click only clears the selection).  A cell with its own reward
    (``rewards``) shows it under its letter."""
    r0, c0 = origin
    shown = [row[c0:c0 + window] for row in rows[r0:r0 + window]]
    h, w = len(shown), len(shown[0])
    z = np.array([[CODES[ch] for ch in row] for row in shown])
    n = len(KINDS)
    scale = [[edge / n, colour] for k, (_, colour) in enumerate(KINDS.values()) for edge in (k, k + 1)]
    own = rewards or {}
    text = [[(ch if ch in "GXS~" else "") + (f"<br>{own[(r0 + i, c0 + j)]:g}" if (r0 + i, c0 + j) in own else "")
             for j, ch in enumerate(row)] for i, row in enumerate(shown)]
    rr, cc = np.divmod(np.arange(h * w), w)
    fig = go.Figure([
        go.Heatmap(z=z, x0=c0, y0=r0, zmin=-0.5, zmax=n - 0.5, colorscale=scale, showscale=False, text=text,
                   texttemplate="%{text}", textfont=dict(size=14 if max(h, w) <= 30 else 8),
                   xgap=1, ygap=1, hoverinfo="skip", name="cells"),
        go.Scatter(x=cc + c0, y=rr + r0, mode="markers", marker=dict(symbol="square", size=6, opacity=0.01),
                   hovertemplate="row %{y}, col %{x}<extra></extra>", showlegend=False, name="click"),
    ])
    side = min(640, max(320, 28 * max(h, w)))
    fig.update_layout(height=side if h >= w else max(240, int(side * h / w) + 40), dragmode="select" if box else False,
                      hovermode="closest", margin=dict(l=10, r=10, t=plots.TOOLBAR_PX, b=10),   # the toolbar: a row of its own
                      plot_bgcolor=plots.MAP_BACKGROUND)
    fig.update_xaxes(visible=False, range=[c0 - 0.5, c0 + w - 0.5], constrain="domain")
    fig.update_yaxes(visible=False, range=[r0 + h - 0.5, r0 - 0.5], scaleanchor="x", constrain="domain")
    return fig


def window_origin(h: int, w: int) -> tuple[int, int]:
    """Where the drawn window of a maze larger than :data:`EDIT_WINDOW` starts (its sliders)."""
    origin = []
    for size, key in ((h, "edit_row0"), (w, "edit_col0")):
        if size <= EDIT_WINDOW:
            origin.append(0)
            continue
        decl, last = EDITOR.setting(key), size - EDIT_WINDOW    # declared; the top is this maze's
        if not 0 <= st.session_state.get(key, decl.default) <= last:   # a smaller maze since the slider was set
            st.session_state[key] = decl.default
        origin.append(int(st.slider(f"{decl.label} (of {size})", 0, last, key=key, step=1,
                                    help=f"The editor draws {EDIT_WINDOW} x {EDIT_WINDOW} cells at a time.")))
    return origin[0], origin[1]


def on_select(chart_key: str) -> None:
    """Paint the clicked or boxed cells with the palette's kind."""
    cells = editing.cells_from_selection(chart.selection(chart_key))
    if cells:
        kind = st.session_state.get("edit_kind", "#")
        try:
            editing.click(st.session_state, cells, kind, own_reward(kind))
        except InputError as err:
            st.session_state["editor_error"] = str(err)


def own_reward(kind: str) -> float | None:
    """The reward the palette gives a painted goal or danger cell (its slider), None for other kinds."""
    name = {"G": "edit_goal_reward", "X": "edit_danger_reward"}.get(kind)
    return None if name is None else float(st.session_state.get(name, KIND_REWARDS[kind]))


def load_preset() -> None:
    name = st.session_state.get("edit_start", "four-room")
    if name == "blank":                 # not a preset: the sidebar keeps its own, the drawn maze is the room
        editing.set_maze(st.session_state, ui.BLANK_MAZE)
        return
    st.session_state["env_preset"] = name
    editing.set_maze(st.session_state, ui.preset_text(name))


def do_resize() -> None:
    ss = st.session_state
    try:
        editing.set_maze(ss, resize(editing.current_text(ss), int(ss["edit_rows"]), int(ss["edit_cols"])))
    except InputError as err:
        ss["editor_error"] = str(err)


def upload() -> None:
    ss = st.session_state
    file = ss.get("edit_upload")
    if file is None:
        return
    raw = file.getvalue()
    if len(raw) > ui.MAX_UPLOAD_BYTES:
        ss["editor_error"] = f"The file is larger than {ui.MAX_UPLOAD_BYTES // 1000} kB."
        return
    try:
        editing.set_maze(ss, "\n".join(grid_rows(raw.decode("utf-8", errors="replace"))))
    except InputError as err:
        ss["editor_error"] = str(err)


st.title("Maze editor")
lecture = ui.lecture_mode()
text = editing.current_text(st.session_state)
try:
    rows, rewards = split_maze(text)
except InputError as err:
    st.error(f"{err} Fix the text in the sidebar or start from a preset below.")
    rows = None

ss = st.session_state
if rows is not None and ss.get("editor_shape") != (len(rows), len(rows[0])):
    ss["editor_shape"] = ss["edit_rows"], ss["edit_cols"] = len(rows), len(rows[0])
for name in ("edit_kind", "edit_start", "edit_policy", "edit_goal_reward", "edit_danger_reward"):
    # read by the callbacks before the widgets are drawn
    ss.setdefault(name, EDITOR.setting(name).default)

st.markdown("Pick a kind of cell, then **click** a cell, or choose *drag a box* and drag over several, to paint. "
            "Every page uses the maze drawn here; the text box in the sidebar takes a pasted maze.")
paint_col, mouse_col = st.columns([3, 1])
with paint_col:
    widgets.setting(EDITOR, "edit_kind", format_func=lambda ch: f"{ch}  {KINDS[ch][0]}")
with mouse_col:
    widgets.setting(EDITOR, "edit_mouse")
if ss["edit_kind"] in KIND_REWARDS:       # the painted cell's own reward (REINFORCEjs's reward slider)
    name = "edit_goal_reward" if ss["edit_kind"] == "G" else "edit_danger_reward"
    widgets.setting(EDITOR, name)
    widgets.control_caption("Cells painted now pay this on entering them; the maze text keeps it as a line "
                            f"'reward row,col value' under the grid ({KIND_REWARDS[ss['edit_kind']]:g} writes none).")
tools = st.columns([2, 1, 1, 1, 1, 1, 1])
with tools[0]:
    widgets.setting(EDITOR, "edit_start", label_visibility="collapsed")
with tools[1]:
    st.button("Load", key="edit_load_go", on_click=load_preset, width="stretch",
              help="Replace the maze by the chosen preset (undo brings it back).")
with tools[2]:
    st.button("Undo", key="edit_undo_go", on_click=editing.undo, args=(ss,), disabled=not ss.get("editor_undo"),
              icon=":material/undo:", width="stretch")
with tools[3]:
    st.button("Redo", key="edit_redo_go", on_click=editing.redo, args=(ss,), disabled=not ss.get("editor_redo"),
              icon=":material/redo:", width="stretch")
with tools[4]:
    widgets.setting(EDITOR, "edit_rows", label_visibility="collapsed")
with tools[5]:
    widgets.setting(EDITOR, "edit_cols", label_visibility="collapsed")
with tools[6]:
    st.button("Resize", key="edit_resize_go", on_click=do_resize, disabled=rows is None, width="stretch",
              help=f"Rows x columns (at most {rlcore.MAX_CELLS:,} cells); cells are added or cut at the bottom and "
                   "right, and a surrounding wall stays around the maze.")

error = ss.pop("editor_error", None)
if error:
    st.error(error)
if rows is None:
    st.stop()

chart_key = f"edit_grid_{ss.get('editor_chart', 0)}"
left, right = st.columns([3, 2])
with left:
    h, w = len(rows), len(rows[0])
    walls = f"{h} x {w} cells · {sum(row.count('#') for row in rows)} walls"
    if max(h, w) > EDIT_WINDOW:
        r0, c0 = window_origin(h, w)
        st.caption(f"{walls} · drawn here: rows {r0}–{min(h, r0 + EDIT_WINDOW) - 1}, "
                   f"columns {c0}–{min(w, c0 + EDIT_WINDOW) - 1} (the map on the right shows the whole maze)")
    else:
        r0 = c0 = 0
        st.caption(walls)
    if lecture:
        chart.plotly_chart(editor_figure(rows, origin=(r0, c0), rewards=rewards), key=chart_key)
    else:
        chart.plotly_chart(editor_figure(rows, box=ss["edit_mouse"] == "drag a box", origin=(r0, c0),
                                         rewards=rewards),
                            key=chart_key, on_select=functools.partial(on_select, chart_key),
                            selection_mode=("points", "box"))
    down, up = st.columns(2)
    with down:
        st.download_button("Download maze file", "\n".join(grid_rows(text)) + "\n", file_name="maze.txt",
                           key="edit_download_go", icon=":material/download:")
    with up:
        st.file_uploader("Upload a maze file", type=["txt"], key="edit_upload", on_change=upload,
                         label_visibility="collapsed", max_upload_size=1, help=ui.UPLOAD_HELP)

with right:
    policy = widgets.setting(EDITOR, "edit_policy")
    choice = ss.get("env_choice")
    try:
        maze = rlcore.parse_maze(text, "drawn maze")
        mdp, _ = ui.load(choice)
    except InputError as err:
        st.error(str(err))
        st.stop()
    v = ui.values(choice, policy)
    downloads.chart(plots.editor_value_map(mdp, v, policy, st.session_state.get("maze_value_scale", "log"),
                                         kinds=ui.kinds(choice)), key="edit_values", page="editor")
    before, after = ss.get("editor_before"), ss.get("editor_after")
    if before is not None and after == text and before != text:
        changes = changed_cells(before, text)
        # cell characters as code: in markdown two "~" (difficult cells) strike the text between them through
        listed = ", ".join(f"({r},{c}) `{a}`→`{b}`" for r, c, a, b in changes[:8])
        more = f" and {len(changes) - 8} more" if len(changes) > 8 else ""
        try:
            old = rlcore.parse_maze(before, "before")
            old_choice = ui.EnvChoice(None, text=before, name="drawn maze", gamma=choice.gamma)
            delta = value_change(old, ui.values(old_choice, policy), maze, v)
        except InputError:
            st.caption(f"Last change: {listed}{more}. The maze before it was not a valid environment.")
        else:
            span = float(np.nanmax(np.abs(delta))) if np.isfinite(delta).any() else 0.0
            moved = [s for s, cell in enumerate(maze.cells()) if cell in {(r, c) for r, c, _, _ in changes}]
            downloads.chart(plots.state_map(mdp, delta, "change of the values since the last edit",
                                          kinds=ui.kinds(choice), colourscale=plots.DIVERGING, zmid=0.0,
                                          zrange=(-span or -1.0, span or 1.0), highlight=moved, height=330),
                          key="edit_delta", page="editor")
            st.caption(f"Last change: {listed}{more}. Largest change of a value: {span:.3g} "
                       "(cells that were walls before have no change to show).")
    else:
        st.caption("Draw something: the change of the values since the last edit appears here.")
