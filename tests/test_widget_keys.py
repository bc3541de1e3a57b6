"""Every button and uploader a page keys with a view prefix must be one the view-state mechanism
never writes back (Streamlit refuses to set a button's or an uploader's state: the page would raise
StreamlitValueAssignmentNotAllowedError on the click, as the Control page's Learn once did)."""

import re
from pathlib import Path

from appkit.ui import LINK_KEY, NOT_LINKED, NOT_SETTABLE

ROOT = Path(__file__).resolve().parent.parent
#: The pages and the app layer they share (the tour banner and the editor draw widgets too).
SOURCES = [*(ROOT / "pages").glob("*.py"), *(ROOT / "appkit").glob("*.py")]
UNSETTABLE_WIDGET = re.compile(r"\.(?:button|download_button|file_uploader|form_submit_button)\((?:[^()]|\([^()]*\))*?"
                               r"key=f?\"([^\"{]+)\"", re.S)


def test_buttons_and_uploaders_with_a_view_prefix_are_never_written_back():
    keys = {(path.name, key) for path in SOURCES for key in UNSETTABLE_WIDGET.findall(path.read_text())}
    assert any(key == "ctl_learn_go" for _, key in keys)  # the scan finds the page's buttons
    wrong = sorted((name, key) for name, key in keys
                   if LINK_KEY.fullmatch(key) and not (NOT_SETTABLE.fullmatch(key) and NOT_LINKED.fullmatch(key)))
    assert wrong == []
