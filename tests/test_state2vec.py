"""state2vec (§5.3, eq. 5.9-5.11): trajectories, the optimised objective, training, features."""

import numpy as np
import pytest
from scipy.stats import chi2

import rlcore
from rlcore import FeatureSpec, InputError, compute_features, least_squares_fit
from rlcore.representations import state2vec as s2v


def _corpus(name="two-room-small", walks=20, steps=40, seed=0):
    return s2v.corpus_from_walks(rlcore.load_env(name), walks, steps, np.random.default_rng(seed))


def test_trajectories_follow_the_dynamics_and_stop_at_terminal_states():
    mdp = rlcore.load_env("two-room-small")
    corpus = s2v.corpus_from_walks(mdp, 30, 60, np.random.default_rng(0))
    assert corpus.tokens.shape[0] >= 30 * 60
    states, actions = np.divmod(corpus.tokens, mdp.n_actions)
    P = mdp.P_dense()
    for i in range(corpus.tokens.shape[0] - 1):
        if i + 1 < corpus.end[i]:   # consecutive pairs of one trajectory are real transitions
            assert P[actions[i], states[i], states[i + 1]] > 0
            assert not mdp.terminal[states[i]]
    terminal_positions = np.flatnonzero(mdp.terminal[states])
    assert terminal_positions.size > 0
    assert np.all(corpus.end[terminal_positions] == terminal_positions + 1)   # a terminal ends its trajectory


def _brute_force_loss(W_in, W_out, corpus, weights, noise, negative):
    """-J / total weight by enumerating every (centre, successor) pair within the horizon."""
    X = W_in @ W_out.T
    negatives = -np.logaddexp(0.0, X) @ noise          # E_{n ~ q} log sigma(-x_un), per centre u
    J = total = 0.0
    for i in range(corpus.tokens.shape[0]):
        for k in range(1, len(weights) + 1):
            if i + k >= corpus.end[i]:
                break
            u, v = corpus.tokens[i], corpus.tokens[i + k]
            J += weights[k - 1] * (-np.logaddexp(0.0, -X[u, v]) + negative * negatives[u])
            total += weights[k - 1]
    return -J / total


def _literal_log_likelihood(W_in, W_out, corpus, discount, horizon):
    """sum over pairs of log(gamma^(j-i) sigma(x)): eq. 5.11 as printed (positive pairs)."""
    X = W_in @ W_out.T
    out = 0.0
    for i in range(corpus.tokens.shape[0]):
        for k in range(1, horizon + 1):
            if i + k >= corpus.end[i]:
                break
            out += np.log(discount ** k / (1.0 + np.exp(-X[corpus.tokens[i], corpus.tokens[i + k]])))
    return out


def test_expected_loss_is_the_stated_objective():
    corpus = _corpus(walks=4, steps=25)
    rng = np.random.default_rng(5)
    V = corpus.vocabulary
    noise = s2v.noise_distribution(corpus)
    for weighting in ("discounted", "uniform"):
        weights = s2v.offset_weights(0.8, 6, weighting)
        counts = s2v.cooccurrence(corpus, weights)
        W_in, W_out = rng.normal(size=(V, 3)), rng.normal(size=(V, 3))
        assert s2v.expected_loss(W_in, W_out, counts, noise, 4) == pytest.approx(
            _brute_force_loss(W_in, W_out, corpus, weights, noise, 4), rel=1e-10)
    # Read literally, eq. 5.11's gamma^(j-i) adds a constant to the log-likelihood: the
    # literal objective minus the uniform one does not depend on the embeddings.
    uniform = s2v.cooccurrence(corpus, s2v.offset_weights(0.8, 6, "uniform"))
    gaps = []
    for _ in range(2):
        W_in, W_out = rng.normal(size=(V, 3)), rng.normal(size=(V, 3))
        positive_only = -s2v.expected_loss(W_in, W_out, uniform, noise, 0) * uniform.sum()
        gaps.append(_literal_log_likelihood(W_in, W_out, corpus, 0.8, 6) - positive_only)
    assert gaps[0] == pytest.approx(gaps[1], rel=1e-10)


def test_sampled_offsets_follow_the_discount():
    # One long trajectory: offset k is available from n - k positions, and each
    # position draws k with probability gamma^k / Z, so pair (i, i+k) is trained on in
    # proportion to gamma^k: the expected SGD step is the gradient of J.
    n, horizon, samples = 4000, 8, 4
    corpus = s2v.Corpus(np.arange(n) % 50, np.full(n, n), 50, 1)
    weights = s2v.offset_weights(0.8, horizon, "discounted")
    _, _, offsets = s2v.sample_pairs(corpus, weights, samples, np.random.default_rng(0))
    k = np.arange(1, horizon + 1)
    expected = samples * (n - k) * weights / weights.sum()
    observed = np.bincount(offsets, minlength=horizon + 1)[1:]
    statistic = np.sum((observed - expected) ** 2 / expected)
    assert statistic < chi2.ppf(0.999, horizon - 1)


@pytest.mark.parametrize("weighting", ["discounted", "uniform"])
def test_objective_falls_over_training(weighting):
    corpus = _corpus(walks=40, steps=50)
    _, _, losses = s2v.train_state2vec(corpus, 8, np.random.default_rng(1), horizon=10,
                                       weighting=weighting, epochs=4, track_loss=True)
    assert losses[0] == pytest.approx((1 + 5) * np.log(2))   # Phi' = 0 at the start: every sigma is 1/2
    assert all(b < a + 1e-9 for a, b in zip(losses, losses[1:]))
    assert losses[-1] < 0.7 * losses[0]


def test_features_fit_values_better_than_random():
    mdp = rlcore.load_env("two-room")
    V = rlcore.state_values(mdp, "random")
    d = 10
    ours = least_squares_fit(compute_features(mdp, FeatureSpec.of("state2vec", d, num_walks=150)), V).mse
    random_mse = np.mean([least_squares_fit(compute_features(mdp, FeatureSpec.of("random", d, seed)), V).mse
                          for seed in range(5)])
    assert ours < 0.5 * random_mse


def test_state_features_average_the_actions_and_ignore_rewards():
    maze = rlcore.load_maze("two-room-small")
    spec = FeatureSpec.of("state2vec", 6, seed=7, num_walks=20, walk_length=30, epochs=2)
    base = compute_features(rlcore.maze_to_mdp(maze), spec)
    other_reward = compute_features(rlcore.maze_to_mdp(maze, rlcore.GridDynamics(goal_reward=1.0)), spec)
    np.testing.assert_array_equal(base, other_reward)          # reward-agnostic
    np.testing.assert_array_equal(base, compute_features(rlcore.maze_to_mdp(maze), spec))   # same seed
    Phi = np.arange(12.0).reshape(6, 2)                          # 3 states x 2 actions
    corpus = s2v.Corpus(np.array([0, 1, 2]), np.array([3, 3, 3]), 3, 2)   # (0,0), (0,1), (1,0) seen
    out = s2v.state_features_from_pairs(Phi, corpus, np.full((3, 2), 0.5))
    np.testing.assert_allclose(out, [[1.0, 2.0], [4.0, 5.0], [0.0, 0.0]])


def test_bad_input():
    mdp = rlcore.load_env("two-room-small")
    with pytest.raises(InputError, match="at most"):
        compute_features(mdp, FeatureSpec.of("state2vec", mdp.n_states + 1))
    for bad in ({"discount": 0}, {"discount": 1.5}, {"horizon": 0}, {"weighting": "linear"}, {"negative": 0}):
        with pytest.raises(InputError):
            FeatureSpec.of("state2vec", 4, **bad)
