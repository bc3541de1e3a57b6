"""The ``credit`` subcommand: JSON on success, one stderr line and status 2 on bad input."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rlcore.cli import main
from rlcore.environments import multichain_mdp
from rlcore.solvers import random_policy_values

ROOT = Path(__file__).resolve().parent.parent


def test_credit_prints_rmse_stderr_and_values(capsys):
    code = main(["credit", "--env", "multichain", "--m", "2", "--n", "2", "--algo", "et", "--lam", "0.9",
                 "--step-exponent", "0.9", "--episodes", "400", "--seeds", "3"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    mdp = multichain_mdp(2, 2)
    assert len(out["values"]) == mdp.n_states
    np.testing.assert_allclose(out["true_values"], random_policy_values(mdp))
    assert out["rmse"] < 0.1 and out["stderr"] >= 0
    assert np.isclose(out["rmse"], np.mean(out["rmse_per_seed"]))


@pytest.mark.parametrize("args", [
    ["--env", "multichain", "--algo", "td", "--lam", "1.5"],
    ["--env", "multichain", "--algo", "et", "--eta", "-0.2"],
    ["--env", "multichain", "--algo", "td", "--gamma", "1.2"],
    ["--env", "multichain", "--algo", "td", "--alpha", "-1"],
    ["--env", "multichain", "--algo", "td", "--schedule", "constant", "--alpha", "5", "--episodes", "50",
     "--seeds", "1"],
    ["--maze", "no-such-maze", "--algo", "td"],
])
def test_bad_input_exits_2_with_one_line(args, capsys):
    assert main(["credit", *args]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")


def test_process_exit_status_is_2():
    proc = subprocess.run([sys.executable, "-m", "rlcore", "credit", "--env", "multichain", "--algo", "et",
                           "--lam", "2"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.strip() == "error: lambda must be in [0, 1], got 2.0."


def test_diverging_run_says_so(capsys):
    code = main(["credit", "--env", "multichain", "--algo", "td", "--schedule", "constant", "--alpha", "5",
                 "--episodes", "50", "--seeds", "1"])
    assert code == 2
    assert "diverged" in capsys.readouterr().err


def test_step_size_reading_flag_selects_the_learner_reading(capsys):
    """--step-size per-weight gives the per-weight learner's numbers, the default the per-step one's."""
    from rlcore.credit import per_visit, run_prediction, td
    base = ["credit", "--env", "multichain", "--m", "4", "--n", "3", "--algo", "td", "--lam", "0.9",
            "--step-exponent", "0.8", "--episodes", "100", "--seeds", "2"]
    out = {}
    for reading in ("per-step", "per-weight"):
        assert main(base + ["--step-size", reading]) == 0
        out[reading] = json.loads(capsys.readouterr().out)["rmse_per_seed"]
        ref = run_prediction(multichain_mdp(4, 3), [td(0.9, per_visit(0.8), step_size=reading)], [0, 1], 100)
        np.testing.assert_allclose(out[reading], ref.rmse, rtol=1e-12)
    assert not np.allclose(out["per-step"], out["per-weight"])
    assert main(base + ["--step-size", "per-state"]) == 2
