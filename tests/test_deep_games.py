"""The JAX MinAtar games against the reference ``minatar`` package, frame for frame.

Breakout and Space Invaders draw no random numbers while they run, so both sides just
see the same actions.  Freeway, Asterix and Seaquest spawn at random: the reference's
``RandomState`` is wrapped so that every number it hands out is recorded, and the same
numbers are fed to the JAX step as its uniforms ``u`` (a ``rand()`` as itself, a
``randint(low, high)`` value ``v`` as the midpoint ``(v - low + 1/2) / (high - low)``
of the interval the JAX game maps to ``v``).  So the whole game, spawns included, is
compared: reward, termination and every channel of every frame.
"""

import numpy as np
import pytest

jax = pytest.importorskip("jax")
minatar_breakout = pytest.importorskip("minatar.environments.breakout")
minatar_invaders = pytest.importorskip("minatar.environments.space_invaders")
minatar_freeway = pytest.importorskip("minatar.environments.freeway")
minatar_asterix = pytest.importorskip("minatar.environments.asterix")
minatar_seaquest = pytest.importorskip("minatar.environments.seaquest")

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
        state, r, done = step(state, a, None)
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


class _Recorder:
    """A ``RandomState`` for the reference game that keeps, as uniforms, what it hands out."""

    def __init__(self, seed: int):
        self._random = np.random.RandomState(seed)
        self.uniforms: list[float] = []

    def rand(self, *size):
        v = self._random.rand(*size)
        self.uniforms.extend(np.atleast_1d(v).tolist())
        return v

    def randint(self, low, high=None, size=None):
        v = self._random.randint(low, high, size)
        lo, hi = (0, low) if high is None else (low, high)
        self.uniforms.extend(((np.atleast_1d(v) - lo + 0.5) / (hi - lo)).tolist())
        return v

    def take(self) -> list[float]:
        out, self.uniforms = self.uniforms, []
        return out


def _freeway_from(ref):
    i = lambda v: jnp.asarray(v, jnp.int32)
    cars = np.array(ref.cars)
    return games.freeway.FreewayState(i(ref.pos), i(ref.move_timer), i(ref.terminate_timer), i(cars[:, 0]),
                                      i(cars[:, 2]), i(cars[:, 3]))


def _asterix_from(ref):
    i = lambda v: jnp.asarray(v, jnp.int32)
    ents = [e if e is not None else [0, 0, False, False] for e in ref.entities]
    alive = [e is not None for e in ref.entities]
    col = lambda k, t: jnp.asarray([e[k] for e in ents], t)
    return games.asterix.AsterixState(i(ref.player_x), i(ref.player_y), jnp.asarray(alive), col(0, jnp.int32),
                                      col(2, bool), col(3, bool), i(ref.spawn_speed), i(ref.spawn_timer),
                                      i(ref.move_speed), i(ref.move_timer), i(ref.ramp_timer), i(ref.ramp_index))


def _replay(game, module, from_ref, fresh, place, perturbations, action_p, steps, seed):
    """Run the reference and the JAX game side by side on the same actions and random numbers.

    After each reset the JAX start is checked against the reference's, then the
    episode's perturbation (a dict of reference attributes, e.g. a late difficulty
    level) is applied to the reference and copied into the JAX state with ``from_ref``.
    ``fresh(numbers)`` is the JAX start from the numbers the reference's reset drew.
    ``place(numbers)`` is the offset in ``u`` of the numbers the reference drew in a
    frame.  Returns (episodes ended, total reward)."""
    rng = np.random.default_rng(seed)
    ref = module.Env()
    ref.random = _Recorder(seed)
    step, observe = jax.jit(game.step), jax.jit(game.observe)

    def start(episode):
        ref.reset()
        drawn = ref.random.take()
        np.testing.assert_array_equal(np.asarray(observe(fresh(jnp.asarray(drawn, jnp.float32)))), ref.state(), err_msg="reset")
        for name, value in perturbations[episode % len(perturbations)].items():
            setattr(ref, name, value)
        return from_ref(ref)

    state, episodes, total = start(0), 0, 0.0
    for t in range(steps):
        a = int(rng.choice(game.actions, p=action_p))
        u = rng.random(game.n_uniforms)        # filler, unused where the reference drew nothing
        r_ref, done_ref = ref.act(a)
        drawn = ref.random.take()
        at = place(drawn)
        u[at:at + len(drawn)] = drawn
        state, r, done = step(state, a, jnp.asarray(u, jnp.float32))
        assert (float(r), bool(done)) == (r_ref, done_ref), t
        np.testing.assert_array_equal(np.asarray(observe(state)), ref.state(), err_msg=f"frame {t}")
        total += r_ref
        if done_ref:
            episodes += 1
            state = start(episodes)
    return episodes, total


