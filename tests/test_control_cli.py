"""``python -m rlcore grpi``: JSON on stdout; bad input -> one line on stderr, exit status 2."""

import json

import numpy as np
import pytest

import rlcore
from rlcore.cli import main
from rlcore.control import expected_steps


def run(capsys, *args):
    code = main(["grpi", *args])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_grpi_prints_the_policy_and_its_steps(capsys):
    args = ("--maze", "two-room-small", "--method", "pvf", "--dim", "10", "--num-walks", "50",
            "--walk-length", "60", "--seed", "3")
    code, out, err = run(capsys, *args)
    assert code == 0, err
    data = json.loads(out)
    mdp = rlcore.load_env("two-room-small")
    assert data["states"] == mdp.coords.tolist()
    assert data["actions"] == ["up", "right", "down", "left"]
    assert len(data["policy"]) == mdp.n_states and set(data["policy"]) <= {0, 1, 2, 3}
    live = ~mdp.terminal
    policy = np.array(data["policy"])
    assert data["exact_avg_steps"] == pytest.approx(expected_steps(mdp, policy)[live].mean())
    optimal = expected_steps(mdp, rlcore.optimal_actions(mdp))[live].mean()
    assert data["optimal_avg_steps"] == pytest.approx(optimal)
    assert 1 <= data["avg_steps"] <= 100 and 1 <= data["lspi_iterations"] <= 20
    # Same seed, same output.
    assert run(capsys, *args)[1] == out


def test_grpi_method_flags_reach_the_method(capsys):
    code, out, err = run(capsys, "--maze", "two-room-small", "--method", "node2vec", "--dim", "8",
                         "--num-walks", "20", "--walk-length", "50", "--q", "1", "--embed-num-walks", "2",
                         "--epochs", "1", "--graph", "true")
    assert code == 0, err
    assert len(json.loads(out)["policy"]) == rlcore.load_env("two-room-small").n_states


def test_grpi_help_works(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["grpi", "--help"])
    assert exit_.value.code == 0
    assert "--num-walks" in capsys.readouterr().out


@pytest.mark.parametrize("args, match", [
    (("--method", "pvf", "--dim", "0"), "dimension"),
    (("--method", "nope", "--dim", "3"), "Unknown method"),
    (("--method", "pvf", "--dim", "3", "--num-walks", "0"), "num_walks"),
    (("--method", "pvf", "--dim", "3", "--seed", "-1"), "seed"),
    (("--method", "pvf", "--dim", "3", "--epsilon", "-1"), "epsilon"),
    (("--method", "pvf", "--dim", "3", "--max-steps", "0"), "horizon"),
    (("--method", "pvf", "--dim", "3", "--embed-num-walks", "3"), "--embed-num-walks does not apply"),
    (("--method", "pvf", "--dim", "50", "--num-walks", "1", "--walk-length", "3"), "states the samples visited"),
    (("--method", "pvf", "--dim", "3", "--graph", "maybe"), "invalid choice"),
])
def test_bad_input_is_one_line_and_status_2(capsys, args, match):
    code, out, err = run(capsys, "--maze", "two-room-small", *args)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and match in err


def test_a_budget_that_never_reaches_the_goal_is_refused(capsys, tmp_path):
    path = tmp_path / "corridor.txt"
    path.write_text("........G\n")
    code, _, err = run(capsys, "--maze", str(path), "--method", "onehot", "--dim", "9", "--num-walks", "1",
                       "--walk-length", "1", "--seed", "1")
    assert code == 2 and "never reached the goal" in err and err.count("\n") == 1


def test_a_maze_without_a_goal_is_refused(capsys, tmp_path):
    path = tmp_path / "nogoal.txt"
    path.write_text("....\n")
    code, _, err = run(capsys, "--maze", str(path), "--method", "onehot", "--dim", "4")
    assert code == 2 and "goal" in err
