"""The CLI under hostile flags (issue 10): every command, a table of hostile invocations.

Each invocation must exit 0 or 2 (never a traceback), print one line on stderr when it
exits 2 and nothing on stdout, print strict JSON (no NaN, no Infinity) when it exits 0,
and finish within :data:`BOUND` seconds of CPU time (the machine is shared, so wall-clock
time says more about the neighbours than about the command; a wall-clock guard of
:data:`WALL_GUARD` seconds stops a hang).  Most rows run in-process through
:func:`rlcore.cli.main` (a timer interrupts a row that runs past the guard); the rows that
need a real process (``/dev/zero``, whose reading would never end in-process either, and
``--help`` through ``python -m rlcore``) run as subprocesses, all at once, each one's CPU time
taken from ``wait4``; every command's ``--help`` also runs in-process (it exits 0 through
``SystemExit``).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rlcore.cli import main

ROOT = Path(__file__).resolve().parent.parent
#: CPU seconds one hostile invocation may take (a refusal takes well under one) ...
BOUND = 20.0
#: ... and wall-clock seconds before it counts as a hang.
WALL_GUARD = 120.0
COMMANDS = ("values", "features", "fit", "walks", "credit", "grpi", "reproduce", "export", "deep")
HUGE_INT = "9" * 5000          # past Python's 4,300-digit int-string limit
HOSTILE_FLOATS = ("nan", "inf", "-inf", "1e308", "-1e308", HUGE_INT)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Hostile files: a directory, an empty file, binary bytes, bytes that are almost a maze."""
    root = tmp_path_factory.mktemp("hostile")
    (root / "empty.txt").write_bytes(b"")
    (root / "binary.txt").write_bytes(bytes(range(256)) * 64)
    (root / "nul.txt").write_bytes(b"#####\n#..G#\n#.\x00.#\n#####\n")
    (root / "long.txt").write_bytes(b"#" * 200_000 + b"\n")
    (root / "tiny.txt").write_text("#####\n#..G#\n#...#\n#####\n")
    (root / "adir").mkdir()
    (root / "settings.json").write_text(json.dumps(
        {"kind": "rlcore view settings", "version": 1, "page": "maze", "env": "two-room-small", "settings": {}}))
    return root


def _maze_rows():
    rows = []
    for command in ("values", "features", "fit", "walks", "grpi"):
        extra = {"features": ["--method", "pvf", "--dim", "2"], "fit": ["--method", "pvf", "--dim", "2"],
                 "grpi": ["--method", "pvf", "--dim", "2"]}.get(command, [])
        for name in ("{adir}", "{empty.txt}", "{binary.txt}", "{nul.txt}", "{long.txt}", "no-such-maze",
                     "open-world" if command in ("grpi", "walks") else "{missing.txt}"):
            rows.append([command, "--maze", name, *extra])
    return rows


def _float_rows(prefix, flags):
    return [[*prefix, flag, value] for flag in flags for value in HOSTILE_FLOATS]


def _int_rows(prefix, flags, values=("0", "-1", "1000000000", HUGE_INT, "1e308", "nan")):
    return [[*prefix, flag, value] for flag in flags for value in values]


FEATURES = ["features", "--maze", "two-room-small"]
FIT = ["fit", "--maze", "{tiny.txt}"]
CREDIT = ["credit", "--env", "multichain", "--algo", "et", "--episodes", "8", "--seeds", "2"]
GRPI = ["grpi", "--maze", "two-room-small", "--method", "pvf", "--dim", "3", "--num-walks", "20",
        "--walk-length", "20"]
DEEP = ["deep", "--algo", "q", "--frames", "10", "--seeds", "1"]

