"""Deep checkpoints are data (rlcore/deep/checkpoint.py): nothing in one runs, a file that is not
a checkpoint of the run gets one line, a run killed while saving resumes to the same curves, and
the full studies' cache folders and stored curves are checked (issue 26)."""

import json
import os
import pickle
import subprocess
import sys
import textwrap
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest

from rlcore import files
from rlcore.cli import main
from rlcore.deep import checkpoint
from rlcore.deep.config import algo_config
from rlcore.errors import InputError

jax = pytest.importorskip("jax")
from rlcore.deep import runner  # noqa: E402
from rlcore.studies import ch6_deep  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
#: The runs of tests/test_deep_runner.py (compiled once per process): QET on Breakout, seeds 0-1.
CFG = algo_config("qet", "breakout")
RUN = dict(lrs=[1e-3], seeds=[0, 1], bin_frames=100, chunk_bins=3)
CLI = ["deep", "--algo", "qet", "--lr", "1e-3", "--seeds", "2", "--bin", "100", "--frames", "600"]


class Payload:
    """What the issue planted: unpickling it runs ``touch EXECUTED``."""

    def __reduce__(self):
        return (os.system, ("touch EXECUTED",))


def crafted_pickle(path: Path) -> Path:
    with open(path, "wb") as f:
        pickle.dump({"config": Payload(), "lrs": [1e-3], "seeds": [0, 1], "bin_frames": 100, "carry": None,
                     "returns": None, "episodes": None}, f)
    return path


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: ") and "Traceback" not in err, err
    return err


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    """Run in an empty folder (where ``touch EXECUTED`` would land) with a fresh user cache."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    return tmp_path


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """A real checkpoint after 3 of 6 bins, and the uninterrupted run's curves."""
    path = tmp_path_factory.mktemp("ckpt") / "run.npz"
    runner.train(CFG, frames=300, checkpoint=path, **RUN)
    whole = runner.train(CFG, frames=600, **RUN)
    return path, whole


def test_the_crafted_pickle_as_checkpoint_runs_nothing(in_tmp, capsys):
    crafted_pickle(in_tmp / "evil.ckpt")
    assert main(CLI + ["--checkpoint", "evil.ckpt"]) == 2
    assert "is not a checkpoint of this command" in one_line_error(capsys)
    assert not (in_tmp / "EXECUTED").exists()
    with pytest.raises(InputError, match="not a checkpoint"):           # the runner's own read, too
        runner.train(CFG, frames=600, checkpoint=in_tmp / "evil.ckpt", **RUN)
    assert not (in_tmp / "EXECUTED").exists()


def test_nothing_in_the_project_reads_a_pickle():
    """The checkpoint reader is numpy.load(allow_pickle=False); no module imports pickle to read."""
    sources = [p for p in (ROOT / "rlcore").rglob("*.py")] + [p for p in (ROOT / "pages").glob("*.py")]
    readers = [p for p in sources if "pickle.load" in p.read_text() or "allow_pickle=True" in p.read_text()]
    assert readers == []


