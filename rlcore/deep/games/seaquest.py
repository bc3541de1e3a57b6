"""Seaquest (MinAtar, Young & Tian 2019): a submarine shoots fish and subs and rescues divers.

Transcribes ``minatar.environments.seaquest.Env`` (difficulty ramping on).  Each frame,
in MinAtar's order: enemies (a fish, or a sub with probability 1/3) and divers spawn on
their timers at the left or right edge of a random row 1-8 (an enemy not in a row where
one moves the other way); the player fires from its front or moves; its bullets fly
(hitting the first fish, else the first sub, in the cell: +1); divers drift and are
picked up (at most 6); enemy subs move and shoot; enemy bullets fly; fish move.  A fish,
sub or enemy bullet in the player's cell ends the episode, as does running out of
``MAX_OXYGEN``, which drains below the surface.  Surfacing refills the oxygen and costs a
diver; with 6 divers it pays ``oxygen * 10 // MAX_OXYGEN`` and clears them all (to -1,
minatar's count, kept as it is); surfacing with none ends the episode; every surfacing
raises the difficulty.

MinAtar keeps Python lists that it visits in order (newest first) and edits in place;
here each list is a fixed-capacity array kept in list order (live entries first, oldest
first, compacted at the end of every frame), and the visits that interact (a bullet
taking the first enemy in its cell, an enemy taking the first bullet, divers filling
the last places on board) are resolved in that order, the rest at once.  The capacities
hold everything the game can make except at the last difficulty levels, where more than
``N_ENEMIES`` enemies (or enemy bullets) at once would be dropped.  (Two entries equal in
every field, which minatar's ``list.remove`` would confuse, are not modelled.)

Randomness, per frame ``u``: the enemy comes from the left if u0 < 1/2, is a sub if
u1 < 1/3 and swims in row 1 + floor(8 u2); the diver from the left if u3 < 1/2, in row
1 + floor(8 u4) (minatar's ``rand``, ``rand``, ``randint(1, 9)``, ``rand``, ``randint(1, 9)``).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

RAMP_INTERVAL, MAX_OXYGEN, INIT_SPAWN_SPEED, DIVER_SPAWN_SPEED = 100, 200, 20, 30
INIT_MOVE_INTERVAL, SHOT_COOL_DOWN, ENEMY_SHOT_INTERVAL, DIVER_MOVE_INTERVAL = 5, 5, 10, 5
MAX_DIVERS = 6
N_UNIFORMS = 5
N_BULLETS, N_DIVERS, N_ENEMIES = 4, 4, 32      # player bullets, divers; enemies and enemy bullets
CHANNELS = ("sub_front", "sub_back", "friendly_bullet", "trail", "enemy_bullet", "enemy_fish", "enemy_sub",
            "oxygen_guage", "diver_guage", "diver")


class Pieces(NamedTuple):
    """One of minatar's lists as arrays in list order (``alive`` entries first)."""

    alive: jax.Array
    x: jax.Array
    y: jax.Array
    right: jax.Array           # moving right
    timer: jax.Array           # frames until the next move (enemies, divers)
    shot: jax.Array            # frames until the next shot (enemy subs)
    sub: jax.Array             # enemies: a sub, not a fish


class SeaquestState(NamedTuple):
    sub_x: jax.Array
    sub_y: jax.Array
    sub_or: jax.Array          # facing right
    oxygen: jax.Array
    diver_count: jax.Array
    shot_timer: jax.Array
    surface: jax.Array         # at the surface since the last surfacing
    e_spawn_speed: jax.Array
    e_spawn_timer: jax.Array
    d_spawn_timer: jax.Array
    move_speed: jax.Array
    ramp_index: jax.Array
    f_bullets: Pieces
    e_bullets: Pieces
    enemies: Pieces            # fish and subs, each kind in its list's order
    divers: Pieces


def _none(n: int) -> Pieces:
    z = jnp.zeros(n, jnp.int32)
    f = jnp.zeros(n, bool)
    return Pieces(f, z, z, f, z, z, f)


