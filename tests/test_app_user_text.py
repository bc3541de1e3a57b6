"""Issue 26 in the app (AppTest): text from a user is shown as text, a settings file's maze is
checked like every other door's, and a damaged stored deep run gives a message on the page."""

import json
from pathlib import Path

import pytest
from streamlit.testing.v1 import AppTest

from rlcore.text import markdown_literal

pytestmark = pytest.mark.usefixtures("app_py_runs_first")
ROOT = Path(__file__).resolve().parent.parent
APP = str(ROOT / "app.py")
DRAWN = "#######\n#..#..#\n#.~#X.#\n#.....#\n#S...G#\n#######"
HOSTILE_NAME = "![p](http://127.0.0.1:8765/pixel.png) [link](http://x.org) :red[x] <b>b</b> $x$"


def maze_page() -> AppTest:
    at = AppTest.from_file(APP, default_timeout=120)
    at.run()
    at.switch_page("pages/maze.py")
    at.run()
    assert not at.exception
    return at


def settings_doc(maze=None, settings=None) -> bytes:
    doc = {"kind": "rlcore view settings", "version": 1, "page": "maze", "settings": settings or {}}
    doc |= {"maze": maze} if maze is not None else {"env": "two-room"}
    return json.dumps(doc, ensure_ascii=False).encode("utf-8")


@pytest.mark.parametrize("page, title", [("pages/maze.py", "Maze & values"),
                                         ("pages/representations.py", "Representations"),
                                         ("pages/control.py", "Control with GRPI")])
def test_an_uploaded_mazes_name_is_shown_literally_in_the_title(page, title):
    at = AppTest.from_file(APP, default_timeout=120)
    at.session_state["env_source"] = "Upload"
    at.run()
    at.file_uploader(key="maze_upload").upload(HOSTILE_NAME + ".txt", DRAWN.encode(), "text/plain").run()
    at.switch_page(page)
    at.run()
    assert not at.exception and not at.error, [e.value for e in at.error]
    assert at.title[0].value == f"{title} — {markdown_literal(HOSTILE_NAME)}"
    assert "](" not in at.title[0].value and "<b>" not in at.title[0].value


@pytest.mark.parametrize("rows, why", [
    (["#####", "#.G.é", "#####"], "unknown character 'é'"),                 # the file
    (["#####", "#.G.\x1b", "#####"], "unknown character '\\x1b'"),          # a control character
    (["#####", "#.G![p](http://127.0.0.1:8765/pixel.png)", "#####"], "rows must have equal length"),
    (["#![p]", "#.G.#", "#####"], "unknown character '!'"),
])
def test_a_settings_file_with_a_bad_maze_cell_gets_a_message(rows, why):
    at = maze_page()
    at.file_uploader(key="_export_upload_maze_random").upload("view.json", settings_doc(rows),
                                                               "application/json").run()
    assert not at.exception
    notices = [w.value for w in at.warning]
    assert any("The settings file could not be opened" in n and markdown_literal(why) in n for n in notices), notices
    assert at.title[0].value == "Maze & values — four-room"                  # the view is unchanged


def test_a_settings_files_hostile_names_are_quoted_literally():
    at = maze_page()
    at.file_uploader(key="_export_upload_maze_random").upload(
        "view.json", settings_doc(settings={"![p](http://127.0.0.1:8765/pixel.png)": 1}), "application/json").run()
    assert not at.exception
    notices = [w.value for w in at.warning if "could not be opened" in w.value]
    assert notices and all("](" not in n for n in notices)
    assert markdown_literal("unknown setting '![p](http://127.0.0.1:8765/pixel.png)'") in notices[0]


def test_a_truncated_stored_deep_run_gives_a_message_on_the_page(tmp_path, monkeypatch):
    pytest.importorskip("jax")
    from charts import charts
    from rlcore.studies import ch6_deep

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    mine = ch6_deep.results_dir() / ch6_deep.STORED
    text = (ch6_deep.DATA_DIR / ch6_deep.STORED).read_text()
    mine.write_text(text[: len(text) // 2])
    at = AppTest.from_file(str(ROOT / "pages" / "deep.py"), default_timeout=180)
    at.run()
    assert not at.exception
    assert [e.value for e in at.error] == [markdown_literal(
        f"The stored deep run {mine} cannot be shown: it is not JSON (cut short?). Remove it, or run "
        "python -m rlcore reproduce again.")]
    assert not charts(at)                     # nothing half-shown; the rest of the page still runs
    assert len(at.get("image")) > 0


def test_a_full_study_settings_file_opens_the_view_and_runs_nothing(tmp_path, monkeypatch):
    """A Studies settings file with full settings (fig6.7, whose checkpoint folder holds the
    issue's crafted pickle) opens the Studies page on that study, which gives the command and
    runs nothing, as for a full study chosen by hand."""
    import os
    import pickle

    from rlcore.studies import ch6_deep

    class Payload:
        def __reduce__(self):
            return (os.system, (f"touch {tmp_path / 'EXECUTED'}",))

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    (ch6_deep.checkpoint_dir("fig6.7-seed0") / "breakout-q.npz").write_bytes(pickle.dumps(Payload()))
    monkeypatch.setattr(ch6_deep, "run_curves", lambda *a, **k: pytest.fail("a full study started"))
    at = maze_page()
    doc = {"kind": "rlcore view settings", "version": 1, "page": "studies", "env": "four-room",
           "settings": {"study_id": "fig6.7", "study_quick": False}}
    at.file_uploader(key="_export_upload_maze_random").upload("study.json", json.dumps(doc).encode(),
                                                               "application/json").run()
    at.run()
    assert not at.exception and not at.error
    assert at.title[0].value.startswith("Studies")
    assert at.session_state["study_id"] == "fig6.7" and at.session_state["study_quick"] is False
    assert any("python -m rlcore reproduce fig6.7 --seed 0 --out DIR" in i.value for i in at.info)
    assert at.button(key="study_run").disabled
    assert not (tmp_path / "EXECUTED").exists()
