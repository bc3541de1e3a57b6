"""Online deep Q(lambda) (Alg. 3) and QET(lambda) (Alg. 4), one code path, pure JAX.

``Q_(w, xi)(s, a) = w_a^T x_xi(s)`` (rlcore.deep.network).  For one transition
``(S, A, R, gamma', S')`` with ``V`` the previous step's ``V'`` and ``gamma`` the
previous transition's discount (0 at the start of an episode):

1. ``V' = max_a Q(S', a)`` and ``delta = R + gamma' V' - V`` (telescoping error;
   §6.4.4's text uses ``gamma'``, as rlcore.credit.q_lambda does);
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
backward pass gives ``grad Q(S, A)`` (written out in rlcore.deep.network.q_and_grad).
The trace, ``Delta``, ADAM's moments and the weights of each parameter are plain
elementwise expressions (:func:`transform_update`), which XLA fuses into a few passes
over memory; through ``optax`` and ``jax.vjp`` the same step took several times longer
(bench/bench_deep.py).  Under the ``adam`` reading Θ's full ADAM state is needed: the
moments of every entry decay each step and its transformed update is non-zero, so all
of Θ moves even though only the block Θ_A gets a new step.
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


def transform_update(kind: str, cfg: DeepConfig, updates, state):
    """``optax.scale_by_adam`` (or the identity) written out: ``(transformed updates, state)``.

    ``mu = b1 mu + (1 - b1) u``, ``nu = b2 nu + (1 - b2) u^2``, ``u' = mu_hat / (sqrt(nu_hat) + eps)``
    with ``mu_hat = mu / (1 - b1^t)``, ``nu_hat = nu / (1 - b2^t)``, the same operations in the
    same order as optax (tested to float32 rounding), so that XLA fuses the moments, the
    trace and the weights of each parameter into one pass over memory."""
    if kind != "adam":
        return updates, state
    count = state.count + 1
    c1, c2 = 1 - cfg.b1 ** count.astype(jnp.float32), 1 - cfg.b2 ** count.astype(jnp.float32)
    mu = jax.tree.map(lambda u, m: (1 - cfg.b1) * u + cfg.b1 * m, updates, state.mu)
    nu = jax.tree.map(lambda u, n: (1 - cfg.b2) * (u * u) + cfg.b2 * n, updates, state.nu)
    out = jax.tree.map(lambda m, n: (m / c1) / (jnp.sqrt(n / c2) + cfg.adam_eps), mu, nu)
    return out, state._replace(count=count, mu=mu, nu=nu)


def update(cfg: DeepConfig, model: Callable, learner: Learner, lr, obs, action, reward, discount,
           obs_next, gamma_prev, v, expected: bool | None = None):
    """Steps 1-5 of the module docstring; returns ``(learner, Q(S', .))``.

    ``model(params, obs, obs_next, action)`` gives ``(Q for [S, S'], x(S), grad Q(S, A))``
    (:func:`rlcore.deep.network.q_and_grad`, or :func:`~rlcore.deep.network.autodiff_model`
    of any features); ``expected`` (default ``cfg.eta < 1``) turns the expected-trace path on."""
    expected = cfg.expected if expected is None else expected
    params = learner.params
    q, x, grad = model(params, obs, obs_next, action)
    q_taken = jnp.take(q[0], action)
    q_next = q[1]
    delta = reward + discount * jnp.max(q_next) - v
    decay = cfg.lam * gamma_prev
    trace = jax.tree.map(lambda e, g: decay * e + g, learner.trace, grad)
    delta_w = jax.tree.map(lambda e, g: delta * e + (v - q_taken) * g, trace, grad)
    theta, theta_opt = learner.theta, learner.theta_opt
    if expected:
        e_head = trace["head"]
        chosen = jax.nn.one_hot(action, theta.shape[0], dtype=theta.dtype)   # a mask, not a scatter (vmap)
        z_of = lambda th: jnp.einsum("j,jbk->bk", x, th[action])
        step = jnp.einsum("a,j,bk->ajbk", chosen, x, e_head - z_of(theta))
        step, theta_opt = transform_update(cfg.expected_transform, cfg, step, theta_opt)
        theta = theta + cfg.beta * step
        trace = {**trace, "head": (1.0 - cfg.eta) * z_of(theta) + cfg.eta * e_head}
    step, opt = transform_update(cfg.transform, cfg, delta_w, learner.opt)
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
