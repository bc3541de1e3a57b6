"""rlcore.control: LSTD / LSTDQ / LSPI, Q-learning, evaluation and GRPI against exact answers."""

import numpy as np
import pytest

import rlcore
from rlcore import InputError
from rlcore.control import (
    GRPIConfig, SampleTable, block_features, collect, expected_return, expected_steps, grpi, intended_moves,
    linear_q_learning, lspi, lstd, lstdq, optimal_actions, rollout_steps, steps_to_goal, tabular_q_learning,
)
from rlcore.maze import maze_to_mdp, parse_maze


def chain_walk(n: int = 4, success: float = 0.9, gamma: float = 0.9) -> rlcore.FiniteMDP:
    """Lagoudakis & Parr's chain walk (2003, §9.1): actions L (0) and R (1) move one state that
    way w.p. ``success`` and the other way otherwise (staying put at the ends); reward 1 for
    leaving states 2 and 3 of 1..4 (their middle states), 0 elsewhere; no terminal state."""
    P = np.zeros((2, n, n))
    for s in range(n):
        left, right = max(s - 1, 0), min(s + 1, n - 1)
        P[0, s, left] += success
        P[0, s, right] += 1 - success
        P[1, s, right] += success
        P[1, s, left] += 1 - success
    reward = np.zeros(n)
    reward[[1, 2]] = 1.0
    R = np.broadcast_to(reward[None, :, None], (2, n, n)).copy()
    return rlcore.from_dense(P, R, np.zeros(n, dtype=bool), gamma)


def polynomial_features(n: int, degree: int = 2) -> np.ndarray:
    s = np.arange(1, n + 1, dtype=float)
    return np.stack([s ** k for k in range(degree + 1)], axis=1)


@pytest.fixture(scope="module")
def small():
    return rlcore.load_env("two-room-small")


def test_lspi_solves_the_chain_walk_with_polynomial_features():
    mdp = chain_walk()
    optimal = optimal_actions(mdp)
    np.testing.assert_array_equal(optimal, [1, 1, 0, 0])  # R R L L, as Lagoudakis & Parr report
    data = collect(mdp, 10, 500, np.random.default_rng(0))
    result = lspi(block_features(polynomial_features(4), 2), data, 2, epsilon=0.0)
    np.testing.assert_array_equal(result.policy, optimal)
    assert result.converged and result.iterations <= 8


def test_lspi_with_one_hot_features_and_enough_data_is_optimal(small):
    data = collect(small, 400, 200, np.random.default_rng(1))
    result = lspi(block_features(np.eye(small.n_states), small.n_actions), data, small.n_actions)
    q_star = rlcore.q_from_v(small, rlcore.optimal_values(small))
    live = ~small.terminal
    chosen = q_star[np.arange(small.n_states), result.policy]
    # Every state takes an action that value iteration's greedy policy could take (ties allowed) ...
    assert np.all(chosen[live] >= q_star.max(axis=1)[live] - 1e-6)
    # ... so the policy's exact value is V*.
    pi = rlcore.as_policy_matrix(result.policy, small.n_states, small.n_actions)
    np.testing.assert_allclose(rlcore.policy_evaluation(small, pi), rlcore.optimal_values(small), atol=1e-6)


def test_lstd_with_one_hot_features_converges_to_exact_policy_evaluation(small):
    exact = rlcore.random_policy_values(small)
    live = ~small.terminal
    errors = []
    for n_walks in (10, 100, 1000):
        data = collect(small, n_walks, 100, np.random.default_rng(2))
        errors.append(np.max(np.abs(lstd(np.eye(small.n_states), data, epsilon=1e-9) - exact)[live]))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.03 * np.max(np.abs(exact))


def test_lstd_is_the_value_of_the_sampled_model_on_a_hand_made_chain():
    # Two states, one action: 0 -> 1 (reward 1) and 1 -> 1 (reward 0), discount 0.5, ten of each.
    data = rlcore.Transitions(s=np.array([0, 1] * 10), a=np.zeros(20, int), r=np.array([1.0, 0.0] * 10),
                              s_next=np.array([1, 1] * 10), discount=np.full(20, 0.5), episode=np.zeros(20, int))
    # V(1) = 0, V(0) = 1 + 0.5 V(1) = 1.
    np.testing.assert_allclose(lstd(np.eye(2), data, epsilon=0.0), [1.0, 0.0], atol=1e-12)


