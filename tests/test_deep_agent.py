"""Deep Q(lambda) / QET(lambda): the eta = 1 reduction and the tabular special case."""

import numpy as np
import pytest

jax = pytest.importorskip("jax")
import jax.numpy as jnp  # noqa: E402
import optax  # noqa: E402

from rlcore.credit import ControlConfig  # noqa: E402
from rlcore.credit.q_lambda import QLearner  # noqa: E402
from rlcore.deep import agent, minatar, network  # noqa: E402
from rlcore.deep.config import DeepConfig  # noqa: E402
from rlcore.environments import open_world_mdp  # noqa: E402
from rlcore.sampling import TransitionTable  # noqa: E402


def _stream(mdp, n, seed):
    """``n`` transitions of a random policy; on termination ``S'`` is the next episode's start (§6.4.4)."""
    rng = np.random.default_rng(seed)
    table = TransitionTable.of(mdp)
    start = mdp.start_distribution()
    s = int(rng.choice(mdp.n_states, p=start))
    for _ in range(n):
        a = int(rng.integers(mdp.n_actions))
        s2, r, disc = table.step(np.array([s]), np.array([a]), rng.random(1), rng.random(1))
        s2, r, disc = int(s2[0]), float(r[0]), float(disc[0])
        if disc == 0.0:
            s2 = int(rng.choice(mdp.n_states, p=start))
        yield s, a, r, disc, s2
        s = s2


