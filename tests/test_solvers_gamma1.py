"""gamma = 1 needs reachable terminals: the exact solvers refuse, with a clear message, where
the values are infinite or undefined, and stay exact where every episode ends."""

from __future__ import annotations

import numpy as np
import pytest

from rlcore import InputError, load_env
from rlcore.cli import main
from rlcore.maze import maze_to_mdp, parse_maze
from rlcore.solvers import (
    iterative_policy_evaluation,
    optimal_values,
    policy_evaluation,
    random_policy_values,
    state_values,
    states_without_terminal,
    successor_representation,
)

#: The left room holds the goal; the right room is closed and holds an X cell, so under
#: every policy its states never end and (walking into X again and again) V = -inf.
GOAL_LESS_ROOM = "#########\n#..G#...#\n#...#.X.#\n#########\n"


def _with_gamma(gamma):
    from dataclasses import replace

    return replace(maze_to_mdp(parse_maze(GOAL_LESS_ROOM, "goal-less room")), gamma=gamma)


@pytest.mark.parametrize("name", ["torus", "tree"])
@pytest.mark.parametrize("policy", ["random", "optimal"])
def test_graphs_without_terminal_are_refused_at_gamma_one(name, policy):
    mdp = load_env(name, 1.0)
    with pytest.raises(InputError, match=r"gamma = 1 .* from 80 of 80|gamma = 1 .* from 64 of 64"):
        state_values(mdp, policy)


def test_goal_less_room_names_its_states():
    mdp = _with_gamma(1.0)
    right_room = {(1, 5), (1, 6), (1, 7), (2, 5), (2, 6), (2, 7)}
    stuck = {tuple(mdp.coords[s]) for s in states_without_terminal(mdp, sum(mdp.P))}
    assert stuck == right_room
    for policy in ("random", "optimal"):
        with pytest.raises(InputError, match=r"from 6 of 12 states, e\.g\. \(1, 5\); use gamma < 1"):
            state_values(mdp, policy)
    with pytest.raises(InputError):
        iterative_policy_evaluation(mdp, mdp.uniform_policy())
    with pytest.raises(InputError):
        successor_representation(mdp)


def test_below_one_the_same_maze_is_solved():
    """With gamma < 1 nothing changes: the right room's values are finite and negative (X)."""
    mdp = _with_gamma(0.9)
    v = random_policy_values(mdp)
    assert np.all(np.isfinite(v))
    assert np.allclose(v, iterative_policy_evaluation(mdp, mdp.uniform_policy()), atol=1e-8)


def test_proper_maze_at_gamma_one_stays_exact():
    """On the four-room every state reaches the goal: at gamma = 1 the optimal value is the goal
    reward everywhere (no discount, success only delays), and the exact and iterative
    evaluations of the random policy agree."""
    mdp = load_env("four-room", 1.0)
    goal_reward = float(max(r.max() for r in mdp.R_sas))
    assert np.allclose(optimal_values(mdp)[~mdp.terminal], goal_reward, atol=1e-6)
    pi = mdp.uniform_policy()
    assert np.allclose(policy_evaluation(mdp, pi), iterative_policy_evaluation(mdp, pi), atol=1e-6)


def test_improper_policy_refused_where_a_proper_one_exists():
    """A policy that only ever moves up never reaches the four-room's goal from the top row."""
    mdp = load_env("four-room", 1.0)
    up = np.zeros((mdp.n_states, mdp.n_actions))
    up[:, 0] = 1.0
    with pytest.raises(InputError, match="under this policy"):
        policy_evaluation(mdp, up)


@pytest.mark.parametrize("maze", ["torus", "tree"])
def test_cli_values_at_gamma_one_exits_2(maze, capsys):
    assert main(["values", "--maze", maze, "--gamma", "1", "--policy", "optimal"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "gamma < 1" in err
