"""Freeway (MinAtar, Young & Tian 2019): a chicken crosses eight lanes of traffic.

Transcribes ``minatar.environments.freeway.Env``.  The chicken (column 4) starts on
row 9 and may move up or down once every ``PLAYER_SPEED`` frames; reaching row 0 pays
+1, returns it to row 9 and redraws every car's speed and direction; a car in the
chicken's cell (before or after the car moves) sends it back to row 9.  Car ``i`` drives
along row ``i + 1``, moving one cell every ``|speed|`` frames and wrapping round; its
trail (the cell behind it) is drawn in the channel of its speed, which shows both
direction and speed.  The episode ends after ``TIME_LIMIT`` frames.

Randomness: the car speeds, 1 + floor(5 u) for ``u = u[0:8]`` (minatar's
``randint(1, 6, 8)``) and directions sign(u - 1/2) for ``u = u[8:16]`` (its
``sign(rand(8) - 0.5)``), drawn at reset and on every crossing.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

PLAYER_SPEED, TIME_LIMIT = 3, 2500
N_UNIFORMS = 16
CHANNELS = ("chicken", "car", "speed1", "speed2", "speed3", "speed4", "speed5")
_LANES = jnp.arange(1, 9)              # car i drives along row i + 1


class FreewayState(NamedTuple):
    pos: jax.Array             # the chicken's row
    move_timer: jax.Array
    terminate_timer: jax.Array
    car_x: jax.Array           # (8,) column of each car
    car_timer: jax.Array       # (8,) frames until the car next moves
    car_speed: jax.Array       # (8,) signed: + moves right; |speed| frames per move


def car_speeds(u) -> jax.Array:
    """Signed speeds from 16 uniforms: ``randint(1, 6, 8) * sign(rand(8) - 0.5)``."""
    speed = 1 + jnp.floor(u[:8] * 5).astype(jnp.int32)
    return speed * jnp.sign(u[8:16] - 0.5).astype(jnp.int32)


def start(u) -> FreewayState:
    """The first frame: cars in column 0 with speeds from ``u``, the chicken on row 9."""
    speed = car_speeds(u)
    i = lambda v: jnp.asarray(v, jnp.int32)
    return FreewayState(i(9), i(PLAYER_SPEED), i(TIME_LIMIT), jnp.zeros(8, jnp.int32), jnp.abs(speed), speed)


def reset(key) -> FreewayState:
    return start(jax.random.uniform(key, (N_UNIFORMS,)))


def step(s: FreewayState, action, u):
    """One frame of ``Env.act`` (action is MinAtar's index: 2 up, 4 down)."""
    ready = s.move_timer == 0
    up, down = (action == 2) & ready, (action == 4) & ready
    move_timer = jnp.where(up | down, PLAYER_SPEED, s.move_timer)
    pos = jnp.where(up, jnp.maximum(0, s.pos - 1), jnp.where(down, jnp.minimum(9, s.pos + 1), s.pos))
    win = pos == 0
    speed = jnp.where(win, car_speeds(u), s.car_speed)
    timer = jnp.where(win, jnp.abs(speed), s.car_timer)
    pos = jnp.where(win, 9, pos)
    # cars in turn; a hit sends the chicken to row 9, where no car drives, so the
    # order of the cars does not matter and the hits can be tested all at once
    hit = (s.car_x == 4) & (_LANES == pos)
    moves = timer == 0
    car_x = jnp.where(moves, (s.car_x + jnp.where(speed > 0, 1, -1)) % 10, s.car_x)
    hit |= moves & (car_x == 4) & (_LANES == pos)
    timer = jnp.where(moves, jnp.abs(speed), timer - 1)
    pos = jnp.where(hit.any(), 9, pos)
    terminate_timer = s.terminate_timer - 1
    state = FreewayState(pos, move_timer - (move_timer > 0), terminate_timer, car_x, timer, speed)
    return state, win.astype(jnp.float32), terminate_timer < 0


def observe(s: FreewayState) -> jax.Array:
    frame = jnp.zeros((10, 10, len(CHANNELS)), bool)
    frame = frame.at[s.pos, 4, 0].set(True)
    frame = frame.at[_LANES, s.car_x, 1].set(True)
    back_x = (s.car_x - jnp.where(s.car_speed > 0, 1, -1)) % 10
    return frame.at[_LANES, back_x, 1 + jnp.abs(s.car_speed)].set(True)
