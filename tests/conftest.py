import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


@pytest.fixture
def app_py_runs_first(monkeypatch):
    """AppTest resets Streamlit's legacy-multipage flag before every run, so with a
    ``pages/`` folder a switched-to page runs on its own, without app.py (no sidebar,
    no link state).  The server leaves that mode on its first run
    (pages._ui._leave_legacy_multipage_mode, tested in a real browser); with this
    fixture AppTest runs as the server then does: app.py on every run."""
    from streamlit.runtime.pages_manager import PagesManager

    init = PagesManager.__init__

    def __init__(self, *args, **kwargs):
        init(self, *args, **kwargs)
        PagesManager.uses_pages_directory = False

    monkeypatch.setattr(PagesManager, "__init__", __init__)
