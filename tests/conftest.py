import atexit
import os
import shutil
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

# Property-based tests (tests/test_fuzz_*.py): "ci" by default, a few hundred examples a test
# on a fixed sequence (derandomized: the suite gives the same verdict on every run);
# HYPOTHESIS_PROFILE=full draws 2,500 fresh examples a test (>= 10,000 in all).  The deadline
# is the "no input takes more than a second".  No example database is written.
settings.register_profile("ci", max_examples=300, deadline=1000, derandomize=True, database=None)
settings.register_profile("full", max_examples=2500, deadline=1000, database=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

# The tests never read or write the user's cache (~/.cache/rlcore: their own deep runs and
# checkpoints, which the Deep traces page would show): a fresh one for the session, inherited
# by the subprocesses and servers the tests start.
_CACHE = tempfile.mkdtemp(prefix="rlcore-test-cache-")
os.environ["XDG_CACHE_HOME"] = _CACHE
atexit.register(shutil.rmtree, _CACHE, ignore_errors=True)


@pytest.fixture
def app_py_runs_first(monkeypatch):
    """AppTest resets Streamlit's legacy-multipage flag before every run, so with a
    ``pages/`` folder a switched-to page runs on its own, without app.py (no sidebar,
    no link state).  The server leaves that mode on its first run
    (appkit.ui._leave_legacy_multipage_mode, tested in a real browser); with this
    fixture AppTest runs as the server then does: app.py on every run."""
    from streamlit.runtime.pages_manager import PagesManager

    init = PagesManager.__init__

    def __init__(self, *args, **kwargs):
        init(self, *args, **kwargs)
        PagesManager.uses_pages_directory = False

    monkeypatch.setattr(PagesManager, "__init__", __init__)