ROWS = [
    *[[c, "--help"] for c in COMMANDS],   # argparse prints and exits 0 (SystemExit), as in a process
    # values: discount and policy
    *_float_rows(["values", "--maze", "two-room-small"], ["--gamma"]),
    ["values", "--maze", "two-room-small", "--gamma", "0"],
    ["values", "--maze", "two-room-small", "--gamma", "-0.5"],
    ["values", "--maze", "torus", "--gamma", "1", "--policy", "optimal"],
    ["values", "--maze", "tree", "--gamma", "1"],
    ["values", "--maze", "two-room-small", "--policy", "bogus"],
    ["values"],
    [],
    ["no-such-command"],
    *_maze_rows(),
    # features / fit: dimension, seed, unknown method, hyperparameters of every kind
    *_int_rows([*FEATURES, "--method", "pvf"], ["--dim"]),
    *_int_rows([*FEATURES, "--method", "random", "--dim", "2"], ["--seed"], ("-1", HUGE_INT, "1e308", str(2**80))),
    [*FEATURES, "--method", "bogus", "--dim", "2"],
    [*FEATURES, "--method", "", "--dim", "2"],
    [*FEATURES, "--method", "pvf", "--dim", "2", "--lr", "0.1"],
    [*FEATURES, "--method", "pvf", "--dim", "2", "--laplacian", "bogus"],
    *_float_rows([*FEATURES, "--method", "graphwave", "--dim", "4"], ["--scale", "--t-max"]),
    *_float_rows([*FEATURES, "--method", "vgae", "--dim", "2", "--epochs", "5"], ["--lr"]),
    *_float_rows([*FEATURES, "--method", "state2vec", "--dim", "2", "--num-walks", "5", "--walk-length", "5"],
                 ["--lr", "--discount"]),
    [*FEATURES, "--method", "state2vec", "--dim", "2", "--lr", "2.5"],
    [*FEATURES, "--method", "state2vec", "--dim", "2", "--num-walks", "3000", "--walk-length", "1000",
     "--epochs", "100", "--samples", "50"],
    *_float_rows([*FEATURES, "--method", "struc2vec", "--dim", "2", "--num-walks", "1", "--walk-length", "5"],
                 ["--stay", "--cost-offset"]),
    *_float_rows([*FEATURES, "--method", "node2vec", "--dim", "2", "--num-walks", "1", "--walk-length", "5"],
                 ["--p", "--q"]),
    *_int_rows([*FEATURES, "--method", "node2vec", "--dim", "2"], ["--walk-length", "--num-walks", "--window"]),
    *_int_rows([*FEATURES, "--method", "vgae", "--dim", "2"], ["--hidden", "--epochs"]),
    [*FEATURES, "--method", "pvf", "--dim", "2", "--graph", "estimated", "--sample-walks", "1000",
     "--sample-steps", "1000"],
    *_int_rows([*FIT, "--method", "onehot"], ["--dim"]),
    [*FIT, "--method", "pvf", "--dim", "3", "--policy", "optimal", "--gamma", "nan"],
    ["fit", "--maze", "torus", "--method", "pvf", "--dim", "3", "--gamma", "1", "--policy", "optimal"],
    # walks
    *_float_rows(["walks", "--maze", "two-room-small"], ["--p", "--q"]),
    *_int_rows(["walks", "--maze", "two-room-small"], ["--num-walks", "--walk-length", "--seed"]),
    ["walks", "--maze", "two-room-small", "--graph", "bogus"],
    # credit: counts, step sizes, parameters, environment sizes, work estimates
    *_int_rows(CREDIT, ["--episodes", "--seeds", "--max-steps"]),
    [*CREDIT[:-4], "--episodes", "1000000", "--seeds", "1"],
    [*CREDIT[:-4], "--episodes", "1024", "--seeds", "1", "--max-steps", "1000000000"],
    [*CREDIT[:-4], "--m", "1024", "--n", "1024", "--episodes", "8", "--seeds", "1"],
    ["credit", "--env", "multichain", "--algo", "td", "--m", "1024", "--n", "1024"],
    ["credit", "--env", "multichain", "--algo", "td", "--episodes", "100000", "--seeds", "10"],
    ["credit", "--env", "multichain", "--algo", "td", "--m", "1024", "--n", "1024", "--features", "linear"],
    *_int_rows(CREDIT, ["--m", "--n", "--size"], ("0", "-1", "1000000000", HUGE_INT)),
    *_float_rows(CREDIT, ["--alpha", "--beta", "--lam", "--eta", "--step-exponent", "--gamma"]),
    [*CREDIT, "--alpha", "1000"],
    [*CREDIT, "--alpha", "0"],
    [*CREDIT, "--alpha", "-1"],
    [*CREDIT, "--lam", "2"],
    [*CREDIT, "--eta", "-1"],
    [*CREDIT, "--step-exponent", "-5"],
    [*CREDIT, "--seed", "-1"],
    [*CREDIT, "--seed", HUGE_INT],
    ["credit", "--env", "open-world", "--algo", "td", "--size", "100", "--episodes", "1000", "--seeds", "1000"],
    ["credit", "--maze", "{binary.txt}", "--algo", "td"],
    ["credit", "--maze", "two-room", "--env", "multichain", "--algo", "td"],
    ["credit", "--maze", "three-room", "--algo", "et", "--episodes", "2", "--seeds", "1", "--max-steps", "50"],
    ["credit", "--maze", "three-room", "--algo", "td", "--episodes", "100000", "--seeds", "10"],
    ["credit", "--env", "multichain", "--algo", "td", "--eta", "0.5"],
    ["credit", "--env", "open-world", "--algo", "td", "--features", "linear"],
    # grpi
    *_int_rows(GRPI, ["--num-walks", "--walk-length", "--max-iterations", "--max-steps", "--seed"]),
    *_float_rows(GRPI, ["--epsilon", "--tol", "--gamma"]),
    [*GRPI, "--embed-num-walks", "5"],
    ["grpi", "--maze", "two-room-small", "--method", "state2vec", "--dim", "2", "--num-walks", "20",
     "--walk-length", "20", "--epochs", "100", "--samples", "50", "--lr", "nan"],
    ["grpi", "--maze", "torus", "--method", "pvf", "--dim", "2"],
    # reproduce
    ["reproduce"],
    ["reproduce", "bogus"],
    ["reproduce", "fig4.6", "--seed", "-1"],
    ["reproduce", "fig4.6", "--seed", HUGE_INT],
    ["reproduce", "fig4.6", "--quick", "--out", "{binary.txt}"],
    # export
    ["export", "--settings", "{adir}", "--out", "{out.csv}"],
    ["export", "--settings", "{empty.txt}", "--out", "{out.csv}"],
    ["export", "--settings", "{binary.txt}", "--out", "{out.csv}"],
    ["export", "--settings", "{missing.txt}", "--out", "{out.csv}"],
    ["export", "--settings", "{settings.json}", "--out", "{out.bogus}"],
    ["export", "--settings", "{settings.json}", "--out", "{adir}/"],
    ["export", "--settings", "{settings.json}", "--out", "{out.csv}", "--figure", "bogus"],
    ["export", "--settings", "{settings.json}", "--out", "{out.gif}"],
    ["export", "--settings", "{settings.json}", "--out", "{out.gif}", "--figure", "cr_anim"],
    ["export", "--settings", "{settings.json}", "--out", "{out.csv}", "--figure", "control_rollout"],
    ["export", "--settings", "{settings.json}", "--out", "{out.csv}", "--figure", "mc_rmse"],
    ["export", "--settings", "{settings.json}", "--out", "{out.csv}", "--figure", "control_sweep_chart"],
    ["export", "--settings", "{settings.json}", "--out", "{out.png}", "--figure", "control_mt_returns"],
    ["export", "--settings", "{settings.json}", "--out", "{out.csv}", "--figure", "repr_chart_pca_map"],
    ["export", "--settings", "{settings.json}", "--out", "{out.svg}", "--figure", "deep_run"],
    ["export", "--settings", "{settings.json}", "--out", "{out.csv}", "--figure", "study_fig_*"],
    *_float_rows(["export", "--settings", "{settings.json}", "--out", "{out.png}"], ["--scale"]),
    ["export", "--settings", "{settings.json}", "--out", "{out.png}", "--scale", "0"],
    ["export", "--settings", "{settings.json}", "--out", "{out.png}", "--scale", "-1"],
    ["export", "--settings", "{settings.json}", "--out", "{out.png}", "--scale", "1000"],
    *_int_rows(["export", "--settings", "{settings.json}", "--out", "{out.png}"], ["--width", "--height"]),
    # deep
    *_int_rows(DEEP, ["--frames", "--seeds", "--bin"]),
    *_float_rows(DEEP, ["--lr", "--lam", "--beta"]),
    [*DEEP, "--game", "bogus"],
    [*DEEP, "--seed", "-1"],
    [*DEEP, "--lr"],
    [*DEEP, "--checkpoint", "{adir}"],
    [*DEEP, "--checkpoint", "{binary.txt}"],
]


