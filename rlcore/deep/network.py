"""The MinAtar network: one conv layer, one dense layer, a linear head (Young & Tian 2019).

``x_xi(s) = [relu(W_2 flat(relu(conv_{W_1}(s))) + b_2); 1]`` is the last hidden layer
with a constant feature appended, and ``Q_(w, xi)(s, a) = w_a^T x_xi(s)`` the linear head
of §6.4.5, so the head's weights are ``w`` (``|A| x d``, ``d = hidden + 1``) and the
torso's ``xi``.  The conv layer has 16 filters of 3 x 3 with stride 1 (``10 x 10 x k``
to ``8 x 8 x 16``) and the dense layer 128 units, as in the MinAtar paper's DQN; the
thesis's Atari network (Mnih et al. 2015, 128 channels per conv layer) is larger.

Pure functions on a dict of arrays, explicit PRNG keys; weights drawn uniformly in
``+-1/sqrt(fan_in)``, biases zero.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

CONV_FILTERS, KERNEL, HIDDEN = 16, 3, 128


def _uniform(key, shape, fan_in):
    bound = 1.0 / jnp.sqrt(fan_in)
    return jax.random.uniform(key, shape, jnp.float32, -bound, bound)


def init_params(key, obs_shape: tuple[int, int, int], n_actions: int) -> dict:
    """``{"torso": {conv_w, conv_b, dense_w, dense_b}, "head": w}`` with ``w`` of shape ``|A| x (HIDDEN + 1)``."""
    h, w, c = obs_shape
    flat = (h - KERNEL + 1) * (w - KERNEL + 1) * CONV_FILTERS
    k1, k2, k3 = jax.random.split(key, 3)
    torso = {
        "conv_w": _uniform(k1, (KERNEL, KERNEL, c, CONV_FILTERS), KERNEL * KERNEL * c),
        "conv_b": jnp.zeros(CONV_FILTERS, jnp.float32),
        "dense_w": _uniform(k2, (flat, HIDDEN), flat),
        "dense_b": jnp.zeros(HIDDEN, jnp.float32),
    }
    return {"torso": torso, "head": _uniform(k3, (n_actions, HIDDEN + 1), HIDDEN + 1)}


def _patches(frames: jax.Array) -> jax.Array:
    """``B x H' x W' x (KERNEL * KERNEL * k)``: the valid 3 x 3 windows (im2col, HWIO order).

    The convolution is computed as this matrix times the filters: under ``vmap`` over
    seeds a matmul stays a batched matmul, where XLA's CPU convolution with per-seed
    filters becomes a grouped convolution many times slower."""
    _, h, w, _ = frames.shape
    oh, ow = h - KERNEL + 1, w - KERNEL + 1
    windows = [frames[:, i:i + oh, j:j + ow, :] for i in range(KERNEL) for j in range(KERNEL)]
    return jnp.concatenate(windows, axis=-1)


def features(torso: dict, frames: jax.Array) -> jax.Array:
    """``x_xi(s)`` for a batch of ``10 x 10 x k`` frames: ``B x (HIDDEN + 1)``, last entry 1."""
    h = jax.nn.relu(_patches(frames.astype(jnp.float32)) @ torso["conv_w"].reshape(-1, CONV_FILTERS)
                    + torso["conv_b"]).reshape(frames.shape[0], -1)
    h = jax.nn.relu(h @ torso["dense_w"] + torso["dense_b"])
    return jnp.concatenate([h, jnp.ones((h.shape[0], 1), h.dtype)], axis=1)


def one_hot_features(n_states: int):
    """The tabular special case: no torso, ``x(s)`` the indicator of state ``s`` (for tests)."""
    return lambda torso, states: jax.nn.one_hot(states, n_states, dtype=jnp.float32)


def n_parameters(params: dict) -> int:
    return sum(int(p.size) for p in jax.tree.leaves(params))
