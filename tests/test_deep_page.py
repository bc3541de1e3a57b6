"""The Deep traces page, headless: frames, stored curves, a short run."""

from pathlib import Path

import pytest
from streamlit.testing.v1 import AppTest
from charts import charts

pytest.importorskip("jax")

PAGE = str(Path(__file__).resolve().parent.parent / "pages" / "deep.py")


def test_page_shows_frames_and_stored_curves():
    at = AppTest.from_file(PAGE, default_timeout=180)
    at.run()
    assert not at.exception and not at.error
    from rlcore.deep.config import GAME_NAMES
    assert len(at.get("image")) == len(GAME_NAMES)       # one frame per game
    from rlcore.studies.ch6_deep import stored_figures
    assert len(charts(at)) == len(stored_figures())


def test_best_step_size_curves_come_from_fig6_8s_run_when_it_is_stored(tmp_path, monkeypatch):
    import json

    from rlcore.studies import ch6_deep

    def run(games):
        entry = {"frames": [500], "best_lr": 1e-3, "verdict": [],
                 "algos": {k: {"mean": [[1.0]], "stderr": [[0.1]]} for k in ch6_deep.COLORS}}
        return {"frames_per_run": 500, "seeds": [0], "lrs": [1e-3], "bin_frames": 500, "window": 1,
                "games": {g: entry for g in games}}

    monkeypatch.setattr(ch6_deep, "DATA_DIR", tmp_path)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    assert ch6_deep.stored_figures() == {}
    (tmp_path / ch6_deep.STORED).write_text(json.dumps(run(["breakout", "space_invaders"])))
    stored = ch6_deep.stored_figures()
    assert set(stored) == {"deep_curves", "deep_curves_best"}
    assert list(stored["deep_curves_best"][0]["games"]) == ["breakout", "space_invaders"]
    (tmp_path / ch6_deep.STORED_FIG6_8).write_text(json.dumps(run(["breakout", "seaquest", "asterix", "freeway"])))
    stored = ch6_deep.stored_figures()
    assert list(stored["deep_curves"][0]["games"]) == ["breakout", "space_invaders"]
    best = stored["deep_curves_best"][1]
    assert [a.text.split(",")[0] for a in best.layout.annotations] == ["breakout", "seaquest", "asterix", "freeway"]


@pytest.mark.slow
def test_short_run_draws_curves():
    at = AppTest.from_file(PAGE, default_timeout=600)
    at.run()
    before = len(charts(at))
    at.number_input[0].set_value(1000)
    at.number_input[1].set_value(1)
    at.button[0].click()
    at.run()
    assert not at.exception and not at.error
    assert len(charts(at)) == before + 1
