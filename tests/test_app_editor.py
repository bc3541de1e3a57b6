"""The maze editor: its edits (as a click leaves them) reach every page; the edit functions."""

from pathlib import Path

import numpy as np
import pytest
from streamlit.testing.v1 import AppTest

import rlcore
from appkit import editing
from rlcore import InputError
from rlcore.maze_edit import changed_cells, grid_rows, paint, resize, value_change
from charts import charts

pytestmark = pytest.mark.usefixtures("app_py_runs_first")
APP = str(Path(__file__).resolve().parent.parent / "app.py")
PAGES = ["pages/maze.py", "pages/representations.py", "pages/credit.py", "pages/studies.py", "pages/tour.py"]
TWO = rlcore.PRESETS["two-room-small"].maze().text


def editor(preset: str = "two-room-small") -> AppTest:
    at = AppTest.from_file(APP, default_timeout=120)
    at.query_params["env"] = preset
    at.run()
    at.switch_page("pages/editor.py")
    at.run()
    assert not at.exception and not at.error
    return at


def test_paint_sets_cells_and_keeps_one_start():
    text = paint(TWO, [(1, 1), (2, 2)], "#")
    rows = grid_rows(text)
    assert rows[1][1] == rows[2][2] == "#"
    assert [(r, c) for r, c, _, _ in changed_cells(TWO, text)] == [(1, 1), (2, 2)]
    once = paint(TWO, [(1, 1)], "S")
    twice = paint(once, [(2, 2)], "S")
    assert sum(row.count("S") for row in grid_rows(twice)) == 1 and grid_rows(twice)[2][2] == "S"
    with pytest.raises(InputError):
        paint(TWO, [(1, 1)], "?")


def test_resize_keeps_the_surrounding_wall():
    grown = grid_rows(resize(TWO, 9, 12))
    assert len(grown) == 9 and all(len(r) == 12 for r in grown)
    assert set(grown[0] + grown[-1] + "".join(r[0] + r[-1] for r in grown)) == {"#"}
    assert rlcore.parse_maze("\n".join(grown))  # still a valid maze: the goal and its room kept
    with pytest.raises(InputError):
        resize(TWO, 200, 200)


def test_value_change_is_zero_when_nothing_changed_and_nan_on_new_cells():
    maze = rlcore.parse_maze(TWO)
    v = rlcore.random_policy_values(rlcore.maze_to_mdp(maze))
    assert np.allclose(value_change(maze, v, maze, v), 0.0)
    wall = next((r, c) for r, row in enumerate(maze.rows[1:-1], 1) for c, ch in enumerate(row) if ch == "#")
    opened = rlcore.parse_maze(paint(TWO, [wall], "."))
    v2 = rlcore.random_policy_values(rlcore.maze_to_mdp(opened))
    delta = value_change(maze, v, opened, v2)
    assert np.isnan(delta[opened.cells().index(wall)]) and np.isfinite(delta).sum() == len(maze.cells())


def test_the_editor_page_runs_on_every_maze_preset_and_on_a_graph():
    for preset in list(rlcore.MAZE_PRESETS) + ["tree"]:
        at = editor(preset)
        assert charts(at), preset


def test_a_click_edit_reaches_every_page():
    at = editor()
    v_before = rlcore.random_policy_values(rlcore.load_env("two-room-small"))
    # What the chart's on_select callback does with a click on cell (1, 2).
    selection = {"points": [{"x": 2, "y": 1, "curve_number": 1, "point_index": 10}], "box": [], "lasso": []}
    cells = editing.cells_from_selection(selection)
    assert cells == [(1, 2)]
    at.session_state["edit_kind"] = "X"
    assert editing.click(at.session_state, cells, "X")
    at.run()
    assert not at.exception and not at.error
    edited = paint(TWO, [(1, 2)], "X")
    assert at.session_state["env_choice"].text == edited
    assert any("(1,2) `.`→`X`" in c.value for c in at.caption)  # the change is listed under its map
    mdp = rlcore.maze_to_mdp(rlcore.parse_maze(edited))
    v = rlcore.random_policy_values(mdp)
    assert v.min() < v_before.min()  # a danger cell lowers the values around it
    for page in PAGES:
        at.switch_page(page)
        at.run()
        assert not at.exception and not at.error, page
        assert at.session_state["env_choice"].text == edited, page
    at.switch_page("pages/maze.py")
    at.run()
    assert at.title[0].value == "Maze & values — drawn maze"
    assert f"min {v.min():.3g}" in " ".join(c.value for c in at.caption)


def test_difficult_cells_are_listed_as_code_not_as_markdown_strikethrough():
    at = editor()
    assert editing.click(at.session_state, [(1, 1), (1, 2)], "~")
    at.run()
    listed = next(c.value for c in at.caption if c.value.startswith("Last change"))
    assert "(1,1) `.`→`~`, (1,2) `.`→`~`" in listed, listed