def reset(key=None) -> SeaquestState:
    """The deterministic start (the key is unused: Seaquest draws only when it spawns)."""
    i = lambda v: jnp.asarray(v, jnp.int32)
    b = lambda v: jnp.asarray(v, bool)
    return SeaquestState(i(5), i(0), b(False), i(MAX_OXYGEN), i(0), i(0), b(True), i(INIT_SPAWN_SPEED),
                         i(INIT_SPAWN_SPEED), i(DIVER_SPAWN_SPEED), i(INIT_MOVE_INTERVAL), i(0),
                         _none(N_BULLETS), _none(N_ENEMIES), _none(N_ENEMIES), _none(N_DIVERS))


def _append(p: Pieces, do, x, y, right, timer=0, shot=0, sub=False) -> Pieces:
    """``list += [entry]`` if ``do`` (dropped when the array is full)."""
    new = do & (jnp.arange(p.alive.size) == p.alive.sum())
    put = lambda old, v: jnp.where(new, v, old)
    return Pieces(p.alive | new, put(p.x, x), put(p.y, y), put(p.right, right), put(p.timer, timer),
                  put(p.shot, shot), put(p.sub, sub))


def _compact(p: Pieces) -> Pieces:
    """Live entries first, each group in its order (a permutation matrix: no sort, no scatter)."""
    alive = p.alive
    dest = jnp.where(alive, jnp.cumsum(alive) - 1, alive.sum() + jnp.cumsum(~alive) - 1)
    move = dest[:, None] == jnp.arange(alive.size)[None, :]
    return jax.tree.map(lambda a: (move * a[:, None]).sum(0).astype(a.dtype), p)


def _cells(p: Pieces, mask) -> jax.Array:
    """The 10 x 10 grid of the cells holding an entry of ``mask``."""
    grid = jnp.arange(10)
    return (mask[:, None, None] & (p.y[:, None, None] == grid[None, :, None])
            & (p.x[:, None, None] == grid[None, None, :])).any(0)


def _step_x(p: Pieces) -> jax.Array:
    return p.x + jnp.where(p.right, 1, -1)


def _out(x) -> jax.Array:
    return (x < 0) | (x > 9)


def _take_bullets(f: Pieces, taker, x, y):
    """Enemies that moved (``taker``) each take the first live bullet in their cell.

    MinAtar visits the enemies newest first and each takes the first bullet of its
    cell; the same pairing is made here bullet by bullet (oldest first), each taking the
    newest enemy still free in its cell.  Returns (bullets, enemies taken)."""
    idx = jnp.arange(taker.size)

    def one(b, carry):
        alive, taken = carry
        free = taker & ~taken & (x == f.x[b]) & (y == f.y[b]) & alive[b]
        hit = free.any()
        taken |= hit & (idx == jnp.argmax(jnp.where(free, idx, -1)))
        return alive & ~(hit & (jnp.arange(alive.size) == b)), taken

    alive, taken = jax.lax.fori_loop(0, f.alive.size, one, (f.alive, jnp.zeros_like(taker)))
    return f._replace(alive=alive), taken


def _move_enemies(s: SeaquestState, e: Pieces, f: Pieces, kind, px, py):
    """The subs' (``kind`` True) or the fish's loop: touch, move, touch or take a bullet."""
    mine = e.alive & (e.sub == kind)
    terminal = (mine & (e.x == px) & (e.y == py)).any()
    moves = mine & (e.timer == 0)
    x = jnp.where(moves, _step_x(e), e.x)
    out = moves & _out(x)
    touch = moves & ~out & (x == px) & (e.y == py)
    f, taken = _take_bullets(f, moves & ~out & ~touch, x, e.y)
    timer = jnp.where(moves, s.move_speed, jnp.where(mine, e.timer - 1, e.timer))
    e = e._replace(alive=e.alive & ~out & ~taken, x=x, timer=timer)
    return e, f, terminal | touch.any(), taken.sum()


