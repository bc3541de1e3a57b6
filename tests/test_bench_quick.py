"""Every benchmark script in bench/ runs in its ``--quick`` mode and prints its figures, so none of
them rots unnoticed (issue 22): a renamed widget key, a changed rlcore signature or a default that
the maze cannot satisfy stops a script here, not on the day someone wants its numbers.

The scripts are found by globbing ``bench/bench_*.py``: a new script without ``--quick`` fails here
(argparse refuses the flag with status 2).  Each one runs in a subprocess from the repository root,
as its docstring tells a reader to run it; the figures are checked by the lines that carry them,
not their values (these are speed measurements on a shared machine).
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCRIPTS = sorted((ROOT / "bench").glob("bench_*.py"))
NUMBER = r"\d[\d,]*(\.\d+)?"

#: Per script, the lines of figures its quick run must print (each a regular expression, searched
#: line by line).  A script not listed must print at least one time or ratio (GENERIC).
FIGURES = {
    "bench_checkpoint.py": [rf"^breakout +{NUMBER} +{NUMBER} +{NUMBER} +{NUMBER} +{NUMBER}$"],
    "bench_budgets.py": [rf"^state2vec +36 +4 +{NUMBER} +{NUMBER} +{NUMBER}$",
                         rf"worst factor between estimate and measurement .*: {NUMBER}",
                         rf"100 x 100 maze .* estimate {NUMBER} s"],
    "bench_chart.py": [rf"^element +{NUMBER} +median {NUMBER} s", rf"st\.plotly_chart / element: {NUMBER}x"],
    "bench_control_page.py": [rf"^two-room-small +pvf +4 +200 +{NUMBER}s +{NUMBER}s +{NUMBER}s +{NUMBER}$",
                              rf"^two-room-small +onehot +26 ", r"pvf +refused by rlcore: d = 40"],
    "bench_credit.py": [rf"speed-up, vectorised float32: {NUMBER}x", rf"run_sweep variant: {NUMBER}x",
                        rf"drawn 12x12 .* summary +{NUMBER} s .* window +{NUMBER} s"],
    "bench_credit_page.py": [rf"slowest interaction per environment: open-world {NUMBER} s, drawn 12x12 {NUMBER} s"],
    "bench_deep.py": [rf"^QET\(0\.95\) +scan 1 seed +{NUMBER} steps/s .*\(scan/loop +{NUMBER}x\)",
                      rf"copy bandwidth 256 MB \(memory\): {NUMBER} GB/s"],
    "bench_deep_bound.py": [rf"^QET\(0\.95\): update alone, ideal C loop",
                            rf"bound of a whole step: {NUMBER} steps/s summed"],
    "bench_editor.py": [rf"server rerun after a click, two-room-small: median {NUMBER} ms",
                        rf"Chromium, click to redrawn maps, two-room-small: median {NUMBER} ms"],
    "bench_engine_agreement.py": [rf"^\| two-room-small \(26\) \| 4 \| {NUMBER} ± ",
                                  r"^\| two-room-small \(26\) \| 64 \| - \(more dimensions than states\)"],
    "bench_estimates.py": [rf"^credit two-room-small et .* time +{NUMBER} s est / +{NUMBER} s = +{NUMBER}",
                           rf"^state2vec .* memory +{NUMBER} MB est / +{NUMBER} MB = +{NUMBER}",
                           rf"gensim two-room-small .* estimate +{NUMBER} s / measured +{NUMBER} s = +{NUMBER}"],
    "bench_export.py": [rf"first PNG 1600x900, Chromium's start included: {NUMBER} s",
                        rf"svg x1, warm browser: {NUMBER} ms", rf"steps view: GIF of {NUMBER} frames {NUMBER} s"],
    "bench_grpi.py": [rf"^pvf +grpi: best {NUMBER} s", rf"^node2vec +grpi: best {NUMBER} s",
                      r"exact avg steps \["],
    "bench_grpi_studies.py": [rf"^  random +median {NUMBER} s per GRPI run",
                              rf"^fig4\.8 quick .*: run {NUMBER} s \+ figure {NUMBER} s"],
    "bench_methods.py": [rf"^state2vec +{NUMBER} s \(default BLAS threads\) +{NUMBER} s \(1 thread\) +MSE"],
    "bench_netmf_agreement.py": [rf"^ +8 \| {NUMBER} ± {NUMBER} \| .*\(netmf {NUMBER} s\)"],
    "bench_node2vec_page.py": [rf"node2vec gensim: {NUMBER} s wall / {NUMBER} s CPU \(cold\).*errors \[\]"],
    "bench_pages.py": [rf"^credit +two-room-small +{NUMBER}s +{NUMBER}s *$",
                       rf"slowest first visit {NUMBER} s .*; slowest cached {NUMBER} s"],
    "bench_parse.py": [rf"^10 MB on one line +10,000,000 +{NUMBER} ms", rf"every hyperparameter .* {NUMBER} ms"],
    "bench_preload_bound.py": [rf"\d+ chunks, medians: as served {NUMBER} s, both {NUMBER} s"],
    "bench_pvf.py": [rf"slider rerun, four-room PVFs: first visit of each d {NUMBER} s",
                     rf"40x40 open grid .* ratio {NUMBER} \[target <= 1\.5\]"],
    "bench_readings.py": [rf"per-weight / per-step: {NUMBER} wall", rf"per-weight is {NUMBER}x faster"],
    "bench_sgns_convergence.py": [rf"^ +20 steps: final {NUMBER}, .* vs previous"],
    "bench_startup.py": [rf"^  rlcore --help +{NUMBER} s +{NUMBER}x import numpy", rf"speed vs lean {NUMBER}x",
                         rf"^  deep +first +{NUMBER} s +{NUMBER}x bare"],
    "bench_studies.py": [rf"^start-up .*: {NUMBER} s wall", rf"^fig4\.9 +quick +{NUMBER} +{NUMBER}$"],
    "bench_walks.py": [rf"warm {NUMBER} s = {NUMBER} M steps/s", rf"default engine .* compute_features {NUMBER}",
                       rf"^  struc2vec: {NUMBER}, {NUMBER} s"],
}
GENERIC = [rf"{NUMBER} ?(s|ms|x)\b"]
#: Scripts too slow for every run, even quick, marked ``slow``: none.  The two deep scripts take
#: 20-40 s quick (JAX compiles each jitted program), which CI affords so that they cannot rot either.
SLOW: set[str] = set()
TIMEOUT = 240


def needs_jax(script: Path) -> bool:
    return re.search(r"^\s*import jax\b", script.read_text(), re.M) is not None


def run(script: Path, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(script), "--quick"], cwd=ROOT, capture_output=True, text=True,
                          timeout=TIMEOUT, env=env)


@pytest.mark.parametrize("script", [pytest.param(s, id=s.name, marks=[pytest.mark.slow] if s.name in SLOW else [])
                                    for s in SCRIPTS])
def test_quick_mode_prints_its_figures(script):
    proc = run(script)
    assert proc.returncode == 0, f"{script.name} --quick: status {proc.returncode}\n{proc.stderr[-3000:]}"
    if needs_jax(script) and importlib.util.find_spec("jax") is None:
        assert "skipped" in proc.stdout and "requirements-deep.txt" in proc.stdout, proc.stdout
        return
    for pattern in FIGURES.get(script.name, GENERIC):
        assert re.search(pattern, proc.stdout, re.M), f"{script.name} --quick printed no line like {pattern!r}:\n" \
                                                      f"{proc.stdout[-3000:]}"


def test_every_listed_script_exists():
    """A renamed script keeps its figures' check (or the entry is dropped on purpose)."""
    assert set(FIGURES) <= {s.name for s in SCRIPTS}


@pytest.mark.parametrize("script", [s for s in SCRIPTS if needs_jax(s)], ids=lambda s: s.name)
def test_deep_scripts_say_why_they_skip_without_jax(script, tmp_path):
    """A ``jax`` that fails to import stands in for a machine without the optional deep stack."""
    (tmp_path / "jax").mkdir()
    (tmp_path / "jax" / "__init__.py").write_text("raise ImportError('no jax here')\n")
    proc = run(script, env={**os.environ, "PYTHONPATH": str(tmp_path)})
    assert proc.returncode == 0, proc.stderr
    assert "skipped" in proc.stdout and "pip install -r requirements-deep.txt" in proc.stdout, proc.stdout
    assert "Traceback" not in proc.stderr
