"""The JAX MinAtar games against the reference ``minatar`` package, frame for frame."""

import numpy as np
import pytest

jax = pytest.importorskip("jax")
minatar_breakout = pytest.importorskip("minatar.environments.breakout")
minatar_invaders = pytest.importorskip("minatar.environments.space_invaders")

import jax.numpy as jnp  # noqa: E402

from rlcore.deep import minatar as games  # noqa: E402


def _breakout_from(ref) -> games.BreakoutState:
    i = lambda v: jnp.asarray(int(v), jnp.int32)
    return games.BreakoutState(i(ref.ball_x), i(ref.ball_y), i(ref.ball_dir), i(ref.pos),
                               jnp.asarray(ref.brick_map.astype(bool)), jnp.asarray(bool(ref.strike)),
                               i(ref.last_x), i(ref.last_y))


@pytest.mark.parametrize("game, module, from_ref", [
    (games.BREAKOUT, minatar_breakout, _breakout_from),
    (games.SPACE_INVADERS, minatar_invaders, lambda ref: games.invaders_reset()),
])
def test_game_matches_minatar_on_random_actions(game, module, from_ref):
    """Both implementations see the same actions; after each reset the JAX state is
    copied from the reference's (its only randomness, Breakout's start side)."""
    rng = np.random.default_rng(3)
    ref = module.Env()
    ref.random = np.random.RandomState(3)
    ref.reset()
    step = jax.jit(game.step)
    observe = jax.jit(game.observe)
    state = from_ref(ref)
    episodes, total_reward = 0, 0.0
    for t in range(1500):
        a = int(rng.choice(game.actions))
        r_ref, done_ref = ref.act(a)
        state, r, done = step(state, a)
        assert float(r) == r_ref, t
        assert bool(done) == done_ref, t
        np.testing.assert_array_equal(np.asarray(observe(state)), ref.state(), err_msg=f"frame {t}")
        total_reward += r_ref
        if done_ref:
            episodes += 1
            ref.reset()
            state = from_ref(ref)
    assert episodes >= 5 and total_reward > 0      # the comparison covered endings and rewards


def test_env_step_resets_on_termination_and_sticks():
    game = games.BREAKOUT
    key = jax.random.PRNGKey(0)
    state = games.env_reset(game, key)
    ends = 0
    for t in range(300):
        key, k = jax.random.split(key)
        state, frame, r, done = games.env_step(game, k, state, 0, sticky=0.0)
        if bool(done):
            ends += 1
            assert int(state.game.ball_y) == 3 and bool(state.game.bricks[1:4].all())
            assert frame.shape == (10, 10, 4)
    assert ends >= 1
    # with sticky = 1 the first action (0 after reset) is repeated forever: paddle stays put
    state = games.env_reset(game, key)
    for _ in range(3):
        state, *_ = games.env_step(game, key, state, 2, sticky=1.0)
    assert int(state.game.pos) == 4
