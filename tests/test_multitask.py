"""rlcore.control.multitask: tasks on one maze share the state indexing and one representation."""

import numpy as np
import pytest

from rlcore import InputError
from rlcore.control import average_return, optimal_actions
from rlcore.control.multitask import (
    Task, exploration_mdp, four_room, run_tasks, section54_config, shared_features, task_maze,
    task_mdps,
)
from rlcore.maze import cell_kinds, parse_maze
from rlcore.representations import FeatureSpec

SMALL = parse_maze("""
#######
#..#..#
#.....#
#..#.G#
#######
""", "small")
SMALL_TASKS = (Task("right", goals=((3, 5),)), Task("left", goals=((1, 1),), dangers=((2, 2),)))


def test_the_four_room_task_set_shares_the_state_indexing():
    maze, tasks = four_room()
    mdps = task_mdps(maze, tasks)
    explore = exploration_mdp(maze)
    assert explore.n_states == 104 and not explore.terminal.any() and maze.shape == (13, 13)  # 169 cells
    for task, mdp in zip(tasks, mdps):
        np.testing.assert_array_equal(mdp.coords, explore.coords)
        goals = {tuple(c) for c in mdp.coords[mdp.terminal]}
        assert goals == set(task.goals)
        kinds = cell_kinds(task_maze(maze, task))
        assert {tuple(c) for c in mdp.coords[kinds == "X"]} == set(task.dangers)
        # Same moves everywhere but out of the goal (absorbing in this task only).
        live = ~mdp.terminal
        for a in range(4):
            np.testing.assert_allclose(mdp.P[a].toarray()[live], explore.P[a].toarray()[live])
    assert len({t.goals for t in tasks}) == len(tasks)  # every task its own goal
    assert (11, 11) in tasks[0].goals and not tasks[0].dangers  # (a): one goal at the corner


def test_danger_cells_cost_ten_and_goals_pay_a_hundred():
    mdp = task_mdps(SMALL, SMALL_TASKS)[1]
    index = {tuple(c): i for i, c in enumerate(mdp.coords)}
    # From (2, 1) moving right (action 1) enters the danger cell (2, 2) w.p. 0.9.
    assert mdp.R[index[(2, 1)], 1] == pytest.approx(0.9 * -10.0)
    # From (1, 2) moving left enters the goal (1, 1) w.p. 0.9.
    assert mdp.R[index[(1, 2)], 3] == pytest.approx(0.9 * 100.0)
    assert mdp.terminal[index[(1, 1)]] and not mdp.terminal[index[(2, 2)]]


def test_bad_tasks_are_clear_errors():
    with pytest.raises(InputError, match="wall"):
        task_maze(SMALL, Task("t", goals=((0, 0),)))
    with pytest.raises(InputError, match="both"):
        Task("t", goals=((1, 1),), dangers=((1, 1),))
    with pytest.raises(InputError, match="at least one goal"):
        Task("t", goals=())


def test_one_representation_serves_every_task_and_onehot_reaches_the_optimum():
    config = section54_config("onehot", 13, num_walks=100, walk_length=100)
    result = run_tasks(SMALL, SMALL_TASKS, config, np.random.default_rng(0), n_walks=20, walk_length=30)
    for outcome in result.outcomes:
        assert outcome.result.features is result.features or np.shares_memory(outcome.result.features,
                                                                              result.features)
        np.testing.assert_allclose(outcome.optimal_return,
                                   average_return(outcome.mdp, optimal_actions(outcome.mdp)))
        assert outcome.average_return == pytest.approx(outcome.optimal_return, abs=1e-6)
        assert outcome.q.shape == (13, 4) and outcome.policy.shape == (13,)


def test_state2vec_is_learned_from_goal_free_exploration_and_reused():
    rng = np.random.default_rng(3)
    explore = exploration_mdp(SMALL)
    spec = FeatureSpec.of("state2vec", 8, epochs=1)
    phi = shared_features(explore, spec, rng, n_walks=10, walk_length=40)
    assert phi.shape == (13 * 4, 8)
    # The goal cell of task "right" is ordinary in exploration: its pairs are embedded (non-zero rows).
    goal = [i for i, c in enumerate(explore.coords) if tuple(c) == (3, 5)][0]
    assert np.all(np.abs(phi[goal * 4:(goal + 1) * 4]).sum(axis=1) > 0)
    config = section54_config("state2vec", 8, {"epochs": 1}, num_walks=10, walk_length=50)
    a = run_tasks(SMALL, SMALL_TASKS, config, np.random.default_rng(5), n_walks=10, walk_length=40)
    b = run_tasks(SMALL, SMALL_TASKS, config, np.random.default_rng(5), n_walks=10, walk_length=40)
    np.testing.assert_array_equal(a.features, b.features)
    assert a.returns() == b.returns()
    # Paired: another method at the same seed sees the same per-task samples.
    c = run_tasks(SMALL, SMALL_TASKS, section54_config("onehot", 13, num_walks=10, walk_length=50),
                  np.random.default_rng(5), n_walks=10, walk_length=40)
    for x, y in zip(a.outcomes, c.outcomes):
        np.testing.assert_array_equal(x.result.data.s, y.result.data.s)
        np.testing.assert_array_equal(x.result.data.a, y.result.data.a)


def test_given_features_are_shared_as_they_are():
    maze, tasks = four_room()
    phi = np.random.default_rng(0).normal(size=(104 * 4, 12))
    result = run_tasks(maze, tasks[:2], section54_config("random", 12, num_walks=5, walk_length=50),
                       np.random.default_rng(1), features=phi)
    np.testing.assert_array_equal(result.features, phi)
    assert [o.task.name for o in result.outcomes] == ["a", "b"]
    assert all(o.result.features.shape == (416, 12) for o in result.outcomes)
