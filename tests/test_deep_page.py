"""The Deep traces page, headless: frames, stored curves, a short run."""

from pathlib import Path

import pytest
from streamlit.testing.v1 import AppTest

pytest.importorskip("jax")

PAGE = str(Path(__file__).resolve().parent.parent / "pages" / "deep.py")


def test_page_shows_frames_and_stored_curves():
    at = AppTest.from_file(PAGE, default_timeout=180)
    at.run()
    assert not at.exception and not at.error
    from rlcore.deep.config import GAME_NAMES
    assert len(at.get("image")) == len(GAME_NAMES)       # one frame per game
    from rlcore.studies.ch6_deep import load_stored
    if load_stored() is not None:
        assert len(at.get("plotly_chart")) == 2


@pytest.mark.slow
def test_short_run_draws_curves():
    at = AppTest.from_file(PAGE, default_timeout=600)
    at.run()
    before = len(at.get("plotly_chart"))
    at.number_input[0].set_value(1000)
    at.number_input[1].set_value(1)
    at.button[0].click()
    at.run()
    assert not at.exception and not at.error
    assert len(at.get("plotly_chart")) == before + 1
