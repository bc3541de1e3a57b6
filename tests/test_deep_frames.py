"""The Deep traces page opens on stored data: the games' frames are the ones JAX computes, and
neither the frames nor the page's first run import JAX."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rlcore.deep.config import GAME_NAMES
from rlcore.deep.frames import FRAMES_FILE, stored_first_frames
from rlcore.errors import InputError

ROOT = Path(__file__).resolve().parent.parent


def test_stored_frames_are_the_computed_ones():
    pytest.importorskip("jax")
    from rlcore.deep.frames import compute_first_frame
    stored = stored_first_frames()
    assert list(stored) == list(GAME_NAMES)
    for game in GAME_NAMES:
        frame, channels = compute_first_frame(game)
        np.testing.assert_array_equal(stored[game][0], frame)
        assert stored[game][1] == channels and frame.any()


def test_a_damaged_frames_file_is_an_input_error(tmp_path):
    bad = tmp_path / "frames.json"
    bad.write_text(json.dumps({"games": {"breakout": {"shape": [10, 10, 4]}}}))
    with pytest.raises(InputError, match="frames.json"):
        stored_first_frames(bad)
    assert FRAMES_FILE.is_file()


_PAGE_PROBE = """
import json, sys
from streamlit.testing.v1 import AppTest
at = AppTest.from_file(sys.argv[1], default_timeout=120)
at.run()
print(json.dumps({"exception": [str(e.value) for e in at.exception], "error": [e.value for e in at.error],
                  "images": len(at.get("image")), "jax": sorted(m for m in sys.modules if m.split(".")[0] in ("jax", "jaxlib"))}))
"""


def test_deep_page_first_run_imports_no_jax():
    """In a fresh process (AppTest runs the page in it): frames of every game, no JAX module loaded."""
    out = subprocess.run([sys.executable, "-c", _PAGE_PROBE, str(ROOT / "pages" / "deep.py")], cwd=ROOT,
                         capture_output=True, text=True, check=True, timeout=300)
    probe = json.loads(out.stdout.strip().splitlines()[-1])
    assert probe["exception"] == [] and probe["error"] == []
    assert probe["images"] == len(GAME_NAMES)
    assert probe["jax"] == []


def test_runs_use_a_persistent_compilation_cache(tmp_path):
    pytest.importorskip("jax")
    code = ("import jax; from rlcore.deep.config import require_jax; require_jax(); "
            "print(jax.config.jax_compilation_cache_dir)")
    env = {"XDG_CACHE_HOME": str(tmp_path), "PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True,
                         env=env, timeout=120)
    assert out.stdout.strip().splitlines()[-1] == str(tmp_path / "rlcore" / "jax")


_NO_JAX_PROBE = """
import importlib.abc, json, sys


class NoJax(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("jax", "jaxlib", "optax"):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None


sys.meta_path.insert(0, NoJax())
import rlcore.deep.config
rlcore.deep.config.jax_installed = lambda: False          # as find_spec answers without the deep stack
from streamlit.testing.v1 import AppTest
at = AppTest.from_file(sys.argv[1], default_timeout=120)
at.run()
print(json.dumps({"exception": [str(e.value) for e in at.exception], "error": [e.value for e in at.error],
                  "images": len(at.get("image")), "info": [i.value for i in at.info]}))
"""


def test_deep_page_opens_without_jax():
    """With JAX unimportable, the page shows the stored frames and says how to install the deep stack."""
    out = subprocess.run([sys.executable, "-c", _NO_JAX_PROBE, str(ROOT / "pages" / "deep.py")], cwd=ROOT,
                         capture_output=True, text=True, check=True, timeout=300)
    probe = json.loads(out.stdout.strip().splitlines()[-1])
    assert probe["exception"] == [] and probe["error"] == []
    assert probe["images"] == len(GAME_NAMES)
    assert any("requirements-deep.txt" in i for i in probe["info"])
