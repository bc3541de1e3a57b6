"""MinAtar games in JAX (Young & Tian 2019): the five games, 10 x 10 x k frames.

Breakout and Space Invaders are here; Freeway, Asterix and Seaquest, which draw random
spawns while they run, are in :mod:`rlcore.deep.games`.  Each game is a pure transition
``step(state, action, u) -> (state, reward, terminal)`` on a small pytree of integer
and boolean arrays, where ``u`` holds the frame's ``n_uniforms`` uniform numbers (none
for the two deterministic games), a ``reset(key)`` and an ``observe(state)``
that returns the ``10 x 10 x k`` boolean frame of the reference implementation (the
``minatar`` package, whose ``Env.act`` each step function transcribes line for line;
tests/test_deep_games.py checks them against it on random action sequences).
Actions are indices into the game's minimal action set (``GAME.actions`` maps them to
MinAtar's six actions ``n l u r d f``).

:func:`env_step` adds what ``minatar.Environment`` wraps around a game: sticky actions
(with probability ``sticky`` the previous action is repeated, MinAtar's default 0.1)
and, for the single stream of experience of §6.4.4, a reset on termination, so that the
returned frame is then the first frame of the next episode.

The thesis's Atari games are replaced by these because the full ALE network (84 x 84 x 4
frames, three conv layers) does not train in minutes on two CPU cores; the MinAtar
paper's games keep the dynamics of their Atari namesakes on a 10 x 10 grid.
"""

from __future__ import annotations

from typing import Callable, NamedTuple

import jax
import jax.numpy as jnp

from .games import asterix, freeway, seaquest

N, L, U, R, D, F = range(6)          # MinAtar's full action set


class Game(NamedTuple):
    """A MinAtar game: ``actions[i]`` is the MinAtar action of the agent's action ``i``."""

    name: str
    channels: tuple[str, ...]
    actions: tuple[int, ...]
    reset: Callable
    step: Callable
    observe: Callable
    n_uniforms: int = 0        # uniform numbers ``step`` takes per frame

    @property
    def n_actions(self) -> int:
        return len(self.actions)

    @property
    def obs_shape(self) -> tuple[int, int, int]:
        return (10, 10, len(self.channels))


# -- Breakout -------------------------------------------------------------------------

_REVERSE_X = jnp.array([1, 0, 3, 2])     # minatar's [1,0,3,2][dir]: wall on the side
_REVERSE_Y = jnp.array([3, 2, 1, 0])     # ceiling, brick, middle of the paddle
_PADDLE_EDGE = jnp.array([2, 3, 0, 1])   # the ball meets the paddle moving into it
_DX = jnp.array([-1, 1, 1, -1])
_DY = jnp.array([-1, -1, 1, 1])


class BreakoutState(NamedTuple):
    ball_x: jax.Array
    ball_y: jax.Array
    ball_dir: jax.Array
    pos: jax.Array
    bricks: jax.Array          # 10 x 10 bool
    strike: jax.Array
    last_x: jax.Array
    last_y: jax.Array


def _full_bricks() -> jax.Array:
    return jnp.zeros((10, 10), bool).at[1:4, :].set(True)


def breakout_reset(key) -> BreakoutState:
    """Ball on row 3 at the left wall moving down-right or at the right wall moving down-left."""
    start = jax.random.randint(key, (), 0, 2)
    x = jnp.where(start == 0, 0, 9).astype(jnp.int32)
    direction = jnp.where(start == 0, 2, 3).astype(jnp.int32)
    i = lambda v: jnp.asarray(v, jnp.int32)
    return BreakoutState(x, i(3), direction, i(4), _full_bricks(), jnp.asarray(False), x, i(3))