def test_a_singular_lstdq_system_is_a_clear_error(small):
    data = collect(small, 20, 50, np.random.default_rng(3))
    features = block_features(np.eye(small.n_states), small.n_actions)  # the goal's rows never occur
    with pytest.raises(InputError, match="singular"):
        lstdq(features, SampleTable.of(data, small.n_actions), np.zeros(small.n_states, int), epsilon=0.0)
    with pytest.raises(InputError, match="singular"):
        lstd(np.eye(small.n_states), data, epsilon=0.0)


def test_linear_q_learning_on_one_hot_features_is_tabular_q_learning():
    mdp = chain_walk()
    data = collect(mdp, 2, 300, np.random.default_rng(4))
    Q = tabular_q_learning(data, 4, 2, np.random.default_rng(5), alpha=0.1, epochs=5)
    theta = linear_q_learning(block_features(np.eye(4), 2), data, 2, np.random.default_rng(5), alpha=0.1, epochs=5)
    np.testing.assert_allclose(theta.reshape(2, 4).T, Q, atol=1e-10)


def test_batch_q_learning_approaches_q_star_of_the_chain():
    mdp = chain_walk()
    data = collect(mdp, 4, 500, np.random.default_rng(6))
    Q = tabular_q_learning(data, 4, 2, np.random.default_rng(7), alpha=0.02, epochs=40)
    q_star = rlcore.q_from_v(mdp, rlcore.optimal_values(mdp))
    np.testing.assert_array_equal(np.argmax(Q, axis=1), [1, 1, 0, 0])
    assert np.max(np.abs(Q - q_star)) < 0.1 * np.max(q_star)


HAND_MAZE = "..G"  # states 0, 1 and the goal 2, in one row; action 1 is "right"


def test_exact_steps_of_a_hand_made_policy_worked_out_by_hand():
    mdp = maze_to_mdp(parse_maze(HAND_MAZE))
    right = np.array([1, 1, 1])
    # From cell 1: P(T > 0) = 1, P(T > 1) = 0.1, P(T > 2) = 0.01; from cell 0 two successes are
    # needed: P(T > 0) = P(T > 1) = 1, P(T > 2) = 1 - 0.9^2 = 0.19.
    np.testing.assert_allclose(expected_steps(mdp, right, horizon=3), [2.19, 1.11, 0.0])
    # Uncapped (H = 100 is as good): two geometric(0.9) steps, 2 / 0.9, and one, 1 / 0.9.
    np.testing.assert_allclose(expected_steps(mdp, right, horizon=100), [2 / 0.9, 1 / 0.9, 0.0], atol=1e-12)
    # Reward 100 on arriving within three steps: P(T <= 3) = 0.972 from 0 (2 or 3 successes), 0.999 from 1.
    np.testing.assert_allclose(expected_return(mdp, right, horizon=3), [97.2, 99.9, 0.0])
    # A policy that loops forever (left, into the wall, from cell 0) takes the cap exactly.
    loop = np.array([3, 1, 1])
    assert expected_steps(mdp, loop, horizon=100)[0] == 100.0
    assert rollout_steps(mdp, loop, np.random.default_rng(0), horizon=100)[0] == 100


def test_sampled_rollouts_average_to_the_exact_steps():
    mdp = maze_to_mdp(parse_maze(HAND_MAZE))
    right = np.array([1, 1, 1])
    starts = np.repeat([0, 1], 4000)
    steps = rollout_steps(mdp, right, np.random.default_rng(8), horizon=100, starts=starts)
    exact = expected_steps(mdp, right)[starts]
    se = steps.std() / np.sqrt(steps.size)
    assert abs(steps.mean() - exact.mean()) < 4 * se


def test_steps_to_goal_of_the_optimal_policy(small):
    report = steps_to_goal(small, optimal_actions(small), np.random.default_rng(9))
    assert report.exact_avg_steps == pytest.approx(report.optimal_avg_steps)
    assert report.success == 1.0 and 1.0 <= report.avg_steps < 20


