"""Train ``S`` seeds x ``K`` step sizes online in one jitted, vmapped ``lax.scan``.

Each run is a single stream of experience (no replay, §6.5): act epsilon-greedily,
step the game (sticky actions, reset on termination), apply one Q(lambda)/QET(lambda)
update (:func:`rlcore.deep.agent.update`).  A frame is one MinAtar step (no action
repeat; the thesis's Atari frames are a quarter of an agent step).

Learning curves are binned: for every ``bin_frames`` frames the sum of the undiscounted
returns of the episodes that ended in the bin and their number, so a run of ``F`` frames
returns ``S x K x F / bin_frames`` arrays whatever the episode lengths.  Runs of the same
seed share their initial network and game keys across step sizes and algorithms (paired
comparisons).  :func:`train` runs in chunks of bins and can save the whole state after
each chunk (:func:`save_checkpoint`, arrays and JSON settings: :mod:`rlcore.deep.checkpoint`)
and resume from it, bit for bit.
"""

from __future__ import annotations

from dataclasses import asdict
from functools import partial
from pathlib import Path
from typing import Callable, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ..errors import InputError
from . import agent, checkpoint as checkpoint_file, minatar, network
from .config import DeepConfig, check_lrs


class Carry(NamedTuple):
    learner: agent.Learner
    env: minatar.EnvState
    obs: jax.Array
    action: jax.Array
    v: jax.Array
    gamma_prev: jax.Array
    epsilon: jax.Array
    key: jax.Array
    episode_return: jax.Array
    frames: jax.Array