def breakout_step(s: BreakoutState, action, u=None):
    """One frame of ``minatar.environments.breakout.Env.act`` (action is MinAtar's index; no ``u``)."""
    pos = jnp.where(action == L, jnp.maximum(0, s.pos - 1), jnp.where(action == R, jnp.minimum(9, s.pos + 1), s.pos))
    direction = s.ball_dir
    new_x, new_y = s.ball_x + _DX[direction], s.ball_y + _DY[direction]
    side = (new_x < 0) | (new_x > 9)
    new_x = jnp.clip(new_x, 0, 9)
    direction = jnp.where(side, _REVERSE_X[direction], direction)
    top = new_y < 0
    brick = ~top & s.bricks[jnp.clip(new_y, 0, 9), new_x]
    bottom = ~top & ~brick & (new_y == 9)
    # ceiling
    direction = jnp.where(top, _REVERSE_Y[direction], direction)
    new_y = jnp.where(top, 0, new_y)
    # brick (only the first frame of a strike breaks it)
    hit = brick & ~s.strike
    bricks = s.bricks.at[jnp.clip(new_y, 0, 9), new_x].set(s.bricks[jnp.clip(new_y, 0, 9), new_x] & ~hit)
    new_y = jnp.where(hit, s.ball_y, new_y)
    direction = jnp.where(hit, _REVERSE_Y[direction], direction)
    # bottom row: refill the wall if empty, bounce on the paddle or lose
    bricks = jnp.where(bottom & ~bricks.any(), _full_bricks(), bricks)
    middle = bottom & (s.ball_x == pos)
    edge = bottom & ~middle & (new_x == pos)
    direction = jnp.where(middle, _REVERSE_Y[direction], jnp.where(edge, _PADDLE_EDGE[direction], direction))
    new_y = jnp.where(middle | edge, s.ball_y, new_y)
    terminal = bottom & ~middle & ~edge
    state = BreakoutState(new_x, new_y, direction, pos, bricks, brick, s.ball_x, s.ball_y)
    return state, hit.astype(jnp.float32), terminal


def breakout_observe(s: BreakoutState) -> jax.Array:
    frame = jnp.zeros((10, 10, 4), bool)
    frame = frame.at[9, s.pos, 0].set(True)
    frame = frame.at[s.ball_y, s.ball_x, 1].set(True)
    frame = frame.at[s.last_y, s.last_x, 2].set(True)
    return frame.at[:, :, 3].set(s.bricks)


BREAKOUT = Game("breakout", ("paddle", "ball", "trail", "brick"), (N, L, R),
                breakout_reset, breakout_step, breakout_observe)


# -- Space Invaders -------------------------------------------------------------------

SHOT_COOL_DOWN, ENEMY_MOVE_INTERVAL, ENEMY_SHOT_INTERVAL = 5, 12, 10


class InvadersState(NamedTuple):
    pos: jax.Array
    f_bullets: jax.Array       # 10 x 10 bool
    e_bullets: jax.Array
    aliens: jax.Array
    alien_dir: jax.Array       # -1 or +1
    move_interval: jax.Array
    move_timer: jax.Array
    shot_timer_alien: jax.Array
    ramp_index: jax.Array
    shot_timer: jax.Array


def _alien_wave() -> jax.Array:
    return jnp.zeros((10, 10), bool).at[0:4, 2:8].set(True)


def invaders_reset(key=None) -> InvadersState:
    """The deterministic start of a wave (the key is unused: Space Invaders has no randomness)."""
    i = lambda v: jnp.asarray(v, jnp.int32)
    empty = jnp.zeros((10, 10), bool)
    return InvadersState(i(5), empty, empty, _alien_wave(), i(-1), i(ENEMY_MOVE_INTERVAL),
                         i(ENEMY_MOVE_INTERVAL), i(ENEMY_SHOT_INTERVAL), i(0), i(0))


def invaders_step(s: InvadersState, action, u=None, ramping: bool = True):
    """One frame of ``minatar.environments.space_invaders.Env.act`` (difficulty ramping on; no ``u``)."""
    fire = (action == F) & (s.shot_timer == 0)
    f_bullets = s.f_bullets.at[9, s.pos].set(s.f_bullets[9, s.pos] | fire)
    shot_timer = jnp.where(fire, SHOT_COOL_DOWN, s.shot_timer)
    pos = jnp.where(action == L, jnp.maximum(0, s.pos - 1), jnp.where(action == R, jnp.minimum(9, s.pos + 1), s.pos))
    f_bullets = jnp.roll(f_bullets, -1, axis=0).at[9, :].set(False)
    e_bullets = jnp.roll(s.e_bullets, 1, axis=0).at[0, :].set(False)
    terminal = e_bullets[9, pos] | s.aliens[9, pos]
    # aliens march sideways, or down a row and turn at a wall
    move = s.move_timer == 0
    aliens = s.aliens
    turn = (aliens[:, 0].any() & (s.alien_dir < 0)) | (aliens[:, 9].any() & (s.alien_dir > 0))
    terminal |= move & turn & aliens[9, :].any()
    sideways = jnp.where(s.alien_dir > 0, jnp.roll(aliens, 1, axis=1), jnp.roll(aliens, -1, axis=1))
    aliens = jnp.where(move & turn, jnp.roll(aliens, 1, axis=0), jnp.where(move, sideways, aliens))
    alien_dir = jnp.where(move & turn, -s.alien_dir, s.alien_dir)
    terminal |= move & aliens[9, pos]
    move_timer = jnp.where(move, jnp.minimum(s.aliens.sum(), s.move_interval), s.move_timer)
    # the alien nearest the cannon (ties: the lower column) shoots from its lowest cell
    shoot = s.shot_timer_alien == 0
    columns = jnp.arange(10)
    occupied = aliens.any(axis=0)
    col = jnp.argmin(jnp.where(occupied, jnp.abs(columns - pos) * 10 + columns, 1000))
    row = 9 - jnp.argmax(aliens[::-1, col])
    e_bullets = e_bullets.at[row, col].set(e_bullets[row, col] | (shoot & occupied.any()))
    shot_timer_alien = jnp.where(shoot, ENEMY_SHOT_INTERVAL, s.shot_timer_alien)
    kills = aliens & f_bullets
    reward = kills.sum().astype(jnp.float32)
    aliens, f_bullets = aliens & ~kills, f_bullets & ~kills
    shot_timer = shot_timer - (shot_timer > 0)
    move_timer, shot_timer_alien = move_timer - 1, shot_timer_alien - 1
    cleared = ~aliens.any()
    ramp = cleared & (s.move_interval > 6) & ramping
    state = InvadersState(pos, f_bullets, e_bullets, jnp.where(cleared, _alien_wave(), aliens), alien_dir,
                          s.move_interval - ramp, move_timer, shot_timer_alien, s.ramp_index + ramp, shot_timer)
    return state, reward, terminal