def _fill(argv, root: Path) -> list[str]:
    out = []
    for a in argv:
        while "{" in a and "}" in a:
            i, j = a.index("{"), a.index("}")
            a = a[:i] + str(root / a[i + 1:j]) + a[j + 1:]
        out.append(a)
    return out


def _row_id(argv) -> str:
    text = " ".join(a if len(a) < 30 else f"<{len(a)} chars>" for a in argv)
    return text or "<no arguments>"


def _strict_json(text: str):
    def refuse(name):
        raise AssertionError(f"{name} in the JSON output")
    return json.loads(text, parse_constant=refuse)


class _OverTime(BaseException):
    """Raised by the timer inside a row that runs past :data:`BOUND` (not an Exception, so
    no handler in the code under test swallows it)."""


def _alarm(signum, frame):
    raise _OverTime


def check_outcome(argv, code, out: str, err: str, cpu_seconds: float) -> None:
    assert code in (0, 2), f"exit {code}: {err[-2000:]}"
    assert "Traceback" not in err, err[-2000:]
    assert cpu_seconds < BOUND, f"{cpu_seconds:.1f} s of CPU"
    if code == 2:
        assert out == "", out[:200]
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), err[:500]
    elif out:
        _strict_json(out)


@pytest.mark.parametrize("argv", ROWS, ids=[_row_id(r) for r in ROWS])
def test_hostile_invocation(argv, files):
    argv = _fill(argv, files)
    out, err = io.StringIO(), io.StringIO()
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, WALL_GUARD)
    start = time.process_time()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(argv)
    except _OverTime:
        pytest.fail(f"still running after {WALL_GUARD:g} s")
    except SystemExit as exit_:          # argparse's --help only
        assert "--help" in argv and exit_.code == 0 and "usage:" in out.getvalue(), err.getvalue()[-2000:]
        return
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    check_outcome(argv, code, out.getvalue(), err.getvalue(), time.process_time() - start)


