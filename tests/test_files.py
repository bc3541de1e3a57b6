"""Files written whole (rlcore/files.py): ``reproduce`` and ``export`` killed while writing leave no
file or the previous whole one, and a symlink planted at a fixed temporary name is never written
through (issue 26)."""

import json
import os
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from rlcore import files
from rlcore.cli import main
from rlcore.figure_files import ViewSettings
from rlcore.text import html_literal, markdown_literal, visible

ROOT = Path(__file__).resolve().parent.parent
#: A study that runs in milliseconds, and a view whose CSV needs no browser.
STUDY = ["reproduce", "fig4.9", "--quick"]


def killed_at_write(args: list[str], cwd: Path, nth: int) -> subprocess.CompletedProcess:
    """``python -m rlcore ARGS`` killed (SIGKILL) at its ``nth`` file write, once half of it is on disk."""
    script = textwrap.dedent(f"""
        import os, signal, sys
        sys.path.insert(0, {str(ROOT)!r})
        from rlcore import files
        calls, real = [], os.fsync
        def fsync(fd):
            if os.path.isfile(f"/proc/self/fd/{{fd}}"):      # a file, not the folder's fsync
                calls.append(fd)
                if len(calls) == {nth}:
                    os.ftruncate(fd, os.fstat(fd).st_size // 2)
                    os.kill(os.getpid(), signal.SIGKILL)
            real(fd)
        files.os.fsync = fsync
        from rlcore.cli import main
        sys.exit(main({args!r}))
    """)
    return subprocess.run([sys.executable, "-c", script], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_reproduce_killed_while_writing_leaves_the_previous_files_whole(tmp_path, capsys):
    assert main(STUDY + ["--out", str(tmp_path / "out")]) == 0
    capsys.readouterr()
    before = {p.name: p.read_bytes() for p in (tmp_path / "out").iterdir()}
    assert sorted(before) == ["fig4.9.html", "fig4.9.json"] and len(before["fig4.9.html"]) > 1_000_000
    for nth in (1, 2):                              # during the JSON, then during the HTML
        proc = killed_at_write(STUDY + ["--seed", "1", "--out", str(tmp_path / "out")], tmp_path, nth)
        assert proc.returncode == -9, proc.stderr[-2000:]
        whole = {p.name: p.read_bytes() for p in (tmp_path / "out").iterdir() if not p.name.startswith(".")}
        assert whole["fig4.9.html"] == before["fig4.9.html"]          # never half a file
        json.loads(whole["fig4.9.json"])                               # the old or the new, whole
    # a first run killed leaves no file at all under the final names
    proc = killed_at_write(STUDY + ["--out", str(tmp_path / "fresh")], tmp_path, 1)
    assert proc.returncode == -9
    assert [p.name for p in (tmp_path / "fresh").iterdir() if not p.name.startswith(".")] == []


def test_export_killed_while_writing_leaves_no_file_or_the_previous_one(tmp_path, capsys):
    settings = tmp_path / "view.json"
    settings.write_text(ViewSettings("maze", {}, env="two-room").to_json())
    args = ["export", "--settings", str(settings), "--out", str(tmp_path / "v.csv")]
    proc = killed_at_write(args, tmp_path, 1)
    assert proc.returncode == -9, proc.stderr[-2000:]
    assert not (tmp_path / "v.csv").exists()
    assert main(args) == 0
    capsys.readouterr()
    before = (tmp_path / "v.csv").read_bytes()
    assert killed_at_write(args, tmp_path, 1).returncode == -9
    assert (tmp_path / "v.csv").read_bytes() == before


@pytest.mark.parametrize("fixed", ["{name}.tmp", ".{name}.tmp", "{stem}.tmp", "{name}~", "{name}.part"])
def test_a_symlink_planted_at_a_fixed_temporary_name_is_left_alone(tmp_path, capsys, fixed):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    out = tmp_path / "out"
    out.mkdir()
    links = sorted({out / fixed.format(name=n, stem=n.rsplit(".", 1)[0]) for n in ("fig4.9.json", "fig4.9.html")})
    for link in links:
        link.symlink_to(victim)
    assert main(STUDY + ["--out", str(out)]) == 0
    settings = tmp_path / "view.json"
    settings.write_text(ViewSettings("maze", {}, env="two-room").to_json())
    csv_link = tmp_path / fixed.format(name="v.csv", stem="v")
    csv_link.symlink_to(victim)
    assert main(["export", "--settings", str(settings), "--out", str(tmp_path / "v.csv")]) == 0
    capsys.readouterr()
    assert victim.read_text() == "precious"
    assert all(link.is_symlink() for link in links + [csv_link])
    json.loads((out / "fig4.9.json").read_text())
    assert (tmp_path / "v.csv").read_text().startswith("trace,name,type")


def test_write_atomic_gives_a_plain_writes_permissions_or_a_private_file(tmp_path):
    files.write_atomic(tmp_path / "a.txt", "é")
    files.write_atomic(tmp_path / "b.bin", b"\x00", private=True)
    assert (tmp_path / "a.txt").read_bytes() == "é".encode()
    assert stat.S_IMODE((tmp_path / "a.txt").stat().st_mode) == 0o666 & ~files._UMASK
    assert stat.S_IMODE((tmp_path / "b.bin").stat().st_mode) == 0o600
    with pytest.raises(ZeroDivisionError), files.atomic_file(tmp_path / "a.txt", "w") as f:
        f.write("half")
        1 / 0
    assert (tmp_path / "a.txt").read_text() == "é" and sorted(os.listdir(tmp_path)) == ["a.txt", "b.bin"]


def test_a_cache_folder_is_created_private_and_checked(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    folder = files.cache_dir("deep", "x")
    assert folder == tmp_path / "rlcore" / "deep" / "x"
    for f in (tmp_path / "rlcore", folder.parent, folder):
        assert stat.S_IMODE(f.stat().st_mode) == 0o700 & ~files._UMASK
    os.chmod(folder.parent, 0o775)
    with pytest.raises(files.InputError, match="chmod go-w"):
        files.cache_dir("deep", "x")
    assert files.cache_dir("elsewhere", create=False) == tmp_path / "rlcore" / "elsewhere"
    assert not (tmp_path / "rlcore" / "elsewhere").exists()


@pytest.mark.parametrize("text", ["four-room", "![p](http://127.0.0.1:8765/pixel.png)", "<img src=x onerror=alert(1)>",
                                  "a\nb\x1b[31m", "1. list", "- item", "# heading", ":smile: :red[x]", "www.x.org",
                                  "a@b.com", "$x^2$", "back\\slash", "&amp;"])
def test_literal_text_reads_back_as_the_text(text):
    """CommonMark reads ``\\x`` as ``x`` for ASCII punctuation and the word joiner is invisible:
    undoing exactly that gives the text back (its control characters made visible)."""
    import re

    shown = markdown_literal(text)
    assert re.sub(r"\\([!-/:-@\[-`{-~])", r"\1", shown.replace("\u2060", "")) == visible(text)
    assert not re.search(r"(?<!\\)[\[\]<>`*_$&!|~]", shown)                # every active character escaped
    assert "\n" not in shown and "\x1b" not in shown
    assert "<" not in html_literal(text) and "&amp;amp;" in html_literal("&amp;")