def invaders_observe(s: InvadersState) -> jax.Array:
    frame = jnp.zeros((10, 10, 6), bool)
    frame = frame.at[9, s.pos, 0].set(True)
    frame = frame.at[:, :, 1].set(s.aliens)
    frame = frame.at[:, :, 2].set(s.aliens & (s.alien_dir < 0))
    frame = frame.at[:, :, 3].set(s.aliens & (s.alien_dir > 0))
    frame = frame.at[:, :, 4].set(s.f_bullets)
    return frame.at[:, :, 5].set(s.e_bullets)


SPACE_INVADERS = Game("space_invaders", ("cannon", "alien", "alien_left", "alien_right", "friendly_bullet",
                                         "enemy_bullet"), (N, L, R, F), invaders_reset, invaders_step, invaders_observe)

FREEWAY = Game("freeway", freeway.CHANNELS, (N, U, D), freeway.reset, freeway.step, freeway.observe,
               freeway.N_UNIFORMS)
ASTERIX = Game("asterix", asterix.CHANNELS, (N, L, U, R, D), asterix.reset, asterix.step, asterix.observe,
               asterix.N_UNIFORMS)
SEAQUEST = Game("seaquest", seaquest.CHANNELS, (N, L, U, R, D, F), seaquest.reset, seaquest.step, seaquest.observe,
                seaquest.N_UNIFORMS)

GAMES = {g.name: g for g in (BREAKOUT, SPACE_INVADERS, FREEWAY, ASTERIX, SEAQUEST)}


class EnvState(NamedTuple):
    """A game's state with the wrapper's last action (for sticky actions)."""

    game: NamedTuple
    last_action: jax.Array


def env_reset(game: Game, key) -> EnvState:
    return EnvState(game.reset(key), jnp.asarray(0, jnp.int32))


def env_step(game: Game, key, state: EnvState, action, sticky: float = 0.1):
    """Sticky action, one frame, and a reset on termination: ``(state, frame, reward, terminal)``.

    ``action`` indexes ``game.actions``; with probability ``sticky`` the previous action
    is taken instead (``minatar.Environment.act``).  On a terminal frame the returned
    state and frame are the start of a new episode (§6.4.4: S' is then the first
    observation of the next episode); the last action carries over, as in MinAtar.
    A game with spawns draws its frame's uniforms from a third key (the deterministic
    games keep the two-way split, so their streams are those of earlier versions)."""
    if game.n_uniforms:
        k_sticky, k_reset, k_game = jax.random.split(key, 3)
        u = jax.random.uniform(k_game, (game.n_uniforms,))
    else:
        (k_sticky, k_reset), u = jax.random.split(key), None
    taken = jnp.where(jax.random.uniform(k_sticky) < sticky, state.last_action, action)
    game_state, reward, terminal = game.step(state.game, jnp.asarray(game.actions)[taken], u)
    fresh = game.reset(k_reset)
    game_state = jax.tree.map(lambda new, old: jnp.where(terminal, new, old), fresh, game_state)
    return EnvState(game_state, taken.astype(jnp.int32)), game.observe(game_state), reward, terminal