def _damaged(path: Path, saved_path: Path, kind: str) -> Path:
    raw = saved_path.read_bytes()
    if kind == "truncated":
        path.write_bytes(raw[: len(raw) // 2])
    elif kind == "zero bytes":
        path.write_bytes(b"")
    elif kind == "not a zip":
        path.write_text("hello")
    else:
        with np.load(saved_path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
        doc = json.loads(arrays["settings"].tobytes())
        settings = {k: doc[k] for k in ("config", "lrs", "seeds", "bin_frames")}
        leaves = [arrays[f"carry_{i:03d}"] for i in range(len(doc["carry"]))]
        returns, episodes = arrays["returns"], arrays["episodes"]
        if kind == "wrong-shape curves":
            returns = returns[:1]                               # one seed's curves for two seeds
        elif kind == "forged returns":
            returns = returns.copy()
            returns[0, 0, 0], episodes = 1e6, np.maximum(episodes, 1)
        elif kind == "wrong-shape state":
            leaves[0] = np.zeros(leaves[0].shape[:-1] + (leaves[0].shape[-1] + 1,), leaves[0].dtype)
        elif kind == "wrong settings":
            settings["seeds"] = [5, 6]
        elif kind == "pickle inside":                      # an object array: numpy would unpickle it
            arrays["carry_000"] = np.array([Payload()], dtype=object)
            np.savez(path, **arrays)
            return path
        elif kind == "other version":
            checkpoint.write(path, settings, leaves, returns, episodes)
            with np.load(path, allow_pickle=False) as npz:
                arrays = {k: npz[k] for k in npz.files}
            doc = json.loads(arrays["settings"].tobytes())
            arrays["settings"] = np.frombuffer(json.dumps({**doc, "version": 99}).encode(), np.uint8)
            np.savez(path, **arrays)
            return path
        checkpoint.write(path, settings, leaves, returns, episodes)
    return path


@pytest.mark.parametrize("kind, message", [
    ("truncated", "not a checkpoint"), ("zero bytes", "not a checkpoint"), ("not a zip", "not a checkpoint"),
    ("wrong-shape curves", "returns are float64[1, 1, 3], this run's float64[2, 1, 3]"), ("forged returns", "out of range"),
    ("wrong-shape state", "part 0 of its state"), ("wrong settings", "other settings"),
    ("other version", "format version 99"), ("pickle inside", "not a checkpoint"),
])
def test_a_file_that_is_not_this_runs_checkpoint_gets_one_line(in_tmp, capsys, saved, kind, message):
    path = _damaged(in_tmp / "run.npz", saved[0], kind)
    before = path.read_bytes()
    assert main(CLI + ["--checkpoint", str(path)]) == 2
    assert message in one_line_error(capsys)
    assert path.read_bytes() == before                         # refused, not overwritten
    assert not (in_tmp / "EXECUTED").exists()


def test_a_checkpoint_resumes_to_the_uninterrupted_curves(in_tmp, capsys, saved):
    path, whole = saved
    (in_tmp / "run.npz").write_bytes(path.read_bytes())
    assert main(CLI + ["--checkpoint", "run.npz"]) == 0
    out = json.loads(capsys.readouterr().out)
    expected = runner.Curves(whole.returns, whole.episodes, 100)
    from rlcore.commands.deep import curves_json
    assert out["per_seed"] == curves_json(expected, [1e-3])["per_seed"]
    assert checkpoint.read(in_tmp / "run.npz", checkpoint.run_settings(
        asdict(CFG), [1e-3], [0, 1], 100)).bins == 6


def test_a_run_killed_while_saving_resumes_to_the_same_curves(tmp_path, saved):
    """The process is killed (SIGKILL) half way through writing its second checkpoint: the first
    stays whole, and the resumed run's curves equal an uninterrupted run's, bit for bit."""
    path = tmp_path / "run.npz"
    script = textwrap.dedent(f"""
        import os, signal, sys
        import numpy as np
        sys.path.insert(0, {str(ROOT)!r})
        from rlcore.deep import runner
        from rlcore.deep.config import algo_config
        real, calls = np.savez, []
        def savez(f, **arrays):
            calls.append(1)
            if len(calls) == 2:                 # the second save: half of it, then SIGKILL
                real(f, **arrays)
                f.truncate(f.tell() // 2)
                f.flush()
                os.kill(os.getpid(), signal.SIGKILL)
            real(f, **arrays)
        np.savez = savez
        runner.train(algo_config("qet", "breakout"), [1e-3], [0, 1], 900, bin_frames=100, chunk_bins=3,
                     checkpoint={str(path)!r})
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert proc.returncode == -9, proc.stderr[-2000:]
    leftovers = [p.name for p in tmp_path.iterdir()]
    assert "run.npz" in leftovers and any(n.startswith(".run.npz.") and n.endswith(".tmp") for n in leftovers)
    settings = checkpoint.run_settings(asdict(CFG), [1e-3], [0, 1], 100)
    assert checkpoint.read(path, settings).bins == 3             # the first save, whole
    resumed = runner.train(CFG, frames=600, checkpoint=path, **RUN)
    np.testing.assert_array_equal(resumed.returns, saved[1].returns)
    np.testing.assert_array_equal(resumed.episodes, saved[1].episodes)


def test_a_symlink_at_the_old_fixed_temporary_name_is_left_alone(tmp_path, saved):
    target = tmp_path / "victim.txt"
    target.write_text("precious")
    (tmp_path / "run.npz.tmp").symlink_to(target)
    runner.train(CFG, frames=300, checkpoint=tmp_path / "run.npz", **RUN)
    assert target.read_text() == "precious" and (tmp_path / "run.npz.tmp").is_symlink()
    settings = checkpoint.run_settings(asdict(CFG), [1e-3], [0, 1], 100)
    assert checkpoint.read(tmp_path / "run.npz", settings).bins == 3


# --- the full studies: their cache folders and their stored curves --------------------------

TINY = {"frames": 300, "seeds": 2, "lrs": (1e-3,), "bin": 100, "window": 1}


def test_a_pickle_planted_in_a_full_studys_cache_runs_nothing(in_tmp):
    folder = ch6_deep.checkpoint_dir("fig6.7-seed0")
    crafted_pickle(folder / ch6_deep.checkpoint_name("breakout", "q", 1e-3, [0, 1]))
    with pytest.raises(InputError, match="not a checkpoint of this command"):
        ch6_deep._run(False, 0, games=("breakout",), full=TINY)
    assert not (in_tmp / "EXECUTED").exists()


def test_a_cache_folder_another_user_could_write_is_refused(in_tmp, capsys, monkeypatch):
    folder = ch6_deep.checkpoint_dir("fig6.7-seed0")
    assert folder.stat().st_mode & 0o777 == 0o700 & ~files._UMASK
    os.chmod(folder, 0o777)
    with pytest.raises(InputError, match="can be written by other users"):
        ch6_deep._run(False, 0, games=("breakout",), full=TINY)
    os.chmod(folder, 0o700)
    me = os.getuid()
    monkeypatch.setattr(files.os, "getuid", lambda: me + 1)               # as if another user made them
    with pytest.raises(InputError, match="belongs to another user"):
        ch6_deep.checkpoint_dir("fig6.7-seed0")
    monkeypatch.undo()
    monkeypatch.setenv("XDG_CACHE_HOME", str(in_tmp / "cache2"))
    (in_tmp / "cache2" / "rlcore").mkdir(parents=True)
    (in_tmp / "cache2" / "rlcore" / "deep").symlink_to(in_tmp)
    with pytest.raises(InputError, match="not a folder"):
        ch6_deep.checkpoint_dir("fig6.7-seed0")


def test_export_of_a_full_study_settings_file_is_refused_before_any_run(in_tmp, capsys, monkeypatch):
    crafted_pickle(ch6_deep.checkpoint_dir("fig6.7-seed0") / ch6_deep.checkpoint_name("breakout", "q", 1e-3, [0, 1]))
    monkeypatch.setattr(ch6_deep, "run_curves", lambda *a, **k: pytest.fail("a full study started"))
    (in_tmp / "study.json").write_text(json.dumps({"kind": "rlcore view settings", "version": 1, "page": "studies",
                                                   "env": "four-room",
                                                   "settings": {"study_id": "fig6.7", "study_quick": False}}))
    assert main(["export", "--settings", "study.json", "--out", "fig.csv"]) == 2
    err = one_line_error(capsys)
    assert "python -m rlcore reproduce fig6.7 --seed 0 --out DIR" in err
    assert not (in_tmp / "EXECUTED").exists() and not (in_tmp / "fig.csv").exists()


def test_a_full_study_writes_only_under_out_and_the_cache(in_tmp, capsys, monkeypatch):
    """The shipped curves (a copy, read-only) are not touched; the run's curves go to --out and to
    the user's cache, and the Deep traces page's figures then show the user's run, saying so."""
    shipped = in_tmp / "assets" / "deep"
    shipped.mkdir(parents=True)
    for name in (ch6_deep.STORED, ch6_deep.STORED_FIG6_8):
        (shipped / name).write_bytes((ch6_deep.DATA_DIR / name).read_bytes())
        os.chmod(shipped / name, 0o444)
    os.chmod(shipped, 0o555)
    monkeypatch.setattr(ch6_deep, "DATA_DIR", shipped)
    monkeypatch.setattr(ch6_deep, "FIG6_7_GAMES", ("breakout",))
    monkeypatch.setitem(ch6_deep.SETTINGS, False, TINY)
    checkout = {p: p.stat().st_mtime_ns for p in ROOT.rglob("*") if p.is_file() and "__pycache__" not in p.parts
                and ".pytest_cache" not in p.parts}
    before = {p: p.stat().st_mtime_ns for p in in_tmp.rglob("*")}
    assert main(["reproduce", "fig6.7", "--out", "out"]) == 0, capsys.readouterr().err
    written = sorted(str(p.relative_to(in_tmp)) for p in in_tmp.rglob("*") if p.is_file() and p not in before)
    assert written == ["cache/rlcore/deep/fig6.7-seed0/breakout-q-lr0.001-seeds0-1.npz",
                       "cache/rlcore/deep/fig6.7-seed0/breakout-qet-lr0.001-seeds0-1.npz",
                       "cache/rlcore/deep/results/curves.json", "out/fig6.7.html", "out/fig6.7.json"]
    assert {p: p.stat().st_mtime_ns for p in checkout if p.exists()} == checkout
    os.chmod(shipped, 0o755)
    stored = ch6_deep.stored_figures()
    assert stored["deep_curves"][2].startswith("your full run (") and list(stored["deep_curves"][0]["games"]) == \
        ["breakout"]
    assert stored["deep_curves_best"][2] == "the run shipped with rlcore (rlcore/data/deep/curves-fig6.8.json)"


@pytest.mark.parametrize("damage", [lambda t: t[: len(t) // 2], lambda t: "", lambda t: '{"games": {}}',
                                    lambda t: t.replace('"mean"', '"mea"')])
def test_a_damaged_stored_run_gets_a_message_on_export(in_tmp, capsys, damage):
    mine = ch6_deep.results_dir() / ch6_deep.STORED
    mine.write_text(damage((ch6_deep.DATA_DIR / ch6_deep.STORED).read_text()))
    (in_tmp / "deep.json").write_text(json.dumps({"kind": "rlcore view settings", "version": 1, "page": "deep",
                                                  "env": "four-room", "settings": {}}))
    assert main(["export", "--settings", "deep.json", "--out", "deep.csv"]) == 2
    assert f"The stored deep run {mine} cannot be shown" in one_line_error(capsys)
