import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def _app_test_runs_app_py() -> None:
    """AppTest resets Streamlit's legacy-multipage flag before every run, so with a
    ``pages/`` folder a switched-to page would run on its own, without app.py (no
    sidebar, no link state).  The server leaves that mode on its first run
    (pages._ui._leave_legacy_multipage_mode, tested in a real browser); tests run as the
    server then does: app.py first, on every run."""
    from streamlit.runtime.pages_manager import PagesManager

    init = PagesManager.__init__

    def __init__(self, *args, **kwargs):
        init(self, *args, **kwargs)
        PagesManager.uses_pages_directory = False

    PagesManager.__init__ = __init__


_app_test_runs_app_py()
