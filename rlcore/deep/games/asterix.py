"""Asterix (MinAtar, Young & Tian 2019): dodge enemies, collect gold.

Transcribes ``minatar.environments.asterix.Env`` (difficulty ramping on).  The player
moves in four directions on rows 1-8; every ``spawn_speed`` frames an enemy or, with
probability 1/3, gold enters one of the free rows 1-8 from the left or right edge, and
every ``move_speed`` frames all of them move one cell.  Touching gold pays +1 and
removes it; touching an enemy ends the episode.  Every ``RAMP_INTERVAL`` frames the
spawns come faster (and on every second ramp the movement too).

Entity ``i`` lives in row ``i + 1`` (minatar's slot ``i``).  Randomness, per frame
``u = (u0, u1, u2)``: from the left if u0 < 1/2, gold if u1 < 1/3 and, of the ``n`` free
slots in order, slot number floor(n u2) (minatar's ``rand()``, ``rand()`` and
``randint(n)``).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

RAMP_INTERVAL, INIT_SPAWN_SPEED, INIT_MOVE_INTERVAL = 100, 10, 5
N_UNIFORMS = 3
CHANNELS = ("player", "enemy", "trail", "gold")
_ROWS = jnp.arange(1, 9)


class AsterixState(NamedTuple):
    player_x: jax.Array
    player_y: jax.Array
    alive: jax.Array           # (8,) bool: slot i (row i + 1) holds an entity
    x: jax.Array               # (8,)
    right: jax.Array           # (8,) bool: moving right
    gold: jax.Array            # (8,) bool
    spawn_speed: jax.Array
    spawn_timer: jax.Array
    move_speed: jax.Array
    move_timer: jax.Array
    ramp_timer: jax.Array
    ramp_index: jax.Array


def reset(key=None) -> AsterixState:
    """The deterministic start (the key is unused: Asterix draws only when it spawns)."""
    i = lambda v: jnp.asarray(v, jnp.int32)
    none = jnp.zeros(8, bool)
    return AsterixState(i(5), i(5), none, jnp.zeros(8, jnp.int32), none, none, i(INIT_SPAWN_SPEED),
                        i(INIT_SPAWN_SPEED), i(INIT_MOVE_INTERVAL), i(INIT_MOVE_INTERVAL), i(RAMP_INTERVAL), i(0))


def _spawn(s: AsterixState, u) -> AsterixState:
    right, gold = u[0] < 0.5, u[1] < 1 / 3
    free = ~s.alive
    n_free = free.sum()
    rank = jnp.minimum(jnp.floor(u[2] * n_free).astype(jnp.int32), n_free - 1)
    slot = jnp.argmax(free & (jnp.cumsum(free) - 1 == rank))
    new = (jnp.arange(8) == slot) & (n_free > 0)
    return s._replace(alive=s.alive | new, x=jnp.where(new, jnp.where(right, 0, 9), s.x),
                      right=jnp.where(new, right, s.right), gold=jnp.where(new, gold, s.gold))


def step(s: AsterixState, action, u, ramping: bool = True):
    """One frame of ``Env.act`` (action is MinAtar's index ``n l u r d``)."""
    spawning = s.spawn_timer == 0
    spawned = _spawn(s, u)
    s = jax.tree.map(lambda new, old: jnp.where(spawning, new, old), spawned, s)
    spawn_timer = jnp.where(spawning, s.spawn_speed, s.spawn_timer)
    px = jnp.where(action == 1, jnp.maximum(0, s.player_x - 1), jnp.where(action == 3, jnp.minimum(9, s.player_x + 1),
                                                                             s.player_x))
    py = jnp.where(action == 2, jnp.maximum(1, s.player_y - 1), jnp.where(action == 4, jnp.minimum(8, s.player_y + 1),
                                                                             s.player_y))
    # touch before and after the move: gold is taken, an enemy ends the episode
    touch = s.alive & (s.x == px) & (_ROWS == py)
    reward, terminal = (touch & s.gold).sum(), (touch & ~s.gold).any()
    alive = s.alive & ~(touch & s.gold)
    moving = s.move_timer == 0
    x = jnp.where(moving & alive, s.x + jnp.where(s.right, 1, -1), s.x)
    alive &= (x >= 0) & (x <= 9)
    touch = moving & alive & (x == px) & (_ROWS == py)
    reward, terminal = reward + (touch & s.gold).sum(), terminal | (touch & ~s.gold).any()
    alive &= ~(touch & s.gold)
    move_timer = jnp.where(moving, s.move_speed, s.move_timer) - 1
    # difficulty ramp: count down RAMP_INTERVAL + 1 frames, then speed up
    can_ramp = ramping & ((s.spawn_speed > 1) | (s.move_speed > 1))
    ramp_now = can_ramp & (s.ramp_timer < 0)
    move_speed = s.move_speed - (ramp_now & (s.move_speed > 1) & (s.ramp_index % 2 == 1))
    spawn_speed = s.spawn_speed - (ramp_now & (s.spawn_speed > 1))
    ramp_timer = jnp.where(ramp_now, RAMP_INTERVAL, s.ramp_timer - can_ramp)
    state = AsterixState(px, py, alive, x, s.right, s.gold, spawn_speed, spawn_timer - 1, move_speed, move_timer,
                         ramp_timer, s.ramp_index + ramp_now)
    return state, reward.astype(jnp.float32), terminal


def observe(s: AsterixState) -> jax.Array:
    frame = jnp.zeros((10, 10, len(CHANNELS)), bool)
    frame = frame.at[s.player_y, s.player_x, 0].set(True)
    # dead slots are written out of bounds (row 10), which JAX drops
    rows = jnp.where(s.alive, _ROWS, 10)
    frame = frame.at[rows, s.x, jnp.where(s.gold, 3, 1)].set(True, mode="drop")
    back_x = s.x - jnp.where(s.right, 1, -1)
    trail_rows = jnp.where(s.alive & (back_x >= 0) & (back_x <= 9), _ROWS, 10)
    return frame.at[trail_rows, back_x, 2].set(True, mode="drop")