SUBPROCESS_ROWS = [
    ["--help"],
    ["features", "--help"],             # the README sends users there
    ["values", "--maze", "/dev/zero"],
    ["export", "--settings", "/dev/zero", "--out", "{out.csv}"],
]


@pytest.fixture(scope="module")
def subprocess_outcomes(files, tmp_path_factory):
    """Every subprocess row started at once; ``{row id: (code, stdout, stderr, CPU seconds)}``."""
    logs = tmp_path_factory.mktemp("logs")
    running = {}
    for k, argv in enumerate(SUBPROCESS_ROWS):
        out, err = open(logs / f"{k}.out", "w+"), open(logs / f"{k}.err", "w+")
        proc = subprocess.Popen([sys.executable, "-m", "rlcore", *_fill(argv, files)], cwd=ROOT, text=True,
                                stdout=out, stderr=err)
        running[proc.pid] = (_row_id(argv), proc, out, err)
    outcomes, deadline = {}, time.monotonic() + 3 * WALL_GUARD
    while running:
        for pid in list(running):
            if time.monotonic() > deadline:
                running[pid][1].kill()
            done, status, usage = os.wait4(pid, os.WNOHANG)
            if done:
                key, proc, out, err = running.pop(pid)
                proc.returncode = os.waitstatus_to_exitcode(status)
                out.seek(0), err.seek(0)
                outcomes[key] = (proc.returncode, out.read(), err.read(), usage.ru_utime + usage.ru_stime)
        time.sleep(0.05)
    return outcomes


@pytest.mark.parametrize("argv", SUBPROCESS_ROWS, ids=[_row_id(r) for r in SUBPROCESS_ROWS])
def test_hostile_invocation_in_a_process(argv, subprocess_outcomes):
    code, out, err, cpu_seconds = subprocess_outcomes[_row_id(argv)]
    if "--help" in argv:
        assert code == 0 and "usage:" in out and err == "", err[-2000:]
        return
    check_outcome(argv, code, out, err, cpu_seconds)
