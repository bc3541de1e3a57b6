"""The command line: JSON on stdout; bad input -> one line on stderr, exit status 2."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import rlcore

ROOT = Path(__file__).resolve().parent.parent


def cli(*args):
    return subprocess.run([sys.executable, "-m", "rlcore", *args], capture_output=True, text=True, cwd=ROOT)


def test_values_match_the_solver():
    out = cli("values", "--maze", "two-room", "--policy", "optimal")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    maze = rlcore.load_maze("two-room")
    assert data["states"] == [list(c) for c in maze.cells()]
    np.testing.assert_allclose(data["values"], rlcore.optimal_values(rlcore.load_env("two-room")))


def test_features_and_fit(tmp_path):
    path = tmp_path / "tiny.txt"
    path.write_text("#####\n#..G#\n#...#\n#####\n")
    feats = json.loads(cli("features", "--maze", str(path), "--method", "pvf", "--dim", "3").stdout)
    assert np.array(feats["features"]).shape == (6, 3)
    fit = json.loads(cli("fit", "--maze", str(path), "--method", "onehot", "--dim", "6", "--gamma", "0.5").stdout)
    assert fit["mse"] == pytest.approx(0.0, abs=1e-20)


@pytest.mark.parametrize("args", [
    ("values", "--maze", "no-such-maze"),
    ("values", "--maze", "two-room", "--gamma", "1.5"),
    ("fit", "--maze", "two-room", "--method", "pvf", "--dim", "500"),
    ("features", "--maze", "two-room", "--method", "pvf", "--dim", "3", "--laplacian", "odd"),
    ("features", "--maze", "two-room", "--method", "bogus", "--dim", "3"),
    ("values",),
    ("values", "--maze", "two-room", "--policy", "greedy"),
])
def test_bad_input_exits_2_with_one_line(args):
    out = cli(*args)
    assert out.returncode == 2
    assert out.stdout == ""
    assert len(out.stderr.strip().splitlines()) == 1
    assert "Traceback" not in out.stderr


def test_bad_maze_file(tmp_path):
    path = tmp_path / "bad.txt"
    path.write_text("####\n#.G\n####\n")
    out = cli("values", "--maze", str(path))
    assert out.returncode == 2 and "equal length" in out.stderr