def test_undo_and_redo():
    at = editor()
    editing.click(at.session_state, [(1, 1)], "#")
    at.run()
    editing.click(at.session_state, [(1, 2)], "#")
    at.run()
    assert grid_rows(at.session_state["env_choice"].text)[1][:3] == "###"
    at.button(key="edit_undo_go").click().run()
    assert grid_rows(at.session_state["env_choice"].text)[1][2] != "#"
    at.button(key="edit_undo_go").click().run()
    assert at.session_state["env_choice"].text == TWO
    at.button(key="edit_redo_go").click().run()
    assert grid_rows(at.session_state["env_choice"].text)[1][1] == "#"
    assert not at.exception


def test_resize_and_load_buttons_and_an_invalid_drawing_is_an_error():
    at = editor()
    at.number_input(key="edit_cols").set_value(12)
    at.button(key="edit_resize_go").click().run()
    assert not at.exception
    assert grid_rows(at.session_state["env_choice"].text)[0] == "#" * 12
    goal = next((r, c) for r, row in enumerate(grid_rows(TWO)) for c, ch in enumerate(row) if ch == "G")
    editing.click(at.session_state, [(goal[0], goal[1])], ".")  # no goal left
    at.run()
    assert not at.exception and any("no goal" in e.value for e in at.error)
    at.selectbox(key="edit_start").set_value("four-room")
    at.button(key="edit_load_go").click().run()
    assert not at.exception and not at.error
    assert at.session_state["env_choice"].text == rlcore.PRESETS["four-room"].maze().text


def test_a_large_maze_is_drawn_and_clicked_a_window_at_a_time():
    from appkit.editing import EDIT_WINDOW

    at = editor("three-room")                                  # 50 x 100 cells
    h, w = rlcore.PRESETS["three-room"].maze().shape
    sliders = {s.key: s for s in at.slider}
    assert sliders["edit_row0"].max == h - EDIT_WINDOW and sliders["edit_col0"].max == w - EDIT_WINDOW
    sliders["edit_row0"].set_value(7)
    sliders["edit_col0"].set_value(55)
    at.run()
    assert not at.exception and not at.error
    grid = next(c for c in charts(at) if "click" in c.spec)
    cells, click = grid.figure["data"]
    xs, ys = np.asarray(click["x"]), np.asarray(click["y"])
    if isinstance(click["x"], dict):                           # plotly's typed arrays
        from rlcore.figure_files import _array

        xs, ys = _array(click["x"]), _array(click["y"])
    assert xs.size == EDIT_WINDOW ** 2 and (xs.min(), xs.max()) == (55, 55 + EDIT_WINDOW - 1)
    assert (ys.min(), ys.max()) == (7, 7 + EDIT_WINDOW - 1) and (cells["x0"], cells["y0"]) == (55, 7)
    # a click on the window's cell (row 10, col 60) paints that cell of the whole maze
    rows = rlcore.PRESETS["three-room"].maze().text.splitlines()
    assert rows[10][60] == "."
    assert editing.click(at.session_state, editing.cells_from_selection(
        {"points": [{"x": 60, "y": 10, "curve_number": 1}]}), "X")
    at.run()
    assert not at.exception and not at.error
    assert at.session_state["env_choice"].text.splitlines()[10][60] == "X"
    assert any("rows 7–46, columns 55–94" in c.value for c in at.caption)


def test_a_drawn_maze_is_the_credit_pages_environment_and_survives_the_tour():
    """The session's environment belongs to every page: Credit opens on a drawn maze, and the guided
    tour, which sets each step's preset, gives the drawn maze and the settings back when it ends."""
    from rlcore import views

    at = editor()
    assert editing.click(at.session_state, [(1, 2)], "X")
    at.run()
    edited = paint(TWO, [(1, 2)], "X")
    at.switch_page("pages/representations.py")
    at.run()
    at.radio(key="repr_policy").set_value("optimal").run()
    at.switch_page("pages/credit.py")
    at.run()
    assert not at.exception and not at.error
    assert at.radio(key="cr_env").value == views.CREDIT_ENVS[1]
    assert at.session_state["env_choice"].text == edited
    # the maze's episodes, not the open world's
    assert at.number_input(key="cr_n_env").value == views.MAZE_EPISODES != views.CREDIT.setting("cr_n").default

    at.switch_page("pages/tour.py")
    at.run()
    at.button(key="tour_0").click().run()                         # the tour's first step: a preset
    assert not at.exception
    assert at.session_state["env_choice"].preset is not None
    at.button(key="tour_end").click().run()
    assert not at.exception and not at.error
    assert at.session_state["env_choice"].text == edited
    assert at.session_state["repr_policy"] == "optimal"
    assert at.session_state["cr_env"] == views.CREDIT_ENVS[1]


def test_the_editors_blank_start_is_a_room_without_interior_walls():
    at = editor("four-room")
    at.selectbox(key="edit_start").set_value("blank")
    at.button(key="edit_load_go").click().run()
    assert not at.exception and not at.error
    rows = grid_rows(at.session_state["env_choice"].text)
    assert all(ch != "#" for row in rows[1:-1] for ch in row[1:-1])
    assert at.session_state["env_choice"].text != rlcore.PRESETS["four-room"].maze().text
    at.switch_page("pages/maze.py")
    at.run()
    assert not at.exception and not at.error
    assert at.session_state["env_choice"].text == "\n".join(rows)
