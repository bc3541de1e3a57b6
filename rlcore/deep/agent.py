"""Online deep Q(lambda) (Alg. 3) and QET(lambda) (Alg. 4), one code path, pure JAX.

``Q_(w, xi)(s, a) = w_a^T x_xi(s)`` (rlcore.deep.network).  For one transition
``(S, A, R, gamma', S')`` with ``V`` the previous step's ``V'`` and ``gamma`` the
previous transition's discount (0 at the start of an episode):

1. ``V' = max_a Q(S', a)`` and ``delta = R + gamma' V' - V`` (telescoping error;
   §6.4.4's text uses ``gamma'``, as rlcore.credit.control does);
2. torso: ``e^xi = gamma lambda e^xi + grad_xi Q(S, A)`` (accumulating);
   head: ``e^w = gamma lambda y + grad_w Q(S, A)`` (Alg. 4 line 11);
3. ``Delta = delta e + (V - Q(S, A)) grad Q(S, A)`` for both (Peng-style correction);
4. QET only: ``z_Theta(S, A) = Theta_A x(S)`` (``Theta`` of shape ``|A| x d x |A| x d``,
   so ``z`` has the head's shape and conditions on state and action, §6.4.5),
   ``Delta Theta_A = (e^w - z) x(S)^T`` (the step down the squared loss of Alg. 4
   line 15, whose ``e^xi`` is read as ``e^w``; no gradient into the torso), then
   ``y = (1 - eta) z_Theta(S, A) + eta e^w`` with the updated ``Theta`` (line 22);
   Q(lambda) keeps ``y = e^w``;
5. ``w, xi += lr transform(Delta)`` and ``Theta += beta transform(Delta Theta)``, the
   transform being ADAM applied to the update rather than a gradient (§6.4.4) or the
   identity.

With ``eta = 1`` the QET path computes Q(lambda)'s updates exactly (tested), so the
two algorithms are one function; ``expected=False`` skips ``Theta`` altogether.

One forward pass per step: ``S`` and ``S'`` go through the network as a batch of two
with the current weights (Alg. 3 lines 9 and 11-12 use the same ``w``), and one
backward pass gives ``grad Q(S, A)``.
"""

from __future__ import annotations

from typing import Callable, NamedTuple

import jax
import jax.numpy as jnp
import optax

from .config import DeepConfig


class Learner(NamedTuple):
    """Weights, traces and transform states of one learner (``theta*`` empty for Q(lambda))."""

    params: dict
    trace: dict            # e^xi for the torso; its "head" entry holds y (= e^w for Q(lambda))
    opt: tuple
    theta: jax.Array
    theta_opt: tuple


def _transform(kind: str, cfg: DeepConfig):
    return optax.scale_by_adam(cfg.b1, cfg.b2, cfg.adam_eps) if kind == "adam" else optax.identity()


def init_learner(cfg: DeepConfig, params: dict, expected: bool | None = None) -> Learner:
    expected = cfg.expected if expected is None else expected
    trace = jax.tree.map(jnp.zeros_like, params)
    n_actions, d = params["head"].shape
    theta = jnp.zeros((n_actions, d, n_actions, d) if expected else (0,), jnp.float32)
    return Learner(params, trace, _transform(cfg.transform, cfg).init(params), theta,
                   _transform(cfg.expected_transform, cfg).init(theta))


def update(cfg: DeepConfig, features: Callable, learner: Learner, lr, obs, action, reward, discount,
           obs_next, gamma_prev, v, expected: bool | None = None):
    """Steps 1-5 of the module docstring; returns ``(learner, Q(S', .))``.

    ``features(torso, batch)`` gives ``x(s)`` for a batch of observations; ``expected``
    (default ``cfg.eta < 1``) turns the expected-trace path on."""
    expected = cfg.expected if expected is None else expected
    params = learner.params
    batch = jnp.stack([obs, obs_next])

    def q_sa(p):
        x = features(p["torso"], batch)
        q = x @ p["head"].T
        return q[0, action], (q, x[0])

    q_taken, grad_fn, (q, x) = jax.vjp(q_sa, params, has_aux=True)
    grad = grad_fn(jnp.ones_like(q_taken))[0]
    q_next = q[1]
    delta = reward + discount * jnp.max(q_next) - v
    decay = cfg.lam * gamma_prev
    trace = jax.tree.map(lambda e, g: decay * e + g, learner.trace, grad)
    delta_w = jax.tree.map(lambda e, g: delta * e + (v - q_taken) * g, trace, grad)
    theta, theta_opt = learner.theta, learner.theta_opt
    if expected:
        e_head = trace["head"]
        z = jnp.einsum("j,jbk->bk", x, theta[action])
        chosen = jax.nn.one_hot(action, theta.shape[0], dtype=theta.dtype)   # a mask, not a scatter (vmap)
        step = jnp.einsum("a,j,bk->ajbk", chosen, x, e_head - z)
        step, theta_opt = _transform(cfg.expected_transform, cfg).update(step, theta_opt)
        theta = theta + cfg.beta * step
        z = jnp.einsum("j,jbk->bk", x, theta[action])
        trace = {**trace, "head": (1.0 - cfg.eta) * z + cfg.eta * e_head}
    step, opt = _transform(cfg.transform, cfg).update(delta_w, learner.opt)
    params = jax.tree.map(lambda p, u: p + lr * u, params, step)
    return Learner(params, trace, opt, theta, theta_opt), q_next


def epsilon_greedy(key, q, epsilon):
    """Uniform action with probability ``epsilon``, else a maximiser of ``q`` (ties at random)."""
    k_explore, k_action, k_tie = jax.random.split(key, 3)
    uniform = jax.random.randint(k_action, (), 0, q.shape[0])
    greedy = jnp.argmax(jnp.where(q >= q.max(), jax.random.uniform(k_tie, q.shape), -1.0))
    return jnp.where(jax.random.uniform(k_explore) < epsilon, uniform, greedy).astype(jnp.int32)


def next_epsilon(cfg: DeepConfig, epsilon):
    """``eps_t = eps_{t-1} + rate (final - eps_{t-1})`` from ``eps_0 = 1`` (§6.5: rate 0.01, final 0.01)."""
    return epsilon + cfg.epsilon_rate * (cfg.epsilon_final - epsilon)