def test_steps_to_goal_compares_with_the_policy_it_is_given_or_solves_for_it(small):
    go_right = np.ones(small.n_states, int)
    solved = steps_to_goal(small, go_right, np.random.default_rng(9))
    given = steps_to_goal(small, go_right, np.random.default_rng(9), optimal_policy=optimal_actions(small))
    assert given == solved
    # another reference policy: the "optimal" figure is its exact steps, the rest unchanged
    other = steps_to_goal(small, go_right, np.random.default_rng(9), optimal_policy=go_right)
    assert other.optimal_avg_steps == pytest.approx(other.exact_avg_steps)
    assert (other.avg_steps, other.exact_avg_steps) == (solved.avg_steps, solved.exact_avg_steps)


def test_a_maze_without_a_goal_is_a_clear_error():
    mdp = maze_to_mdp(parse_maze("...", require_goal=False))
    with pytest.raises(InputError, match="no goal"):
        expected_steps(mdp, np.zeros(3, int))


def test_intended_moves_on_a_hand_made_maze():
    mdp = maze_to_mdp(parse_maze(".#\n.G"))  # states: (0,0)=0, (1,0)=1, (1,1)=2 goal
    # Actions up, right, down, left: from 0 only down moves (to 1); from 1 up (0) and right (goal).
    np.testing.assert_array_equal(intended_moves(mdp), [[-1, -1, 1, -1], [0, 2, -1, -1], [-1, -1, -1, -1]])


def test_node2vec_sampling_with_a_huge_q_only_walks_back_and_forth(small):
    data = collect(small, 30, 60, np.random.default_rng(10), sampling="node2vec", on_goal="stop", p=1.0, q=1e9)
    targets = intended_moves(small)
    assert np.all(targets[data.s, data.a] >= 0)  # never a bump into a wall
    for e in range(30):
        rows = data.episode == e
        visited = np.union1d(data.s[rows], data.s_next[rows])
        assert visited.size <= 2 or small.terminal[data.s_next[rows]][-1]


def test_node2vec_sampling_stop_mode_ends_episodes_at_the_goal(small):
    data = collect(small, 50, 200, np.random.default_rng(11), sampling="node2vec", on_goal="stop")
    ends = np.flatnonzero(small.terminal[data.s_next])
    assert ends.size > 0
    # A transition into the goal is the last of its episode.
    last = np.r_[data.episode[1:] != data.episode[:-1], True]
    assert np.all(last[ends])


def test_estimated_graph_features_use_exactly_the_given_samples(small):
    spec = rlcore.FeatureSpec.of("pvf", 8, seed=5, graph="estimated")
    own = rlcore.compute_features(small, spec)
    # The method's own samples are these walks, drawn first from its seed's Generator.
    data = rlcore.random_walks(small, 100, 100, np.random.default_rng(5))
    np.testing.assert_array_equal(rlcore.compute_features(small, spec, data), own)
    other = rlcore.random_walks(small, 3, 10, np.random.default_rng(6))
    assert not np.allclose(rlcore.compute_features(small, spec, other), own)


def test_state2vec_learns_from_the_given_samples_only(small):
    data = rlcore.random_walks(small, 2, 5, np.random.default_rng(12))
    phi = rlcore.compute_features(small, rlcore.FeatureSpec.of("state2vec", 4, epochs=1), data)
    unseen = np.setdiff1d(np.arange(small.n_states), np.union1d(data.s, data.s_next))
    assert unseen.size > 0 and np.all(phi[unseen] == 0) and np.any(phi != 0)


def test_grpi_same_seed_same_result_and_paired_embeddings(small):
    config = GRPIConfig.of("pvf", 10, num_walks=30, walk_length=50)
    a = grpi(small, config, np.random.default_rng(13))
    b = grpi(small, config, np.random.default_rng(13))
    np.testing.assert_array_equal(a.data.s, b.data.s)
    np.testing.assert_array_equal(a.theta, b.theta)
    np.testing.assert_array_equal(a.policy, b.policy)
    c = grpi(small, config, np.random.default_rng(14))
    assert not np.array_equal(a.data.s, c.data.s)


