"""Issue 26 in the app (AppTest): text from a user is shown as text, a settings file's maze is
checked like every other door's, and a damaged stored deep run gives a message on the page."""

import json
import re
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
    at.session_state["_export_maze_random"] = True        # open the first map's export menu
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
    (["#####", "#.G.é", "#####"], "unknown character 'é'"),                 # the issue's file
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


# --- Words a visitor can follow (issue 23): the Studies page and the tour -------------------------

#: What a web visitor can neither open nor run: a file name, a code span, a call with keyword
#: arguments, a Python identifier (snake_case words); the command that runs a full study on one's
#: own computer is the one code a visitor is given.
CODE_WORDS = re.compile(r"`(?!python -m rlcore )[^`]*`|\b[\w-]+\.(?:md|py|json|txt|csv|npz|toml)\b"
                        r"|\b[A-Za-z]\w*\([^)]*=|\b[A-Za-z]{2,}_[A-Za-z]{2,}\w*\b|\brlcore\b(?![^`]*`)")


def code_words(text: str) -> list[str]:
    return [m[0] for m in CODE_WORDS.finditer(text)]


def test_the_code_words_pattern_finds_what_the_issue_found():
    assert code_words("Verdict (full runs, REPRODUCTION.md):") == ["REPRODUCTION.md"]
    assert code_words("chaining (`estimated_graph(chain_episodes=...)`)") == ["`estimated_graph(chain_episodes=...)`"]
    assert code_words("step-size reading (step_size)") == ["step_size"]
    assert code_words("computed live from rlcore") == ["rlcore"]
    assert code_words("per-step alpha_t = n_t(S_t)^-d, ET(λ) 0.12, d = 20, Fig 6.4") == []
    assert code_words("run `python -m rlcore reproduce fig4.6 --seed 0 --out DIR`") == []


def page_texts(at) -> list[str]:
    """Every text an AppTest page shows: title, headers, markdown, captions, notices, widget labels and help."""
    out = [e.value for kind in ("title", "header", "subheader", "markdown", "caption", "info", "warning",
                                "success", "error") for e in getattr(at, kind)]
    for kind in ("button", "selectbox", "radio", "toggle", "checkbox", "number_input", "slider", "expander"):
        for e in at.get(kind):
            out += [str(getattr(e, "label", "") or ""), str(getattr(e, "help", "") or "")]
            out += [str(o) for o in getattr(e, "options", []) or []]
    return [t for t in out if t]


def tour_texts() -> list[tuple[str, str]]:
    """Every step's title, text, question, choices and its computed answer and caveat."""
    from rlcore.walkthroughs import steps

    out = []
    for chapter, k, step in steps():
        where = f"{chapter.key} step {k + 1}"
        answer = step.answer()
        out += [(where, t) for t in (chapter.title, step.title, step.text, step.question, *step.choices,
                                     answer.text, answer.caveat or "")]
    return out


def test_the_studies_page_speaks_to_a_visitor():
    from rlcore.studies import STUDIES
    from rlcore.studies.verdicts import describe, study_verdicts

    found = {}
    at = AppTest.from_file(APP, default_timeout=120)
    at.run()
    at.switch_page("pages/studies.py")
    at.run()
    for study_id in sorted(STUDIES):
        at.selectbox(key="study_id").set_value(study_id).run()
        assert not at.exception
        for text in page_texts(at):
            if code_words(text):
                found[(study_id, text[:80])] = code_words(text)
    for study_id, verdict in study_verdicts().items():
        text = describe(verdict)
        if code_words(text):
            found[(study_id, text[:80])] = code_words(text)
    assert found == {}


def test_the_tour_speaks_to_a_visitor_and_each_caveat_gives_its_reason_in_one_sentence():
    at = AppTest.from_file(APP, default_timeout=120)
    at.run()
    at.switch_page("pages/tour.py")
    at.run()
    assert not at.exception
    texts = [("tour page", t) for t in page_texts(at)] + tour_texts()
    assert {(where, text[:80]): code_words(text) for where, text in texts if code_words(text)} == {}
    from rlcore.walkthroughs import steps

    caveats = [(f"{c.key} {k + 1}", s.answer().caveat) for c, k, s in steps() if s.answer().caveat]
    assert caveats                                                  # the tour's defaults do leave some
    for where, caveat in caveats:
        sentences = re.split(r"(?<=[.!?])\s+(?=[A-Z])", caveat.strip())
        assert len(sentences) == 1 and caveat.rstrip().endswith((".", ")")), (where, caveat)
        assert " because " in caveat, (where, caveat)


def test_the_pca_step_says_what_its_silhouette_says():
    """Chapter 5 step 2: a silhouette under 0.25 is "no clusters", and the text then does not say the
    rooms embed together; above it, it does (the issue's 0.18 followed by "embed together")."""
    from rlcore.walkthroughs import CHAPTERS

    step = CHAPTERS["ch5"].steps[1]
    answer = step.answer()
    score = float(re.search(r"2-D PCA: (-?[\d.]+)", answer.text)[1])
    clustered = score >= 0.25
    assert (step.choices[answer.correct] == "no (below 0.25)") == (not clustered)
    assert ("embed together" in answer.text) == clustered
    assert (answer.caveat is None) == clustered