def step(s: SeaquestState, action, u, ramping: bool = True):
    """One frame of ``Env.act`` (action is MinAtar's index ``n l u r d f``)."""
    enemies, divers, f = s.enemies, s.divers, s.f_bullets
    # spawns
    spawn_e = s.e_spawn_timer == 0
    e_right, e_sub, e_y = u[0] < 0.5, u[1] < 1 / 3, 1 + jnp.floor(u[2] * 8).astype(jnp.int32)
    blocked = (enemies.alive & (enemies.y == e_y) & (enemies.right != e_right)).any()
    enemies = _append(enemies, spawn_e & ~blocked, jnp.where(e_right, 0, 9), e_y, e_right, s.move_speed,
                      ENEMY_SHOT_INTERVAL, e_sub)
    e_spawn_timer = jnp.where(spawn_e, s.e_spawn_speed, s.e_spawn_timer)
    spawn_d = s.d_spawn_timer == 0
    d_right, d_y = u[3] < 0.5, 1 + jnp.floor(u[4] * 8).astype(jnp.int32)
    divers = _append(divers, spawn_d, jnp.where(d_right, 0, 9), d_y, d_right, DIVER_MOVE_INTERVAL)
    d_spawn_timer = jnp.where(spawn_d, DIVER_SPAWN_SPEED, s.d_spawn_timer)
    # the player fires or moves
    fire = (action == 5) & (s.shot_timer == 0)
    f = _append(f, fire, s.sub_x, s.sub_y, s.sub_or)
    shot_timer = jnp.where(fire, SHOT_COOL_DOWN, s.shot_timer)
    px = jnp.where(action == 1, jnp.maximum(0, s.sub_x - 1), jnp.where(action == 3, jnp.minimum(9, s.sub_x + 1), s.sub_x))
    sub_or = jnp.where(action == 1, False, jnp.where(action == 3, True, s.sub_or))
    py = jnp.where(action == 2, jnp.maximum(0, s.sub_y - 1), jnp.where(action == 4, jnp.minimum(8, s.sub_y + 1), s.sub_y))
    # friendly bullets, newest first: fly, then hit the first fish, else the first sub, of their cell
    reward = jnp.zeros((), jnp.int32)
    fx = _step_x(f)
    f_alive = f.alive & ~_out(fx)
    idx = jnp.arange(N_ENEMIES)

    def one_bullet(j, carry):
        f_alive, e_alive, reward = carry
        b = N_BULLETS - 1 - j
        here = e_alive & (enemies.x == fx[b]) & (enemies.y == f.y[b]) & f_alive[b]
        fish, subs = here & ~enemies.sub, here & enemies.sub
        victim = jnp.where(fish.any(), jnp.argmax(fish), jnp.argmax(subs))
        hit = here.any()
        return f_alive & ~(hit & (jnp.arange(N_BULLETS) == b)), e_alive & ~(hit & (idx == victim)), reward + hit

    f_alive, e_alive, reward = jax.lax.fori_loop(0, N_BULLETS, one_bullet, (f_alive, enemies.alive, reward))
    f = f._replace(alive=f_alive, x=fx)
    enemies = enemies._replace(alive=e_alive)
    # divers, newest first: picked up where the player is (room for 6), else drift
    def one_diver(j, carry):
        count, d_alive, d_x, d_timer = carry
        i = N_DIVERS - 1 - j
        alive = d_alive[i]
        pick = alive & (d_x[i] == px) & (divers.y[i] == py) & (count < MAX_DIVERS)
        count += pick
        moves = alive & ~pick & (d_timer[i] == 0)
        x = jnp.where(moves, d_x[i] + jnp.where(divers.right[i], 1, -1), d_x[i])
        out = moves & _out(x)
        pick2 = moves & ~out & (x == px) & (divers.y[i] == py) & (count < MAX_DIVERS)
        count += pick2
        this = jnp.arange(N_DIVERS) == i
        d_alive = jnp.where(this, alive & ~pick & ~out & ~pick2, d_alive)
        d_x = jnp.where(this, x, d_x)
        d_timer = jnp.where(this, jnp.where(moves, DIVER_MOVE_INTERVAL, jnp.where(alive & ~pick, d_timer[i] - 1,
                                                                                   d_timer[i])), d_timer)
        return count, d_alive, d_x, d_timer

    count, d_alive, d_x, d_timer = jax.lax.fori_loop(0, N_DIVERS, one_diver, (s.diver_count, divers.alive, divers.x,
                                                                             divers.timer))
    divers = divers._replace(alive=d_alive, x=d_x, timer=d_timer)
    # enemy subs: move (or take a bullet), and shoot on their timer, even the ones just removed
    shooters = enemies.alive & enemies.sub
    enemies, f, terminal, hits = _move_enemies(s, enemies, f, True, px, py)
    reward += hits
    shoot = shooters & (enemies.shot == 0) & ~_out(enemies.x)   # a bullet fired off screen has no effect
    eb = s.e_bullets
    slot = eb.alive.sum() + jnp.cumsum(shoot) - 1        # appended after the live bullets; beyond the end dropped
    fired = shoot[:, None] & (slot[:, None] == jnp.arange(N_ENEMIES)[None, :])      # sub k -> bullet slot j
    new = fired.any(0)
    put = lambda old, v: jnp.where(new, (fired * v[:, None]).sum(0).astype(old.dtype), old)
    eb = eb._replace(alive=eb.alive | new, x=put(eb.x, enemies.x), y=put(eb.y, enemies.y),
                     right=put(eb.right, enemies.right))
    enemies = enemies._replace(shot=jnp.where(shooters, jnp.where(enemies.shot == 0, ENEMY_SHOT_INTERVAL,
                                                                  enemies.shot - 1), enemies.shot))
    # enemy bullets: touch, fly, touch
    terminal |= (eb.alive & (eb.x == px) & (eb.y == py)).any()
    ebx = _step_x(eb)
    eb = eb._replace(alive=eb.alive & ~_out(ebx), x=ebx)
    terminal |= (eb.alive & (eb.x == px) & (eb.y == py)).any()
    # fish
    enemies, f, fish_terminal, hits = _move_enemies(s, enemies, f, False, px, py)
    terminal |= fish_terminal
    reward += hits
    # timers, oxygen and the surface
    e_spawn_timer -= e_spawn_timer > 0
    d_spawn_timer -= d_spawn_timer > 0
    shot_timer -= shot_timer > 0
    terminal |= s.oxygen <= 0
    below = py > 0
    arriving = ~below & ~s.surface
    terminal |= arriving & (count == 0)
    surfacing = arriving & (count != 0)
    full = count == MAX_DIVERS
    reward += jnp.where(surfacing & full, s.oxygen * 10 // MAX_OXYGEN, 0)
    count = jnp.where(surfacing, jnp.where(full, 0, count) - 1, count)
    oxygen = jnp.where(below, s.oxygen - 1, jnp.where(surfacing, MAX_OXYGEN, s.oxygen))
    ramp = surfacing & ramping & ((s.e_spawn_speed > 1) | (s.move_speed > 2))
    move_speed = s.move_speed - (ramp & (s.move_speed > 2) & (s.ramp_index % 2 == 1))
    e_spawn_speed = s.e_spawn_speed - (ramp & (s.e_spawn_speed > 1))
    surface = jnp.where(below, False, s.surface | surfacing)
    state = SeaquestState(px, py, sub_or, oxygen, count, shot_timer, surface, e_spawn_speed, e_spawn_timer,
                          d_spawn_timer, move_speed, s.ramp_index + ramp, _compact(f), _compact(eb),
                          _compact(enemies), _compact(divers))
    return state, reward.astype(jnp.float32), terminal


def _trail(p: Pieces) -> jax.Array:
    """The cells behind the moving entries (where they were), inside the grid."""
    back = p._replace(x=p.x - jnp.where(p.right, 1, -1))
    return _cells(back, p.alive & ~_out(back.x))


def observe(s: SeaquestState) -> jax.Array:
    grid = jnp.arange(10)
    at = lambda y, x: (grid[:, None] == y) & (grid[None, :] == x)
    bottom = lambda row: (grid[:, None] == 9) & row[None, :]
    e = s.enemies
    return jnp.stack([
        at(s.sub_y, s.sub_x),
        at(s.sub_y, (s.sub_x - jnp.where(s.sub_or, 1, -1)) % 10),       # numpy's column -1 is column 9
        _cells(s.f_bullets, s.f_bullets.alive),
        _trail(e) | _trail(s.divers),
        _cells(s.e_bullets, s.e_bullets.alive),
        _cells(e, e.alive & ~e.sub),
        _cells(e, e.alive & e.sub),
        bottom(grid < jnp.maximum(0, s.oxygen) * 10 // MAX_OXYGEN),
        bottom((grid >= 9 - s.diver_count) & (grid < 9)),
        _cells(s.divers, s.divers.alive),
    ], axis=-1)