def test_grpi_with_one_hot_features_reaches_the_optimum(small):
    config = GRPIConfig.of("onehot", small.n_states, num_walks=200, walk_length=100)
    result = grpi(small, config, np.random.default_rng(15))
    steps = expected_steps(small, result.policy)[~small.terminal].mean()
    assert steps == pytest.approx(expected_steps(small, optimal_actions(small))[~small.terminal].mean())


def test_grpi_reports_progress_and_state2vec_uses_its_own_embeddings(small):
    seen = []
    config = GRPIConfig.of("state2vec", 8, {"epochs": 1}, num_walks=30, walk_length=50)
    result = grpi(small, config, np.random.default_rng(16), progress=lambda f, m: seen.append(f))
    assert result.features.shape == (small.n_states * small.n_actions, 8)
    assert seen[0] == 0.0 and seen[-1] == 1.0 and seen == sorted(seen)


def test_grpi_features_given_are_used_as_they_are(small):
    features = block_features(np.eye(small.n_states), small.n_actions)
    config = GRPIConfig.of("pvf", 5, num_walks=50, walk_length=50)
    result = grpi(small, config, np.random.default_rng(17), features=features)
    assert result.features.shape == features.shape and np.array_equal(result.features, features)


def test_grpi_without_reward_in_the_samples_is_documented():
    mdp = maze_to_mdp(parse_maze("........G"))
    result = grpi(mdp, GRPIConfig.of("onehot", 9, num_walks=1, walk_length=1), np.random.default_rng(1))  # starts at 5
    assert result.reward_samples == 0
    np.testing.assert_array_equal(result.theta, 0.0)


@pytest.mark.parametrize("settings, match", [
    (dict(method="nope"), "Unknown method"),
    (dict(dim=0), "dimension"),
    (dict(num_walks=0), "num_walks"),
    (dict(num_walks=10_000, walk_length=10_000), "limited"),
    (dict(epsilon=-1.0), "epsilon"),
    (dict(max_iterations=0), "max_iterations"),
    (dict(graph="maybe"), "graph"),
    (dict(params=(("graph", "true"),)), "GRPIConfig.graph"),
    (dict(method="pvf", construction="embedding"), "no state-action embedding"),
])
def test_bad_configs_are_clear_errors(settings, match):
    with pytest.raises(InputError, match=match):
        GRPIConfig(**settings)


def test_config_is_hashable_and_defaults_are_the_thesis(small):
    # Alg. 1's text: the normalised Laplacian, episodes that stop at the goal, node2vec on the samples.
    a, b = GRPIConfig(), GRPIConfig.of("pvf", 30, {"laplacian": "normalized"})
    assert a == b and hash(a) == hash(b)
    assert a != GRPIConfig.of("pvf", 30, {"laplacian": "combinatorial"})
    assert (a.num_walks, a.walk_length, a.graph, a.on_goal) == (100, 100, "estimated", "stop")
    assert dict(GRPIConfig.of("node2vec", 30).params)["corpus"] == "samples"
    assert (a.lspi_start, a.ties) == ("uniform", "keep")
    assert GRPIConfig.of("node2vec", 30).walk_sampling == "node2vec"
    assert GRPIConfig.of("node2vec", 30).walk_bias == (1.0, 4.0)


def test_a_dimension_beyond_the_states_seen_is_a_clear_error(small):
    with pytest.raises(InputError, match="states the samples visited"):
        grpi(small, GRPIConfig.of("node2vec", 20, num_walks=1, walk_length=3), np.random.default_rng(0))


def test_a_transition_into_a_terminal_state_does_not_bootstrap():
    # One feature, constant 1 everywhere (the terminal state shares it): s0 -> terminal with reward 1,
    # ten times.  Discount 0 on termination gives theta = 1; bootstrapping with gamma would give 10.
    data = rlcore.Transitions(s=np.zeros(10, int), a=np.zeros(10, int), r=np.ones(10), s_next=np.ones(10, int),
                              discount=np.zeros(10), episode=np.arange(10))
    np.testing.assert_allclose(lstd(np.ones((2, 1)), data, epsilon=0.0), [1.0])
    theta = lstdq(np.ones((2, 1)), SampleTable.of(data, 1), np.zeros(2, int), epsilon=0.0)
    np.testing.assert_allclose(theta, [1.0])