def test_freeway_matches_minatar_with_replayed_spawns():
    """Freeway with the reference's car speeds replayed; episodes shortened to 150-250
    frames (the time limit is 2500) so that the time-limit ending is compared too, and a
    mostly-up policy so that crossings (reward and redrawn cars) happen."""
    game = games.FREEWAY
    episodes, total = _replay(game, minatar_freeway, _freeway_from, games.freeway.start, lambda drawn: 0,
                              [{"terminate_timer": 150}, {"terminate_timer": 250}], [0.3, 0.6, 0.1], 800, seed=1)
    assert episodes >= 3 and total >= 3


def test_asterix_matches_minatar_with_replayed_spawns():
    """Asterix with the reference's spawns replayed (side, gold, slot among the free ones);
    every other episode starts at a late difficulty level (a spawn every 2 frames, all
    eight rows filling up) so that ramping and the no-free-slot case are compared."""
    game = games.ASTERIX
    late = {"spawn_speed": 2, "move_speed": 2, "ramp_index": 7, "ramp_timer": 4}
    episodes, total = _replay(game, minatar_asterix, _asterix_from, lambda drawn: games.asterix.reset(), lambda drawn: 0, [{}, late],
                              None, 800, seed=2)
    assert episodes >= 5 and total >= 3


def _pieces(entries, capacity, sub=None):
    """A minatar list of ``[x, y, right, timer?, shot?]`` as a Seaquest ``Pieces`` array."""
    sea = games.seaquest
    rows = [list(e) + [0] * (5 - len(e)) for e in entries]
    pad = capacity - len(rows)
    col = lambda k, t: jnp.asarray([r[k] for r in rows] + [0] * pad, t)
    kinds = sub if sub is not None else [False] * len(rows)
    return sea.Pieces(jnp.arange(capacity) < len(rows), col(0, jnp.int32), col(1, jnp.int32), col(2, bool),
                      col(3, jnp.int32), col(4, jnp.int32), jnp.asarray(list(kinds) + [False] * pad))


def _seaquest_from(ref):
    """The reference state as a JAX state; fish and subs in one array, fish first (each kind in order)."""
    sea = games.seaquest
    i = lambda v: jnp.asarray(v, jnp.int32)
    enemies = _pieces(ref.e_fish + ref.e_subs, sea.N_ENEMIES, [False] * len(ref.e_fish) + [True] * len(ref.e_subs))
    return sea.SeaquestState(i(ref.sub_x), i(ref.sub_y), jnp.asarray(bool(ref.sub_or)), i(ref.oxygen),
                             i(ref.diver_count), i(ref.shot_timer), jnp.asarray(bool(ref.surface)),
                             i(ref.e_spawn_speed), i(ref.e_spawn_timer), i(ref.d_spawn_timer), i(ref.move_speed),
                             i(ref.ramp_index), _pieces(ref.f_bullets, sea.N_BULLETS),
                             _pieces(ref.e_bullets, sea.N_ENEMIES), enemies, _pieces(ref.divers, sea.N_DIVERS))


def _seaquest_place(drawn) -> int:
    """An enemy spawn draws three numbers (u0-u2), a diver two (u3-u4), both five."""
    return 3 if len(drawn) == 2 else 0


def test_seaquest_matches_minatar_with_replayed_spawns():
    """Seaquest with the reference's spawns replayed.  Episodes start in turn from the
    start, just below the surface with six divers aboard (the full-surfacing reward and
    the diver count minatar leaves at -1), low on oxygen (its ending), and at a late
    difficulty level with three divers aboard (spawns every 3 frames, so that many fish,
    subs and bullets meet in one frame)."""
    game = games.SEAQUEST
    episodes, total = _replay(game, minatar_seaquest, _seaquest_from, lambda drawn: games.seaquest.reset(),
                              _seaquest_place, [{}, {"sub_y": 1, "diver_count": 6, "oxygen": 150},
                                                {"sub_y": 3, "oxygen": 12, "diver_count": 1},
                                                {"e_spawn_speed": 3, "move_speed": 2, "diver_count": 3,
                                                 "ramp_index": 9}],
                              [0.1, 0.15, 0.15, 0.15, 0.15, 0.3], 800, seed=4)
    assert episodes >= 8 and total >= 3
