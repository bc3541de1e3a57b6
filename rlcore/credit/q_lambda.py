"""Control with traces: Q(lambda) (Alg. 3) and QET(lambda) (Alg. 4), tabular or linear, batched.

``Q_w(s, a) = w_a^T x(s)`` (tabular: ``x`` one-hot), so ``grad_w Q_w(S, A)`` is
``x(S)`` in the block of action ``A`` and zero elsewhere (§6.4.4).  Each step of a run:

1. take ``A`` in ``S`` (epsilon-greedy on ``Q_w(S, .)``, ties broken at random),
   observe ``R``, ``gamma'`` (0 on termination) and ``S'``;
2. ``V' = max_a Q_w(S', a)``; the telescoping error ``delta = R + gamma' V' - V``,
   where ``V`` is the previous step's ``V'`` (Alg. 3 line 10; the thesis's text,
   §6.4.4, uses ``gamma'`` here, as we do);
3. trace, with ``gamma`` the discount of the previous transition (0 at an episode
   start): Q(lambda) ``e = gamma lambda e + grad Q(S, A)``; QET(lambda)
   ``e = gamma lambda y + grad Q(S, A)`` (Alg. 4 line 11);
4. ``Delta w = alpha (delta e + (V - Q_w(S, A)) grad Q(S, A))`` (Peng-style
   correction of the telescoping error, Alg. 3 line 12);
5. QET only: ``Theta_A <- Theta_A + beta (e - z_Theta(S, A)) x(S)^T`` with
   ``z_Theta(s, a) = Theta_a x(s)`` an expected trace over all ``|A| d`` weights
   conditioned on the state and action (Alg. 4 line 15, whose ``e^xi`` is read as
   ``e^w``: the expected trace is learned for the value weights), then
   ``y = (1 - eta) z_Theta(S, A) + eta e`` (line 22) with the updated ``Theta``.

Step sizes (the thesis's Atari runs use a constant alpha; a decaying one is an option):
``alpha_t = alpha * n^-alpha_exponent`` with two readings of the count ``n``, as for
prediction (:mod:`rlcore.credit.learners`): ``"per-step"`` (default, one scalar per step)
counts the visits ``n_t(S_t, A_t)`` of the pair being updated, the visit included;
``"per-weight"`` gives weight ``(a, j)`` its own ``n_t(a, j)``, the number of steps with
``A = a`` and feature ``j`` active (tabular: the visits of ``(s, a)``).  With the default
``alpha_exponent = 0`` (constant steps) the readings coincide.  ``beta`` stays constant.

With eta = 1 QET(lambda) is Q(lambda).  The thesis's "transform" (ADAM on deep
networks) is plain SGD here: ``Delta w`` is scaled by a constant ``alpha`` and the
expected trace by ``beta`` (the thesis's beta = 0.1).  A terminating transition
restarts the run from the start distribution; an episode longer than ``max_steps``
is cut (the cut transition bootstraps normally, the next one starts afresh).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from .features import SparseFeatures, tabular_features
from .learners import DIVERGENCE_LIMIT, STEP_SIZES, _unit_interval
from ..sampling import TransitionTable


@dataclass(frozen=True)
class ControlConfig:
    """One control learner: ``eta = 1`` is Q(lambda), ``eta = 0`` QET(lambda).

    ``alpha_exponent`` and ``step_size``: the value step size ``alpha * n^-alpha_exponent``
    and the reading of its count (module docstring); constant by default.
    """

    lam: float = 0.95
    eta: float = 0.0
    alpha: float = 0.1
    beta: float = 0.1
    epsilon: float = 0.1
    alpha_exponent: float = 0.0
    step_size: str = "per-step"

    def __post_init__(self):
        if self.step_size not in STEP_SIZES:
            raise InputError(f"The step-size reading must be one of {', '.join(STEP_SIZES)}; got {self.step_size!r}.")
        if not np.isfinite(self.alpha_exponent) or self.alpha_exponent < 0:
            raise InputError(f"The step-size exponent must be non-negative; got {self.alpha_exponent}.")
        object.__setattr__(self, "lam", _unit_interval("lambda", self.lam))
        object.__setattr__(self, "eta", _unit_interval("eta", self.eta))
        object.__setattr__(self, "epsilon", _unit_interval("epsilon", self.epsilon))
        for name in ("alpha", "beta"):
            v = getattr(self, name)
            if not np.isfinite(v) or v <= 0:
                raise InputError(f"Step sizes must be positive; got {name} = {v}.")

    @property
    def label(self) -> str:
        return f"Q({self.lam:g})" if self.eta == 1 else f"QET({self.lam:g})" if self.eta == 0 \
            else f"QET({self.lam:g}, eta={self.eta:g})"


def _draw_start(start_cum: np.ndarray, u: np.ndarray) -> np.ndarray:
    """States drawn from the start distribution (cumulative ``start_cum``) by inverse CDF."""
    return np.minimum(np.searchsorted(start_cum, u, side="right"), start_cum.size - 1)


class RunUniforms:
    """Uniform draws for ``B`` runs in lockstep, each run from its own Generator (blocks of rows)."""

    def __init__(self, rngs: list[np.random.Generator], width: int, block: int = 512):
        self.rngs, self.width, self.block = rngs, width, block
        self._pos = block
        self._data = None

    def next(self) -> np.ndarray:
        if self._pos == self.block:
            self._data = np.stack([rng.random((self.block, self.width)) for rng in self.rngs], axis=1)
            self._pos = 0
        row = self._data[self._pos]
        self._pos += 1
        return row


@dataclass(frozen=True, eq=False)
class ControlResult:
    """Per run and episode: ``lengths`` and undiscounted ``returns`` (``B x K``); final ``q`` (``B x S x A``)."""

    configs: list
    lengths: np.ndarray
    returns: np.ndarray
    q: np.ndarray
    diverged: np.ndarray


class QLearner:
    """Batched Q(lambda) / QET(lambda): ``B`` runs, each with its own environment walker."""

    def __init__(self, configs: list[ControlConfig], mdp: FiniteMDP, features: SparseFeatures | None = None):
        if not configs:
            raise InputError("Give at least one learner configuration.")
        self.configs, self.mdp = list(configs), mdp
        self.features = tabular_features(mdp.n_states) if features is None else features
        B, A, d = len(configs), mdp.n_actions, self.features.dim
        self.n_runs, self.n_actions, self.dim = B, A, d
        self.rows = np.arange(B)
        arr = lambda name: np.array([getattr(c, name) for c in configs], float)
        self.lam, self.eta, self.alpha, self.beta, self.epsilon = (arr(k) for k in ("lam", "eta", "alpha", "beta", "epsilon"))
        self.expected = bool(np.any(self.eta < 1.0))
        self.alpha_exponent = arr("alpha_exponent")
        self.per_weight = np.array([c.step_size == "per-weight" for c in configs])
        self.decaying = bool(np.any(self.alpha_exponent > 0))
        if self.decaying:
            self.pair_visits = np.zeros((B, mdp.n_states * A))      # n_t(s, a), per-step reading
            self.weight_visits = np.zeros((B, A * d))               # n_t(a, j), per-weight reading
        self.w = np.zeros((B, A * d))            # block a holds w_a
        self.e = np.zeros((B, A * d))
        self.y = np.zeros((B, A * d))
        if self.expected:
            # row (b, a, j) is column j of Theta_a: z(s, a) = sum_j x(s)[j] row(b, a, j)
            self.theta_rows = np.zeros((B * A * d, A * d))

    def q_values(self, s: np.ndarray) -> np.ndarray:
        """``Q_w(s_b, a)`` for each run, ``B x A``."""
        idx, val = self.features.index[s], self.features.value[s]
        W = self.w.reshape(self.n_runs, self.n_actions, self.dim)
        return np.einsum("bak,bk->ba", W[self.rows[:, None], :, idx].transpose(0, 2, 1), val)

    def q_table(self) -> np.ndarray:
        """``Q_w(s, a)`` for every run and state, ``B x S x A``."""
        X = self.features.dense()
        return np.einsum("sd,bad->bsa", X, self.w.reshape(self.n_runs, self.n_actions, self.dim))

    def act(self, s: np.ndarray, u_explore: np.ndarray, u_action: np.ndarray) -> np.ndarray:
        """epsilon-greedy: uniform with probability epsilon, else a maximising action (ties at random)."""
        q = self.q_values(s)
        best = q >= q.max(axis=1, keepdims=True) - 1e-12
        pick = np.minimum((u_action * best.sum(axis=1)).astype(int), best.sum(axis=1) - 1)
        greedy = np.argmax(np.cumsum(best, axis=1) > pick[:, None], axis=1)
        explore = np.minimum((u_action * self.n_actions).astype(int), self.n_actions - 1)
        return np.where(u_explore < self.epsilon, explore, greedy)

    def _step_sizes(self, s, a, col, val) -> np.ndarray:
        """``alpha`` per run (``B``), or per run and weight (``B x |A| d``) when a run reads it per weight."""
        if not self.decaying:
            return self.alpha
        rows = self.rows
        pair = s * self.n_actions + a
        self.pair_visits[rows, pair] += 1.0
        self.weight_visits[rows[:, None], col] += val != 0
        per_step = self.alpha * self.pair_visits[rows, pair] ** -self.alpha_exponent
        if not self.per_weight.any():
            return per_step
        own = self.alpha[:, None] * np.maximum(self.weight_visits, 1.0) ** -self.alpha_exponent[:, None]
        return np.where(self.per_weight[:, None], own, per_step[:, None])

    def update(self, s, a, r, discount, s_next, gamma_prev, v, active=None) -> np.ndarray:
        """Steps 2-5 of the module docstring for one transition per run; returns ``V'``.

        Runs where ``active`` is False keep their weights (step sizes zero)."""
        rows, d = self.rows, self.dim
        idx, val = self.features.index[s], self.features.value[s]
        col = a[:, None] * d + idx                           # gradient entries of Q(S, A)
        v_next = self.q_values(s_next).max(axis=1)
        delta = r + discount * v_next - v
        q_sa = (self.w[rows[:, None], col] * val).sum(axis=1)
        decay = (self.lam * gamma_prev)[:, None]
        source = self.y if self.expected else self.e
        self.e = decay * source
        self.e[rows[:, None], col] += val
        alpha = self._step_sizes(s, a, col, val)
        if active is not None:
            alpha = alpha * (active[:, None] if alpha.ndim == 2 else active)
        if alpha.ndim == 1:
            dw = (alpha * delta)[:, None] * self.e
            dw[rows[:, None], col] += (alpha * (v - q_sa))[:, None] * val
        else:                                                # one step size per weight
            dw = delta[:, None] * alpha * self.e
            dw[rows[:, None], col] += alpha[rows[:, None], col] * (v - q_sa)[:, None] * val
        self.w += dw
        if self.expected:
            at = (rows * self.n_actions + a)[:, None] * d + idx     # B x k rows of Theta_A
            z = np.einsum("bkd,bk->bd", self.theta_rows[at], val)
            beta = self.beta if active is None else self.beta * active
            step = beta[:, None] * (self.e - z)
            for j in range(idx.shape[1]):
                self.theta_rows[at[:, j]] += val[:, j:j + 1] * step
            z += step * (val * val).sum(axis=1)[:, None]
            self.y = (1.0 - self.eta)[:, None] * z + self.eta[:, None] * self.e
        return v_next


def run_control(mdp: FiniteMDP, configs: list[ControlConfig], seeds, n_episodes: int,
                max_steps: int = 200, features: SparseFeatures | None = None) -> ControlResult:
    """Every config with every seed (config-major runs), ``n_episodes`` each, all runs in lockstep."""
    seeds = list(seeds)
    if n_episodes < 1 or max_steps < 1:
        raise InputError("The number of episodes and the episode length cap must be at least 1.")
    runs = [c for c in configs for _ in seeds]
    learner = QLearner(runs, mdp, features)
    table = TransitionTable.of(mdp)
    start_cum = np.cumsum(mdp.start_distribution())
    start_cum /= start_cum[-1]
    draws = RunUniforms([np.random.default_rng(int(s)) for _ in configs for s in seeds], width=6)
    B = len(runs)
    lengths = np.zeros((B, n_episodes), dtype=int)
    returns = np.zeros((B, n_episodes))
    episode = np.zeros(B, dtype=int)
    steps_in_episode = np.zeros(B, dtype=int)
    episode_return = np.zeros(B)
    u = draws.next()
    s = _draw_start(start_cum, u[:, 0])
    gamma_prev = np.zeros(B)
    v = learner.q_values(s).max(axis=1)
    with np.errstate(over="ignore", invalid="ignore"):
        while np.any(episode < n_episodes):
            live = episode < n_episodes
            u = draws.next()
            a = learner.act(s, u[:, 1], u[:, 2])
            s_next, r, disc = table.step(s, a, u[:, 3], u[:, 4])
            r = np.where(live, r, 0.0)
            v_next = learner.update(s, a, r, disc, s_next, gamma_prev, v, live)
            steps_in_episode += 1
            episode_return += r
            done = (disc == 0.0) | (steps_in_episode >= max_steps)
            finished = done & live
            lengths[finished, episode[finished]] = steps_in_episode[finished]
            returns[finished, episode[finished]] = episode_return[finished]
            episode[done] += 1
            restart = _draw_start(start_cum, u[:, 5])
            s = np.where(done, restart, s_next)
            gamma_prev = np.where(done, 0.0, disc)
            v = np.where(done, learner.q_values(s).max(axis=1), v_next)
            steps_in_episode[done] = 0
            episode_return[done] = 0.0
    q = learner.q_table()
    diverged = ~np.isfinite(q).all(axis=(1, 2)) | (np.abs(np.nan_to_num(q, nan=np.inf)) > DIVERGENCE_LIMIT).any(axis=(1, 2))
    return ControlResult(list(configs), lengths, returns, q, diverged)