class Curves(NamedTuple):
    """Per run and bin (``S x K x n_bins``): summed episode returns and episode counts."""

    returns: np.ndarray
    episodes: np.ndarray
    bin_frames: int

    def mean_return(self, window: int = 1) -> np.ndarray:
        """Return per episode in windows of ``window`` bins (NaN where no episode ended)."""
        n = self.returns.shape[-1] // window * window
        r = self.returns[..., :n].reshape(*self.returns.shape[:-1], -1, window).sum(-1)
        c = self.episodes[..., :n].reshape(*self.episodes.shape[:-1], -1, window).sum(-1)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(c > 0, r / np.maximum(c, 1), np.nan)

    def frames(self, window: int = 1) -> np.ndarray:
        """The frame count at the end of each window."""
        return self.bin_frames * window * np.arange(1, self.returns.shape[-1] // window + 1)


def init_carry(cfg: DeepConfig, seed) -> Carry:
    """A fresh run of ``seed``: network, learner, game and first action (epsilon_0 = 1)."""
    game = minatar.GAMES[cfg.game]
    key = jax.random.PRNGKey(seed)
    k_net, k_env, k_act, key = jax.random.split(key, 4)
    params = network.init_params(k_net, game.obs_shape, game.n_actions)
    env = minatar.env_reset(game, k_env)
    obs = game.observe(env.game)
    q = network.features(params["torso"], obs[None]) @ params["head"].T
    one = jnp.asarray(1.0, jnp.float32)
    return Carry(agent.init_learner(cfg, params), env, obs, agent.epsilon_greedy(k_act, q[0], one),
                 jnp.max(q[0]), jnp.zeros((), jnp.float32), one, key, jnp.zeros((), jnp.float32),
                 jnp.zeros((), jnp.int32))


def step(cfg: DeepConfig, lr, carry: Carry, _=None):
    """One frame: act, observe, update; outputs ``(return if an episode ended else 0, ended)``."""
    game = minatar.GAMES[cfg.game]
    key, k_env, k_act = jax.random.split(carry.key, 3)
    env, obs_next, reward, terminal = minatar.env_step(game, k_env, carry.env, carry.action, cfg.sticky)
    discount = jnp.where(terminal, 0.0, cfg.gamma)
    learner, q_next = agent.update(cfg, network.q_and_grad, carry.learner, lr, carry.obs, carry.action, reward,
                                   discount, obs_next, carry.gamma_prev, carry.v)
    epsilon = agent.next_epsilon(cfg, carry.epsilon)
    action = agent.epsilon_greedy(k_act, q_next, epsilon)
    total = carry.episode_return + reward
    carry = Carry(learner, env, obs_next, action, jnp.max(q_next), discount, epsilon, key,
                  jnp.where(terminal, 0.0, total), carry.frames + 1)
    return carry, (jnp.where(terminal, total, 0.0), terminal)


def _run_bins(cfg: DeepConfig, bin_frames: int, n_bins: int, lr, carry: Carry):
    """``n_bins * bin_frames`` frames as one loop, each bin's returns and episodes summed after it.

    One loop, not a loop of bins: XLA updates the weights of a single loop in place (with
    :data:`LOOP_OPTIONS`), where the inner loop of two nested ones copied them every step."""
    carry, (ret, ended) = jax.lax.scan(partial(step, cfg, lr), carry, None, length=n_bins * bin_frames)
    return carry, (ret.reshape(n_bins, bin_frames).sum(axis=1), ended.reshape(n_bins, bin_frames).sum(axis=1))


#: XLA's options for the training loop.  Region-based copy insertion lets the while loop update the
#: dense layer's weights in place, where the default inserted a copy of them every step (10.5 MB per
#: 10-seed step of 84; bench/bench_deep_bound.py: Q(lambda) 0.46 -> 0.68 of its bound).  The same
#: arithmetic, so the same numbers (tests/test_deep_runner.py).
LOOP_OPTIONS = {"xla_cpu_copy_insertion_use_region_analysis": True}


@partial(jax.jit, static_argnums=(0, 1, 2), compiler_options=LOOP_OPTIONS)
def run_chunk(cfg: DeepConfig, bin_frames: int, n_bins: int, lrs, carry: Carry):
    """``n_bins`` bins for every seed (axis 0) and step size (axis 1) of ``carry``."""
    per_lr = jax.vmap(partial(_run_bins, cfg, bin_frames, n_bins), in_axes=(0, 0))
    return jax.vmap(per_lr, in_axes=(None, 0))(lrs, carry)


@partial(jax.jit, static_argnums=(0, 1))
def init_runs(cfg: DeepConfig, n_lrs: int, seeds):
    carry = jax.vmap(partial(init_carry, cfg))(seeds)
    return jax.tree.map(lambda x: jnp.repeat(x[:, None], n_lrs, axis=1), carry)


def _settings(cfg: DeepConfig, lrs, seeds, bin_frames: int) -> dict:
    return checkpoint_file.run_settings(asdict(cfg), lrs, seeds, bin_frames)


def save_checkpoint(path, cfg: DeepConfig, lrs, seeds, bin_frames: int, carry: Carry, curves: Curves) -> None:
    """Everything needed to resume: settings, the full carry and the curves so far (written whole)."""
    checkpoint_file.write(path, _settings(cfg, lrs, seeds, bin_frames), jax.tree.leaves(jax.tree.map(np.asarray, carry)),
                          curves.returns, curves.episodes)


def _load_checkpoint(path, cfg, lrs, seeds, bin_frames):
    """The carry and curves of ``path``, every array checked against what these settings make."""
    expected = jax.eval_shape(lambda: init_runs(cfg, len(lrs), jnp.asarray(seeds)))
    specs, treedef = jax.tree.flatten(expected)
    saved = checkpoint_file.read(path, _settings(cfg, lrs, seeds, bin_frames), [(s.shape, s.dtype) for s in specs])
    carry = jax.tree.unflatten(treedef, saved.leaves)
    if not np.all(carry.frames == saved.bins * bin_frames):
        raise InputError(f"{path} is not a checkpoint of this command (its frame counters disagree with its curves; "
                         "remove it to start afresh).")
    return jax.tree.map(jnp.asarray, carry), saved.returns, saved.episodes


def train(cfg: DeepConfig, lrs, seeds, frames: int, bin_frames: int = 1000, chunk_bins: int = 50,
          checkpoint=None, progress: Callable[[int, int], None] | None = None) -> Curves:
    """Curves of ``len(seeds) x len(lrs)`` runs of ``frames`` frames each.

    With ``checkpoint`` (a file path) the state is saved after every chunk of
    ``chunk_bins`` bins and a run with the same settings resumes from it; ``progress``
    is called with (frames done, frames) after every chunk."""
    lrs, seeds = check_lrs(lrs), [int(s) for s in seeds]
    if not seeds or min(seeds) < 0:
        raise InputError("Give at least one non-negative seed.")
    if bin_frames < 1 or frames < bin_frames or frames % bin_frames:
        raise InputError(f"frames ({frames}) must be a positive multiple of bin_frames ({bin_frames}).")
    total_bins = frames // bin_frames
    if checkpoint is not None and Path(checkpoint).exists():
        carry, returns, episodes = _load_checkpoint(checkpoint, cfg, lrs, seeds, bin_frames)
    else:
        carry = init_runs(cfg, len(lrs), jnp.asarray(seeds))
        returns = episodes = np.zeros((len(seeds), len(lrs), 0))
    lr_array = jnp.asarray(lrs, jnp.float32)
    while returns.shape[-1] < total_bins:
        n = min(chunk_bins, total_bins - returns.shape[-1])
        carry, (r, c) = run_chunk(cfg, bin_frames, n, lr_array, carry)
        returns = np.concatenate([returns, np.asarray(r, float)], axis=-1)
        episodes = np.concatenate([episodes, np.asarray(c, float)], axis=-1)
        if checkpoint is not None:
            save_checkpoint(checkpoint, cfg, lrs, seeds, bin_frames, carry, Curves(returns, episodes, bin_frames))
        if progress is not None:
            progress(returns.shape[-1] * bin_frames, frames)
    return Curves(returns[..., :total_bins], episodes[..., :total_bins], bin_frames)


def random_policy_returns(game_name: str, seed: int, frames: int, sticky: float = 0.1) -> np.ndarray:
    """Returns of the episodes a uniformly random policy completes in ``frames`` frames (a baseline)."""
    game = minatar.GAMES[game_name]

    def one(c, _):
        env, key, total = c
        key, k_a, k_env = jax.random.split(key, 3)
        env, _, r, done = minatar.env_step(game, k_env, env, jax.random.randint(k_a, (), 0, game.n_actions), sticky)
        return (env, key, jnp.where(done, 0.0, total + r)), (total + r, done)

    key = jax.random.PRNGKey(seed)
    _, (ret, done) = jax.jit(lambda k: jax.lax.scan(one, (minatar.env_reset(game, k), k, 0.0), None,
                                                    length=frames))(key)
    return np.asarray(ret)[np.asarray(done)]