@pytest.mark.parametrize("eta", [0.0, 0.5, 1.0])
def test_tabular_special_case_matches_rlcore_credit(eta):
    """One-hot features, no torso, plain steps: the JAX update is rlcore.credit's QLearner update."""
    mdp = open_world_mdp(size=3, gamma=0.9)
    S, A = mdp.n_states, mdp.n_actions
    alpha, beta, lam = 0.3, 0.2, 0.8
    ref = QLearner([ControlConfig(lam=lam, eta=eta, alpha=alpha, beta=beta)], mdp)
    if eta == 1.0:          # make the reference learn Theta too, so both paths are compared
        ref.expected, ref.theta_rows = True, np.zeros((A * S * A, A * S))
    cfg = DeepConfig(eta=eta, lam=lam, beta=beta, gamma=0.9, transform="sgd", expected_transform="sgd")
    params = {"torso": {}, "head": jnp.zeros((A, S), jnp.float32)}
    learner = agent.init_learner(cfg, params, expected=True)
    step = jax.jit(lambda l, *t: agent.update(cfg, network.autodiff_model(network.one_hot_features(S)), l, alpha, *t, expected=True))
    v, gamma_prev = 0.0, 0.0
    for t, (s, a, r, disc, s2) in enumerate(_stream(mdp, 400, seed=1)):
        v_ref = ref.update(np.array([s]), np.array([a]), np.array([r]), np.array([disc]), np.array([s2]),
                           np.array([gamma_prev]), np.array([v]))
        learner, q_next = step(learner, s, a, r, disc, s2, gamma_prev, v)
        np.testing.assert_allclose(float(q_next.max()), v_ref[0], rtol=1e-4, atol=1e-5, err_msg=f"step {t}")
        v, gamma_prev = float(v_ref[0]), disc
    np.testing.assert_allclose(np.asarray(learner.params["head"]).ravel(), ref.w[0], rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(np.asarray(learner.trace["head"]).ravel(), ref.y[0] if ref.expected else ref.e[0],
                               rtol=1e-4, atol=1e-5)
    assert np.abs(ref.w).max() > 0.05            # the runs learned something to compare


def _minatar_transitions(game, n, seed):
    key = jax.random.PRNGKey(seed)
    state = minatar.env_reset(game, key)
    obs = game.observe(state.game)
    rng = np.random.default_rng(seed)
    for _ in range(n):
        key, k = jax.random.split(key)
        a = int(rng.integers(game.n_actions))
        state, obs2, r, done = minatar.env_step(game, k, state, a)
        yield obs, a, float(r), 0.0 if bool(done) else 0.995, obs2
        obs = obs2


@pytest.mark.parametrize("game", [minatar.BREAKOUT, minatar.SPACE_INVADERS])
def test_gradient_by_hand_is_autodiff(game):
    """network.q_and_grad (the chain rule written out) against jax.vjp of network.features."""
    params = network.init_params(jax.random.PRNGKey(1), game.obs_shape, game.n_actions)
    params["torso"] = {**params["torso"], "conv_b": jnp.full(16, 0.05), "dense_b": jnp.full(128, 0.02)}
    by_hand, auto = jax.jit(network.q_and_grad), jax.jit(network.autodiff_model(network.features))
    checked = 0
    for obs, a, _, _, obs2 in _minatar_transitions(game, 12, seed=4):
        (q1, x1, g1), (q2, x2, g2) = by_hand(params, obs, obs2, a), auto(params, obs, obs2, a)
        np.testing.assert_allclose(np.asarray(q1), np.asarray(q2), rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(np.asarray(x1), np.asarray(x2), rtol=1e-5, atol=1e-6)
        for u, w in zip(jax.tree.leaves(g1), jax.tree.leaves(g2)):
            np.testing.assert_allclose(np.asarray(u), np.asarray(w), rtol=1e-5, atol=1e-6)
        checked += int(np.abs(np.asarray(g1["torso"]["conv_w"])).max() > 0)
    assert checked >= 10                      # the torso's gradient was not trivially zero


def test_adam_written_out_is_optax():
    cfg = DeepConfig()
    tree = {"a": jnp.zeros((5, 3)), "b": jnp.zeros(4)}
    tx = optax.scale_by_adam(cfg.b1, cfg.b2, cfg.adam_eps)
    ours = theirs = tx.init(tree)
    rng = np.random.default_rng(0)
    for _ in range(30):
        u = jax.tree.map(lambda x: jnp.asarray(rng.normal(size=x.shape) * 10 ** rng.uniform(-4, 1), jnp.float32), tree)
        out1, ours = agent.transform_update("adam", cfg, u, ours)
        out2, theirs = tx.update(u, theirs)
        for x, y in zip(jax.tree.leaves(out1), jax.tree.leaves(out2)):
            np.testing.assert_allclose(np.asarray(x), np.asarray(y), rtol=2e-6, atol=1e-7)
    assert int(ours.count) == 30
    same, _ = agent.transform_update("sgd", cfg, tree, optax.EmptyState())
    assert same is tree


def test_qet_with_eta_one_is_q_lambda_update_for_update():
    game = minatar.BREAKOUT
    params = network.init_params(jax.random.PRNGKey(0), game.obs_shape, game.n_actions)
    cfg = DeepConfig(eta=1.0)
    q_path = agent.init_learner(cfg, params, expected=False)
    qet_path = agent.init_learner(cfg, params, expected=True)
    run = {flag: jax.jit(lambda l, *t, flag=flag: agent.update(cfg, network.q_and_grad, l, 1e-3, *t, expected=flag))
           for flag in (False, True)}
    v = gamma_prev = 0.0
    for obs, a, r, disc, obs2 in _minatar_transitions(game, 60, seed=2):
        q_path, q_next = run[False](q_path, obs, a, r, disc, obs2, gamma_prev, v)
        qet_path, q_next2 = run[True](qet_path, obs, a, r, disc, obs2, gamma_prev, v)
        np.testing.assert_allclose(np.asarray(q_next), np.asarray(q_next2), rtol=1e-6, atol=1e-7)
        v, gamma_prev = float(q_next.max()), disc
    for x, y in zip(jax.tree.leaves(q_path.params), jax.tree.leaves(qet_path.params)):
        np.testing.assert_allclose(np.asarray(x), np.asarray(y), rtol=1e-6, atol=1e-7)
    assert float(jnp.abs(qet_path.theta).max()) > 0        # Theta was learned, yet ignored
    moved = max(float(jnp.abs(x - y).max()) for x, y in zip(jax.tree.leaves(q_path.params), jax.tree.leaves(params)))
    assert moved > 1e-3


def test_qet_differs_from_q_lambda_with_eta_zero():
    game = minatar.BREAKOUT
    params = network.init_params(jax.random.PRNGKey(0), game.obs_shape, game.n_actions)
    learners = {eta: agent.init_learner(DeepConfig(eta=eta), params) for eta in (0.0, 1.0)}
    v = {0.0: 0.0, 1.0: 0.0}
    gamma_prev = 0.0
    for obs, a, r, disc, obs2 in _minatar_transitions(game, 30, seed=2):
        for eta in learners:
            learners[eta], q_next = agent.update(DeepConfig(eta=eta), network.q_and_grad, learners[eta], 1e-3,
                                                 obs, a, r, disc, obs2, gamma_prev, v[eta])
            v[eta] = float(q_next.max())
        gamma_prev = disc
    head = lambda eta: np.asarray(learners[eta].params["head"])
    assert np.abs(head(0.0) - head(1.0)).max() > 1e-6
    # the torso's trace is accumulating in both: only the head's trace is replaced by z
    assert learners[0.0].theta.shape == (3, 129, 3, 129) and learners[1.0].theta.shape == (0,)


def test_epsilon_schedule_and_greedy_ties():
    cfg = DeepConfig()
    eps = 1.0
    for _ in range(500):
        eps = agent.next_epsilon(cfg, eps)
    assert abs(eps - (0.01 + 0.99 * 0.99 ** 500)) < 1e-9
    keys = jax.random.split(jax.random.PRNGKey(0), 400)
    picks = jax.vmap(lambda k: agent.epsilon_greedy(k, jnp.array([1.0, 3.0, 3.0, 0.0]), 0.0))(keys)
    counts = np.bincount(np.asarray(picks), minlength=4)
    assert counts[0] == counts[3] == 0 and min(counts[1], counts[2]) > 150
