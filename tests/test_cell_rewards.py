"""A reward per cell (issue 23, the editor's goal value and danger cost): reward lines under a
maze's grid, carried by the maze text, its link token and its settings file; a maze without
them is the maze it always was."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, strategies as st

import rlcore
from rlcore import InputError
from rlcore.maze_edit import changed_cells, pack_maze, paint, resize, split_maze, unpack_maze

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
SMALL = "#####\n#S.G#\n#..X#\n#####"


def test_a_cells_own_reward_is_paid_on_entering_it():
    mdp = rlcore.maze_to_mdp(rlcore.parse_maze(SMALL + "\nreward 1,3 50\nreward 2,3 -25.5"))
    s = {rc: i for i, rc in enumerate(map(tuple, mdp.coords))}
    right = 1
    # by hand: a move succeeds w.p. 0.9 and pays the entered cell's reward
    assert mdp.R[s[(1, 2)], right] == pytest.approx(0.9 * 50)
    assert mdp.R[s[(2, 2)], right] == pytest.approx(0.9 * -25.5)
    assert mdp.R[s[(1, 1)], right] == 0.0
    assert mdp.terminal[s[(1, 3)]] and not mdp.terminal[s[(2, 3)]]
    # V* changes with the goal's value: G worth 50 gives half the optimal values of G worth 100
    v100 = rlcore.state_values(rlcore.maze_to_mdp(rlcore.parse_maze(SMALL.replace("X", "."))), "optimal")
    v50 = rlcore.state_values(rlcore.maze_to_mdp(rlcore.parse_maze(SMALL.replace("X", ".") + "\nreward 1,3 50")),
                              "optimal")
    np.testing.assert_allclose(v50, v100 / 2, rtol=1e-12)


@pytest.mark.parametrize("preset", [p for p in rlcore.PRESETS if rlcore.PRESETS[p].maze is not None])
def test_a_maze_without_reward_lines_is_unchanged(preset):
    maze = rlcore.PRESETS[preset].maze()
    again = rlcore.parse_maze(maze.text)
    assert again.rewards == () and again.rows == maze.rows and again.text == maze.text
    mdp = rlcore.maze_to_mdp(again)
    kinds = rlcore.cell_kinds(again)
    entered = np.where(kinds == "G", 100.0, np.where(kinds == "X", -10.0, 0.0))
    for a, (p, r) in enumerate(zip(mdp.P, mdp.R_sas)):
        moves = p.tocoo()
        paid = r.tocsr()[moves.row, moves.col].A1
        expected = np.where((moves.row != moves.col) & ~mdp.terminal[moves.row], entered[moves.col], 0.0)
        np.testing.assert_array_equal(paid, expected)


def test_an_old_link_token_opens_the_same_maze():
    from appkit import ui
    from golden_views import TWELVE

    token = pack_maze(TWELVE)                  # today's links pack the rows alone
    assert unpack_maze(token) == TWELVE
    link = ui.read_link({"maze": token})
    assert not link.problems and link.values["maze_text_four-room"] == TWELVE


def test_painting_a_goal_with_its_value_writes_a_reward_line_that_links_and_files_carry():
    from appkit import ui
    from rlcore.figure_files import read_settings
    from rlcore.views.reading import environment

    text = paint(SMALL, [(2, 1)], "G", 50.0)
    assert text == SMALL.replace("#..X#", "#G.X#") + "\nreward 2,1 50"
    assert paint(text, [(2, 1)], ".") == SMALL                      # painted over: its reward goes
    assert paint(SMALL, [(2, 1)], "G", 100.0) == SMALL.replace("#..X#", "#G.X#")   # the kind's own: no line
    assert paint(text, [(2, 3)], "X", -3.0).endswith("reward 2,1 50\nreward 2,3 -3")
    assert changed_cells(SMALL, text) == [(2, 1, ".", "G=50")]
    assert split_maze(resize(text, 3, 5))[1] == {}                   # the row is cut off: so is its reward
    link = ui.read_link({"maze": ui.maze_param(text)})
    assert not link.problems and link.values["maze_text_four-room"] == text
    doc = read_settings(json.dumps({"kind": "rlcore view settings", "version": 1, "page": "maze",
                                    "maze": text.split("\n"), "settings": {}}))
    mdp, maze = environment(doc)
    assert maze.rewards == (((2, 1), 50.0),) and mdp.R.max() == pytest.approx(0.9 * 100)


@pytest.mark.parametrize("line, message", [("reward 0,0 5", "a wall"), ("reward 9,9 1", "outside"),
                                           ("reward 1,1 x", "not a reward line"),
                                           ("reward 1,1 2000000", "at most"),
                                           ("reward 1,1 5\nreward 1,1 6", "two reward lines")])
def test_a_bad_reward_line_is_refused_with_a_message(line, message):
    with pytest.raises(InputError, match=message):
        rlcore.parse_maze(SMALL + "\n" + line)


def test_the_editor_paints_a_goal_with_its_value(app_py_runs_first):
    from streamlit.testing.v1 import AppTest

    from appkit import editing

    at = AppTest.from_file(str(ROOT / "app.py"), default_timeout=120)
    at.query_params.update({"env": "two-room-small"})
    at.run()
    at.switch_page("pages/editor.py")
    at.run()
    at.radio(key="edit_kind").set_value("G").run()
    at.slider(key="edit_goal_reward").set_value(40.0).run()
    editing.click(at.session_state, [(1, 1)], "G", at.session_state["edit_goal_reward"])
    at.run()
    assert not at.exception
    choice = at.session_state["env_choice"]
    assert choice.text.endswith("reward 1,1 40")
    maze = rlcore.parse_maze(choice.text)
    assert maze.rewards == (((1, 1), 40.0),)
    assert any("G=40" in c.value for c in at.caption)               # the change list names it


@st.composite
def mazes_with_rewards(draw):
    h, w = draw(st.integers(2, 6)), draw(st.integers(2, 6))
    grid = [[draw(st.sampled_from("#..~X")) for _ in range(w)] for _ in range(h)]
    r, c = draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1))
    grid[r][c] = "G"
    rows = ["".join(row) for row in grid]
    open_cells = [(i, j) for i in range(h) for j in range(w) if rows[i][j] != "#"]
    chosen = draw(st.lists(st.sampled_from(open_cells), unique=True, max_size=4))
    values = draw(st.lists(st.integers(-10**6, 10**6).map(lambda v: v / 100), min_size=len(chosen),
                           max_size=len(chosen)))
    return rows, dict(zip(chosen, values))


@given(mazes_with_rewards())
def test_a_maze_with_reward_lines_round_trips_through_its_text_and_its_link_token(case):
    from rlcore.maze_edit import join_maze

    rows, rewards = case
    text = join_maze(rows, rewards)
    assert split_maze(text) == (rows, rewards)
    assert unpack_maze(pack_maze(text)) == text
    try:
        maze = rlcore.parse_maze(text)
    except InputError as err:                      # a walled-in goal: refused for that reason alone
        assert "walled in" in str(err) or "no free cell" in str(err)
        return
    assert dict(maze.rewards) == rewards and rlcore.parse_maze(maze.text) == maze
