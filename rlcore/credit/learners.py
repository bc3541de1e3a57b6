"""Prediction with traces: TD(lambda) and ET(lambda, eta), batched over runs (Ch. 6).

One :class:`TraceLearner` advances ``B`` independent runs (seeds x hyperparameters)
by one transition per call of :meth:`TraceLearner.step`; each run has its own
lambda, eta, step sizes and state.  The app animates a batch of one, the sweeps
vectorise over hundreds: the update equations are the same code.

Values are linear, ``V_w(s) = w^T x(s)`` (tabular: ``x(s)`` one-hot, see
:mod:`rlcore.credit.features`), so ``grad_w V_w(S_t) = x_t``.  With
``gamma_t`` the discount of the transition into ``S_t`` (0 at an episode start, which
resets every trace):

* TD error (eq. 6.1): ``delta_t = R_{t+1} + gamma_{t+1} V(S_{t+1}) - V(S_t)``.
* TD(lambda) (§6.1), accumulating trace: ``e_t = gamma_t lambda e_{t-1} + x_t``,
  ``Delta w = alpha delta_t e_t``; TD(0) is lambda = 0.  Replacing traces
  (option): ``e_t[i] = x_t[i]`` where ``x_t[i] != 0``.
* ET(lambda, eta) (Alg. 2, eq. 6.2-6.3), in the order of Alg. 2:

  1. ``e_t = gamma_t lambda e_{t-1} + x_t`` (the instantaneous trace);
  2. ``Theta <- Theta + beta (target_t - z_Theta(S_t)) x_t^T``: a gradient step on
     ``1/2 ||target_t - Theta x_t||^2`` (§6.2.1), with ``target_t = e_t`` (Alg. 2,
     the default) or the eq. 6.8 target ``x_t + gamma_t lambda y_{t-1}`` (option
     ``target="mixture"``: with eta = 0 it depends on one transition only, so
     expected traces can be learned from replayed single transitions);
  3. the mixture trace (eq. 6.3), with the updated ``z``:
     ``y_t = (1 - eta) z_Theta(S_t) + eta (gamma_t lambda y_{t-1} + x_t)``;
  4. ``Delta w = alpha delta_t y_t``.

  eta = 0 is ET(lambda) (``y_t = z(S_t)``), eta = 1 is TD(lambda) (``y_t = e_t``).
  Tabular ``z(s) = Theta e_s`` is column ``s`` of ``Theta``; with
  ``beta = n_t(s)^-1`` it is the empirical mean of the traces seen in ``s``
  (Proposition 2).

Step sizes follow :mod:`rlcore.credit.schedules`; visit counts ``n_t(s)`` are kept
per state (also with features), the visit counted before the step.

:mod:`rlcore.credit.reference` states each update as a pure function of one transition.
``path`` (:data:`PATHS`) chooses how a learner computes it:

* ``"fast"`` (default): every shortcut that applies.  Tabular traces are updated on the
  states of the current episode only (the trace is zero elsewhere), and ET's update of
  ``z(S_t)`` on that support touches only the columns that can be non-zero;
* ``"support"``: the episode support without ET's column restriction (full rows of ``z``;
  the column restriction gives these numbers bit for bit);
* ``"dense"``: every update on the full ``B x d`` arrays;
* ``"reference"``: the pure functions of :mod:`rlcore.credit.reference`, one run at a time,
  in float64, counting their own visits (slow; for tests and for checking a result).

The paths agree to rounding (the tests step them side by side on random MDPs).

A batch of one run on the ``"fast"`` path in float64 (the Credit page's runs, ``rlcore credit
--seeds 1``) takes none of the batch's shortcuts: :meth:`TraceLearner.run_stream` and
:meth:`TraceLearner.step` run the plain per-transition update on 1-D arrays and Python scalars
(the equations above, as :mod:`rlcore.credit.reference` states them), which costs what a lean
hand-written numpy loop costs, where the batch's fancy-indexed bookkeeping costs several times it.

Two readings of the step size (``step_size``, :data:`STEP_SIZES`), which differ only
for visit-count schedules (with a constant or per-episode schedule the count is the
same for every weight, and the readings coincide):

* ``"per-step"`` (default): one scalar ``alpha_t = n_t(S_t)^-d`` per step, applied to
  the whole update ``Delta w = alpha_t delta_t y_t``.  This is the thesis's text: the
  caption of Fig 6.6 and §6.4.2 write ``alpha_t = 1/sqrt(n_t(S_t))``, a function of
  ``t`` and ``S_t`` alone, and Proposition 2's ``w_{t+1} = w_t + alpha_t delta_t z_t``
  has a scalar ``alpha_t``.
* ``"per-weight"``: weight ``i`` has its own step size ``alpha_i = n_t(i)^-d``,
  ``Delta w_i = alpha_i delta_t y_t[i]``, with ``n_t(i)`` the number of steps so far
  (the current one included) at which feature ``i`` was active, ``x_i(S_k) != 0``.
  Tabular features: ``n_t(i)`` is the visit count of state ``i``, so each state's value
  is averaged over its own visits, the classical stochastic-approximation schedule.
  With linear features it is the feature's activation count (a bias feature counts
  every step).  A weight never active yet has ``alpha_i = scale`` (its trace entry is
  zero anyway).  ``beta`` is unchanged: ``n_t(S_t)^-d`` for the update of ``z(S_t)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from . import reference
from .features import SparseFeatures, tabular_features
from .schedules import Schedule, ScheduleArrays, per_episode, resolve_beta

ALGOS = ("td", "et")
TRACES = ("accumulating", "replacing")
TARGETS = ("instantaneous", "mixture")
#: Readings of a visit-count step size (module docstring): one scalar per step, or one per weight.
STEP_SIZES = ("per-step", "per-weight")
#: How a learner computes its updates (module docstring): all agree to rounding.
PATHS = ("fast", "support", "dense", "reference")

#: Tabular traces are updated on the states of the current episode only while an
#: episode has visited at most ``n_states / SUPPORT_RATIO`` of them (then densely):
#: the trace is zero elsewhere, and fancy-indexed updates cost several dense ones.
SUPPORT_RATIO = 8

#: ET's tabular update on the episode support touches only the columns of ``z(S_t)`` that
#: can be non-zero in some run (those of the traces ever seen in the batch's current states)
#: while they are at most ``dim / COLUMN_RATIO`` of them; the other entries are exact zeros,
#: whose update leaves ``Theta`` and ``w`` bit for bit as they are.  Below ``COLUMN_MIN_DIM``
#: states the bookkeeping costs more than the full rows (measured on the multi-chain sweep: m = 32,
#: 131 states, 8% faster with it; m = 16, 67 states, even).
COLUMN_RATIO = 2
COLUMN_MIN_DIM = 100

#: Values beyond this magnitude count as diverged (no return in the thesis's
#: environments comes within orders of magnitude of it).
DIVERGENCE_LIMIT = 1e6


def _schedule_terms(schedule: Schedule) -> tuple[int, float, float]:
    """``(code, scale, exponent)`` of a schedule as Python numbers (:func:`_step_size` reads them)."""
    return int(schedule.code), float(schedule.scale), float(schedule.exponent)


def _step_size(terms: tuple[int, float, float], episode: float, visits: float) -> float:
    """One run's step size, as :class:`~rlcore.credit.schedules.ScheduleArrays` evaluates a batch's."""
    code, scale, exponent = terms
    count = visits if code == 2 else episode if code == 1 else 1.0
    return scale * count ** -exponent


def check_path(path: str) -> str:
    """``path`` if it is one of :data:`PATHS`, else an InputError naming them."""
    if path not in PATHS:
        raise InputError(f"The update path must be one of {', '.join(PATHS)}; got {path!r}.")
    return path


def _unit_interval(name: str, value: float) -> float:
    value = float(value)
    if not 0.0 <= value <= 1.0:
        raise InputError(f"{name} must be in [0, 1], got {value}.")
    return value


@dataclass(frozen=True)
class TraceConfig:
    """One prediction learner: ``algo="td"`` for TD(lambda), ``"et"`` for ET(lambda, eta).

    ``beta`` (the expected-trace step size) follows ``alpha`` unless given;
    ``step_size`` is the reading of a visit-count ``alpha`` (module docstring).
    """

    algo: str = "et"
    lam: float = 0.9
    eta: float = 0.0
    alpha: Schedule = field(default_factory=per_episode)
    beta: Schedule | None = None
    trace: str = "accumulating"
    target: str = "instantaneous"
    step_size: str = "per-step"

    def __post_init__(self):
        if self.algo not in ALGOS:
            raise InputError(f"The algorithm must be one of {', '.join(ALGOS)}; got {self.algo!r}.")
        if self.trace not in TRACES:
            raise InputError(f"The trace must be one of {', '.join(TRACES)}; got {self.trace!r}.")
        if self.target not in TARGETS:
            raise InputError(f"The trace target must be one of {', '.join(TARGETS)}; got {self.target!r}.")
        if self.step_size not in STEP_SIZES:
            raise InputError(f"The step-size reading must be one of {', '.join(STEP_SIZES)}; got {self.step_size!r}.")
        object.__setattr__(self, "lam", _unit_interval("lambda", self.lam))
        object.__setattr__(self, "eta", _unit_interval("eta", self.eta))

    @property
    def beta_schedule(self) -> Schedule:
        return resolve_beta(self.alpha, self.beta)

    @property
    def label(self) -> str:
        if self.algo == "td":
            return f"TD({self.lam:g})"
        return f"ET({self.lam:g})" if self.eta == 0 else f"ET({self.lam:g}, {self.eta:g})"


def batch_kind(config: TraceConfig) -> tuple:
    """What runs of one :class:`TraceLearner` batch share."""
    return config.algo, config.trace, config.target, config.step_size


def td(lam: float, alpha: Schedule, **kwargs) -> TraceConfig:
    return TraceConfig("td", lam, 1.0, alpha, **kwargs)


def et(lam: float, alpha: Schedule, eta: float = 0.0, **kwargs) -> TraceConfig:
    return TraceConfig("et", lam, eta, alpha, **kwargs)


class TraceLearner:
    """``B`` runs of one algorithm (the same ``algo``, ``trace``, ``target`` and ``step_size``), stepped together.

    Exposes ``w`` (``B x d`` weights), :meth:`values` (``B x S``), :meth:`trace`
    (the trace that multiplies ``alpha delta`` in the last update), :meth:`expected_trace`,
    and ``delta`` / ``alpha_used`` of the last step.
    """

    def __init__(self, configs: list[TraceConfig], n_states: int, features: SparseFeatures | None = None,
                 dtype=np.float64, path: str = "fast", batched: bool = False):
        """``dtype`` float32 halves the memory traffic of large sweeps (values of order 10
        keep about 6 significant digits, far below the errors being measured); ``path``
        is one of :data:`PATHS` (module docstring); ``batched`` keeps a single run on the
        batch's code (its shortcuts), for the tests that check them on one run."""
        if not configs:
            raise InputError("Give at least one learner configuration.")
        self.path = check_path(path)
        #: A single float64 run on the fast path: the plain loop of :meth:`_single_loop_function`.
        self.single = len(configs) == 1 and path == "fast" and np.dtype(dtype) == np.float64 and not batched
        kinds = {batch_kind(c) for c in configs}
        if len(kinds) != 1:
            raise ValueError("a TraceLearner batch needs one algo, trace, target and step-size reading; "
                             "group the configs")
        self.configs = list(configs)
        self.algo, self.trace_kind, self.target, self.step_size = kinds.pop()
        self.features = tabular_features(n_states) if features is None else features
        if self.features.n_states != n_states:
            raise InputError(f"The features have {self.features.n_states} rows but the MDP has {n_states} states.")
        B, d = len(configs), self.features.dim
        self.n_runs, self.n_states, self.dim = B, n_states, d
        self.rows = np.arange(B)
        self.lam = np.array([c.lam for c in configs], dtype)
        self.eta = np.array([c.eta for c in configs], dtype)
        self.alpha = ScheduleArrays.of([c.alpha for c in configs])
        self.beta = ScheduleArrays.of([c.beta_schedule for c in configs])
        self.w = np.zeros((B, d), dtype)
        self._scratch = np.zeros((B, d), dtype)
        # Tabular features (one index per state, value 1) skip the feature products.
        self._one_hot = self.features.index.shape[1] == 1 and bool(np.all(self.features.value == 1.0))
        self._identity = self._one_hot and bool(np.all(self.features.index[:, 0] == np.arange(n_states)))
        self._unit_values = np.ones((B, 1), self.features.value.dtype)     # x_t's non-zero entry, tabular
        self.e = np.zeros((B, d), dtype)
        # Flat views and row starts: one-dimensional gathers and scatters (``ndarray.take``,
        # ``flat[index] += ...``) cost a third of the two-dimensional ``w[rows, s]`` ones.
        self._w_flat, self._e_flat = self.w.reshape(-1), self.e.reshape(-1)
        self._row_starts = self.rows * d                      # row b of a flat B x d array
        self._row_offsets = self._row_starts[:, None]
        self.expected = self.algo == "et"
        self._y_at = None
        if self.expected:
            self._y = np.zeros((B, d), dtype)
            # theta[j, b] is column j of run b's Theta: z_Theta(s) = sum_j x(s)[j] theta[j, b].
            # Feature-major, so runs in the same state read neighbouring rows.
            self.theta = np.zeros((d, B, d), dtype)
            self._theta_rows = self.theta.reshape(d * B, d)   # row j*B + b
            self._pure_expected = bool(np.all(self.eta == 0.0))
            self._column = np.zeros((B, d), dtype)
            self._step = np.zeros((B, d), dtype)
        # Episode support (tabular TD, and ET with eta = 0 and the instantaneous target):
        # the states visited in the current episode, where alone the trace is non-zero.
        self._support_cap = (n_states // SUPPORT_RATIO if self._identity and path in ("fast", "support")
                             and not self.single else 0)
        if self.expected and not (self._pure_expected and self.target == "instantaneous"):
            self._support_cap = 0
        if self._support_cap >= 2:
            # The support as positions in the flat B x d arrays (row start + state): the gathers' indices.
            self._support_at = np.zeros((B, self._support_cap), dtype=int)
            self._support_flat, self._support_starts = self._support_at.reshape(-1), self.rows * self._support_cap
            self._support_len = np.zeros(B, dtype=int)
            self._support_longest = 0           # max(_support_len), kept as a Python int
        # ET on the support: which columns of z(s) some run may have made non-zero, per state.
        self._columns_seen = (np.zeros((n_states, d), bool) if path == "fast" and self.expected
                              and self._support_cap >= 2 and d >= COLUMN_MIN_DIM else None)
        if self._columns_seen is not None:
            self._n_columns = np.zeros(n_states, dtype=int)   # columns seen per state (row sums)
            self._state_marks = np.zeros(n_states, bool)     # the batch's current states
            # Which states each run's support holds (flat B x S, at ``here``) and how many of its
            # entries repeat one (a revisit appends its state again).
            self._in_support = np.zeros(B * n_states, bool)
            self._support_repeats = np.zeros(B, dtype=int)
        if self.step_size == "per-weight":
            # alpha_i per weight, refreshed where a feature is active (its count changed);
            # runs whose schedule does not count visits use the step's scalar everywhere.
            # Feature activation counts (tabular features need none: they are the visits).
            self.weight_visits = np.zeros((B, d))
            self.weight_alpha = np.repeat(self.alpha.scale.astype(dtype)[:, None], d, axis=1)
            self._counts_visits = self.alpha.code == 2
        self.visits = np.zeros((B, n_states))
        self.episode = np.zeros(B)
        self._decay = np.zeros(B, dtype)        # gamma_t lambda, the next step's trace decay (0 at a start)
        self.delta = np.zeros(B, dtype)
        self.alpha_used = np.zeros(B, dtype)
        if path == "reference":
            self._runs = [reference.initial_state(c, n_states, d) for c in configs]
            self._dense_features = self.features.dense()
        if self.single:
            self._single_loop = self._single_loop_function()

    # -- reading the state -------------------------------------------------
    def values(self) -> np.ndarray:
        """``V_w(s)`` for every run and state (``B x S``)."""
        f = self.features
        return np.einsum("bsk,sk->bs", self.w[:, f.index], f.value)

    @property
    def y(self) -> np.ndarray:
        """ET's trace ``y_t`` of the last update (``B x d``); after a column-restricted step it is
        read back from ``Theta`` (``y_t = z(S_t)``, eta = 0) when first asked for."""
        if self._y_at is not None:
            self._theta_rows.take(self._y_at, axis=0, out=self._y)
            self._y_at = None
        return self._y

    @y.setter
    def y(self, value: np.ndarray) -> None:
        self._y, self._y_at = value, None

    def trace(self) -> np.ndarray:
        """The trace of the last value update: ``e_t`` (TD) or ``y_t`` (ET), ``B x d``."""
        return self.y if self.expected else self.e

    def expected_trace(self, s: int) -> np.ndarray:
        """``z_Theta(s) = Theta x(s)`` for every run (``B x d``); zeros for TD learners."""
        if not self.expected:
            return np.zeros((self.n_runs, self.dim))
        idx, val = self.features.index[s], self.features.value[s]
        return np.einsum("kbd,k->bd", self.theta[idx], val)

    def expected_trace_matrix(self, run: int = 0) -> np.ndarray:
        """Run ``run``'s ``Theta^T`` (``d x d``): row ``j`` is ``z`` of feature ``j`` (tabular: row ``s`` is ``z(s)``)."""
        return self.theta[:, run, :]

    def diverged(self) -> np.ndarray:
        """Runs whose weights are non-finite or beyond :data:`DIVERGENCE_LIMIT`."""
        with np.errstate(invalid="ignore"):
            bad = ~np.isfinite(self.w) | (np.abs(self.w) > DIVERGENCE_LIMIT)
        return bad.any(axis=1)

    # -- learning ----------------------------------------------------------
    def begin_episode(self, runs: np.ndarray | None = None) -> None:
        """Start a new episode in ``runs`` (a boolean mask; default all): traces reset, ``k += 1``."""
        every = runs is None
        if self.single and (every or runs[0]):
            clock = self._single_clock
            clock[0], clock[1] = 0.0, clock[1] + 1.0
            self.episode[0] = clock[1]
            return
        if self.path == "reference":
            for b in range(self.n_runs) if every else np.flatnonzero(runs):
                self._publish(b, reference.begin_episode(self._runs[b]))
            return
        runs = slice(None) if every else runs
        self._decay[runs] = 0.0
        self.episode[runs] += 1
        if self._support_cap >= 2:
            self.e[runs] = 0.0
            self._support_len[runs] = 0
            self._support_longest = 0 if every else int(self._support_len.max())
            if self._columns_seen is not None:
                self._in_support.reshape(self.n_runs, -1)[runs] = False
                self._support_repeats[runs] = 0

    def step_sizes(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Count the visit to ``S_t`` (before the step) and return ``(alpha_t, beta_t)`` per run."""
        self.visits[self.rows, s] += 1.0
        n = self.visits[self.rows, s]
        beta = self.beta(self.episode, n) if self.expected else None
        return self.alpha(self.episode, n), beta

    def step(self, s: np.ndarray, r: np.ndarray, discount: np.ndarray, s_next: np.ndarray,
             active: np.ndarray | None = None, alpha: np.ndarray | None = None,
             beta: np.ndarray | None = None) -> None:
        """One transition ``(S_t, R_{t+1}, gamma_{t+1}, S_{t+1})`` per run (arrays of shape ``B``).

        Runs where ``active`` is False are left unchanged apart from their traces
        (their step sizes are zero); used to pad runs of unequal length.  ``alpha``
        and ``beta`` may be given precomputed (a sweep computes the schedules of all
        steps at once from the episode streams, :class:`rlcore.credit.engine.StreamStepSizes`);
        otherwise :meth:`step_sizes` counts the visit and evaluates them.  The reference path
        counts its own visits and takes no step sizes.
        """
        if self.path == "reference":
            if alpha is not None or beta is not None:
                raise ValueError("the reference path evaluates its own step sizes; pass none")
            self._reference_step(s, r, discount, s_next, active)
            return
        if self.single:
            if active is not None and not active[0]:      # a padded step: counted, then no step size
                if alpha is None:
                    self.step_sizes(s)
                alpha, beta = np.zeros(1), None if not self.expected else np.zeros(1)
            self._single_loop([int(s[0])], [float(r[0])], [float(discount[0])], [int(s_next[0])], [False], [False],
                              [None if alpha is None else float(alpha[0])], [None if beta is None else float(beta[0])])
            return
        if self._identity:                 # S_t's position in the flat B x d arrays, used again below
            here = self._row_starts + s
            v, v_next = self._w_flat.take(here), self._w_flat.take(self._row_starts + s_next)
        else:
            here, v, v_next = None, self._value(s), self._value(s_next)
        delta = r + discount * v_next - v
        if alpha is None:
            alpha, beta = self.step_sizes(s)
        if active is not None:
            alpha = alpha * active
            beta = None if beta is None else beta * active
        decay = self._decay
        if self.step_size == "per-weight":
            self._count_weights(s, here, alpha)
        if not (self._support_cap >= 2 and self._support_step(s, here, delta, alpha, beta, decay)):
            self._dense_step(s, delta, alpha, beta, decay)
            if self._columns_seen is not None:
                self._columns_seen[s] = True          # any column of z(S_t) may now be non-zero
                self._n_columns[s] = self.dim
        # lambda gamma_{t+1}, in the learners' float type (a new array: ``decay`` is not written)
        self._decay = np.multiply(self.lam, discount, dtype=self.w.dtype)
        self.delta, self.alpha_used = delta, alpha

    def run_stream(self, s, r, discount, s_next, first, last, alpha=None, beta=None, on_last=None) -> None:
        """A single run (:attr:`single`) over one stream: transition ``t`` is ``(s[t], r[t],
        discount[t], s_next[t])``, ``first[t]`` starts an episode and ``on_last(t)`` is called after
        each transition with ``last[t]``; ``alpha`` and ``beta`` (per transition) as in :meth:`step`:
        when not given, the learner counts the visits and evaluates its schedules."""
        if not self.single:
            raise ValueError("run_stream runs a single float64 run on the fast path")
        n = len(s)
        self._single_loop(s.tolist(), r.tolist(), discount.tolist(), s_next.tolist(), first.tolist(), last.tolist(),
                          [None] * n if alpha is None else alpha.tolist(),
                          [None] * n if beta is None else beta.tolist(), on_last)

    def _single_loop_function(self):
        """The single run's loop over transitions: steps 1-4 of the module docstring on 1-D arrays
        and Python scalars, the operations of :meth:`_dense_step` on its row in the same order.
        A closure over the run's arrays and settings, so the per-transition code reads locals, not
        attributes.  ``self._single_clock`` holds ``[gamma_t lambda, episode k]`` between calls."""
        w, e, visits = self.w[0], self.e[0], self.visits[0]
        expected, instantaneous = self.expected, self.target == "instantaneous"
        y, theta = (self._y[0], self.theta[:, 0, :]) if expected else (None, None)
        config = self.configs[0]
        lam, eta = float(config.lam), float(config.eta)
        alpha_terms = _schedule_terms(config.alpha)
        beta_terms = _schedule_terms(config.beta_schedule) if expected else None
        identity, per_weight = self._identity, self.step_size == "per-weight"
        accumulating = self.trace_kind == "accumulating"
        index, value = self.features.index, self.features.value
        add_gradient, update_z, value_of = self._add_gradient1, self._update_expected_trace1, self._value_of
        clock = self._single_clock = [0.0, 0.0]

        def publish(decay, episode, delta, alpha, y_state):
            """The loop's state where the learner's readers find it."""
            clock[:] = decay, episode
            self.episode[0], self.delta[0], self.alpha_used[0] = episode, delta, alpha
            self._y_at = None if y_state is None else np.array([y_state])

        def loop(states, rewards, discounts, next_states, firsts, lasts, alphas, betas, on_last=None):
            nonlocal w, e, y            # updated in place (``x *= ...`` rebinds to the same array)
            decay, episode = clock
            delta = alpha = 0.0
            y_state = None              # the state whose z is y_t, while y is left in Theta
            for t, (s, r, discount, s_next, first, last, alpha, beta) in enumerate(zip(
                    states, rewards, discounts, next_states, firsts, lasts, alphas, betas)):
                if first:                                   # begin_episode
                    decay, episode = 0.0, episode + 1.0
                if identity:
                    delta = r + discount * w.item(s_next) - w.item(s)
                    idx = val = None
                else:
                    idx, val = index[s], value[s]
                    delta = r + discount * value_of(s_next) - value_of(s)
                if alpha is None:
                    n = visits.item(s) + 1.0
                    visits[s] = n
                    alpha = _step_size(alpha_terms, episode, n)
                    beta = _step_size(beta_terms, episode, n) if expected else None
                if per_weight:
                    self._count_weights(np.array([s]), np.array([s]), np.array([alpha]))
                if not expected or instantaneous:
                    e *= decay
                    if idx is None and accumulating:
                        e[s] += 1.0
                    else:
                        add_gradient(e, s, idx, val)
                if not expected:
                    used = e
                else:
                    if instantaneous:
                        target = e
                    else:  # eq. 6.8: x_t + gamma_t lambda y_{t-1}
                        target = decay * y
                        add_gradient(target, s, idx, val)
                    if idx is None:          # z(s) is column s of Theta: row s of theta, updated in place
                        z = theta[s]
                        step = target - z
                        step *= beta
                        z += step
                    else:
                        z = update_z(idx, val, target, beta)
                    if eta == 0.0 and idx is None and instantaneous:
                        used = z             # y_t = z(S_t), read back from Theta when asked (``y``)
                        y_state = s
                    elif eta == 0.0:
                        y[:] = z
                        used = y
                    else:  # eq. 6.3
                        y *= eta * decay
                        add_gradient(y, s, idx, None if val is None else val * eta, scale=eta)
                        y += z * (1.0 - eta)
                        used = y
                if per_weight:
                    w += used * (0.0 if alpha == 0.0 else delta) * self.weight_alpha[0]
                else:
                    w += used * (alpha * delta)
                decay = lam * discount
                if last and on_last is not None:
                    publish(decay, episode, delta, alpha, y_state)
                    on_last(t)
            publish(decay, episode, delta, alpha, y_state)

        return loop

    def _value_of(self, s: int) -> float:
        """``w^T x(s)`` of the single run, summed feature by feature as :meth:`_value` does."""
        w, idx, val = self.w[0], self.features.index[s], self.features.value[s]
        v = w.item(idx[0]) * val.item(0)
        for j in range(1, idx.shape[0]):
            v += w.item(idx[j]) * val.item(j)
        return v

    def _add_gradient1(self, trace: np.ndarray, s: int, idx, val, scale: float = 1.0) -> None:
        """:meth:`_add_gradient` on the single run's 1-D ``trace`` (tabular when ``idx`` is None)."""
        if idx is None:
            if self.trace_kind == "accumulating":
                trace[s] += scale
            else:
                trace[s] = scale
        elif self.trace_kind == "accumulating":
            trace[idx] += val
        else:
            trace[idx] = np.where(val != 0, val, trace[idx])

    def _update_expected_trace1(self, idx, val, target: np.ndarray, beta: float) -> np.ndarray:
        """:meth:`_update_expected_trace` for the single run with linear features (the loop updates a
        tabular ``z`` in place); returns the updated ``z = Theta x``."""
        theta = self.theta[:, 0, :]
        z = theta[idx[0]] * val[0]
        for j in range(1, idx.shape[0]):
            z += theta[idx[j]] * val[j]
        step = target - z
        step *= beta
        for j in range(idx.shape[0]):
            theta[idx[j]] += val[j] * step
        z += step * float((val * val).sum())
        return z

    def _reference_step(self, s, r, discount, s_next, active) -> None:
        """Each active run's transition through :func:`rlcore.credit.reference.step`."""
        self.alpha_used[:] = 0.0
        for b, config in enumerate(self.configs):
            if active is None or active[b]:
                transition = reference.Transition(int(s[b]), float(r[b]), float(discount[b]), int(s_next[b]))
                self._publish(b, reference.step(self._runs[b], transition, config, self._dense_features))

    def _publish(self, b: int, state: reference.TraceState) -> None:
        """Keep run ``b``'s reference state and show it in the batch's arrays (``w``, ``e``, ``y``, ...)."""
        self._runs[b] = state
        self.w[b], self.e[b], self.visits[b], self.episode[b] = state.w, state.e, state.visits, state.episode
        self.delta[b], self.alpha_used[b] = state.delta, state.alpha
        if self.expected:
            self.y[b], self.theta[:, b, :] = state.y, state.theta.T
        if self.step_size == "per-weight":
            self.weight_visits[b] = state.feature_visits
            self.weight_alpha[b] = reference.weight_step_sizes(self.configs[b], state.alpha, state.feature_visits)

    def _count_weights(self, s, here, alpha) -> None:
        """Per-weight reading: count the active features of ``S_t`` and refresh their ``alpha_i``.

        ``alpha`` (the step's scalar, zero on padded steps) is used as it is by runs whose
        schedule does not count visits, where every weight has the same step size.
        """
        if self._identity:
            # Tabular: weight S_t's count is n_t(S_t) (``visits``, or the sweep's precomputed
            # counts), so its alpha_i is the step's alpha_t.
            self.weight_alpha.reshape(-1)[here] = alpha
        else:
            idx, val = self.features.index[s], self.features.value[s]
            rows = self.rows[:, None]
            active = val != 0
            self.weight_visits[rows, idx] += active
            count = np.maximum(self.weight_visits[rows, idx], 1.0)
            own = self.alpha.scale[:, None] * count ** -self.alpha.exponent[:, None]
            self.weight_alpha[rows, idx] = np.where(active, own, self.weight_alpha[rows, idx])
        if not self._counts_visits.all():
            uniform = ~self._counts_visits
            self.weight_alpha[uniform] = alpha[uniform, None]
        self._padded = alpha == 0

    def _apply(self, used: np.ndarray, coef: np.ndarray) -> None:
        """``w += coef * used`` (per-step, ``coef = alpha delta``) or ``w += delta alpha_i used_i``
        (per-weight, ``coef = delta`` with padded steps zeroed)."""
        np.multiply(used, coef[:, None], out=self._scratch)
        if self.step_size == "per-weight":
            self._scratch *= self.weight_alpha
        self.w += self._scratch

    def _coef(self, alpha, delta) -> np.ndarray:
        if self.step_size == "per-weight":
            return np.where(self._padded, 0.0, delta).astype(self.w.dtype)
        return alpha * delta

    def _dense_step(self, s, delta, alpha, beta, decay) -> None:
        """Steps 1-4 of the module docstring on the full ``B x d`` arrays."""
        if self._identity:         # the tabular features' rows, without gathering them
            idx, val = s[:, None], self._unit_values
        else:
            idx, val = self.features.index[s], self.features.value[s]      # B x k
        if self.expected:
            if self.target == "instantaneous":
                self.e *= decay[:, None]
                self._add_gradient(self.e, idx, val)
                target = self.e
            else:  # eq. 6.8: x_t + gamma_t lambda y_{t-1}
                target = decay[:, None] * self.y
                self._add_gradient(target, idx, val)
            z = self._update_expected_trace(idx, val, target, beta)
            if self._pure_expected:        # eta = 0: y_t = z(S_t)
                self.y = z                 # (already so on the one-hot path)
            else:  # eq. 6.3: y_t = (1 - eta) z(S_t) + eta (gamma_t lambda y_{t-1} + x_t)
                self.y *= (self.eta * decay)[:, None]
                self._add_gradient(self.y, idx, val * self.eta[:, None])
                z *= (1.0 - self.eta)[:, None]
                self.y += z
            used = self.y
        else:
            self.e *= decay[:, None]
            self._add_gradient(self.e, idx, val)
            used = self.e
        self._apply(used, self._coef(alpha, delta))

    def _support_step(self, s, here, delta, alpha, beta, decay) -> bool:
        """The tabular update restricted to the episode's states; False (nothing done
        but the bookkeeping) when some run's episode has outgrown the support.

        Same equations as the dense path: ``e`` is zero off the support, so TD's
        ``w += alpha delta e`` and the trace decay only touch the support, and ET's
        ``z <- z + beta (e - z) = (1 - beta) z + beta e`` needs ``e`` there only.
        Padding slots repeat states whose trace is zero or already listed, and every
        fancy-indexed write is idempotent under repeats.
        """
        rows, n = self.rows, self._support_len
        if self._support_longest >= self._support_cap:     # some run's support is full
            room = n < self._support_cap
            self._support_at[rows[room], n[room]] = here[room]
            n[room] += 1
            if self._columns_seen is not None:
                self._support_repeats[room] += self._in_support.take(here[room])
                self._in_support[here[room]] = True
            return False
        self._support_flat[self._support_starts + n] = here
        n += 1
        if self._columns_seen is not None:
            self._support_repeats += self._in_support.take(here)
            self._in_support[here] = True
        self._support_longest += 1
        # Flat indices into the B x d arrays (e, w): one-dimensional gathers are the cheap ones.
        at_support = self._support_at[:, : self._support_longest]
        e = self._e_flat
        e[at_support] = e.take(at_support) * decay[:, None]
        if self.trace_kind == "accumulating":
            e[here] += 1.0
        else:
            e[here] = 1.0
        coef = self._coef(alpha, delta)[:, None]
        if not self.expected:
            step = coef * e.take(at_support)
            if self.step_size == "per-weight":
                step *= self.weight_alpha.reshape(-1)[at_support]
            self._w_flat[at_support] += step
            return True
        at = s * self.n_runs + rows
        if self._columns_seen is not None:
            if self._mark_columns(s, at_support) and np.isfinite(coef).all():
                self._support_column_step(s, at, at_support, beta, coef)
                return True
            marks = self._state_marks
            marks[:] = False
            marks[s] = True
            columns = np.flatnonzero(self._columns_seen[marks].any(axis=0))
            if columns.size * COLUMN_RATIO <= self.dim and np.isfinite(coef).all():
                self._column_step(at, columns, at_support, beta, coef)
                return True
        column = self._y
        self._y_at = None
        self._theta_rows.take(at, axis=0, out=column)
        column *= (1.0 - beta)[:, None]
        column.reshape(-1)[at_support] += beta[:, None] * e.take(at_support)
        self._theta_rows[at] = column
        self._apply(column, coef[:, 0])
        return True

    def _mark_columns(self, s, at_support) -> bool:
        """Mark the support's columns as seen in ``z(S_t)``; True when every run's support holds
        every column ever seen in its ``z(S_t)`` (then no other column of it can be non-zero).

        A run's first ``n`` support entries are the states it visited in the episode (with
        repeats on a revisit), all marked seen: when ``S_t`` has exactly as many columns seen
        as the support has distinct states, they are those states (the slots after the first
        ``n`` repeat some of them).
        """
        seen = self._columns_seen.reshape(-1)
        at = (s * self.dim - self._row_starts)[:, None] + at_support        # (S_t, support state)
        fresh = ~seen.take(at)
        if fresh.any():
            seen[at] = True
            changed = np.unique(s[fresh.any(axis=1)])
            self._n_columns[changed] = self._columns_seen[changed].sum(axis=1)
        distinct = self._support_len - self._support_repeats
        return bool((self._n_columns.take(s) == distinct).all())

    def _support_column_step(self, s, at, at_support, beta, coef) -> None:
        """:meth:`_column_step` with each run's own support as its columns (when
        :meth:`_mark_columns` says they hold every non-zero entry of ``z(S_t)``): the same
        operations per entry, so ``Theta`` and ``w`` come out bit for bit equal, on the few
        entries of each run rather than the union over the runs (on the multi-chain, one chain
        each instead of the chains of every seed).  Repeated slots compute the same values."""
        theta = self._theta_rows.reshape(-1)
        # Entry (S_t, b, j) of Theta is at (S_t B + b) d + j = S_t B d + (b d + j).
        block = (s * (self.n_runs * self.dim))[:, None] + at_support
        z = theta.take(block)
        z *= (1.0 - beta)[:, None]
        z += beta[:, None] * self._e_flat.take(at_support)
        theta[block] = z
        update = (z * coef).astype(self.w.dtype, copy=False)
        if self.step_size == "per-weight":
            update *= self.weight_alpha.reshape(-1)[at_support]
        self._w_flat[at_support] += update
        self._y_at = at

    def _column_step(self, at, columns, at_support, beta, coef) -> None:
        """ET's support step on ``columns`` alone (every other entry of ``z(S_t)`` is zero in
        every run): the same operations, in the same order and precision, as on the full rows -
        ``z <- (1 - beta) z``, ``z[support] += beta e[support]``, ``w += alpha delta z`` -
        so ``Theta`` and ``w`` come out bit for bit equal (a finite ``coef`` adds exact zeros
        elsewhere; the caller checks it)."""
        theta = self._theta_rows.reshape(-1)
        block = (at * self.dim)[:, None] + columns
        z = theta.take(block)
        z *= (1.0 - beta)[:, None]
        in_z = (self.rows * columns.size)[:, None] + columns.searchsorted(at_support - self._row_offsets)
        z.reshape(-1)[in_z] += beta[:, None] * self._e_flat.take(at_support)
        theta[block] = z
        update = (z * coef).astype(self.w.dtype, copy=False)
        at_w = self._row_offsets + columns
        if self.step_size == "per-weight":
            update *= self.weight_alpha.reshape(-1)[at_w]
        self._w_flat[at_w] += update
        self._y_at = at

    def _value(self, s: np.ndarray) -> np.ndarray:
        f = self.features
        idx, val = f.index[s], f.value[s]
        if self._one_hot:
            return self.w[self.rows, idx[:, 0]]
        v = self.w[self.rows, idx[:, 0]] * val[:, 0]
        for j in range(1, idx.shape[1]):
            v += self.w[self.rows, idx[:, j]] * val[:, j]
        return v

    def _update_expected_trace(self, idx, val, target, beta) -> np.ndarray:
        """``Theta += beta (target - Theta x) x^T``; returns the updated ``z = Theta x`` (B x d)."""
        rows = self._theta_rows
        if self._one_hot:              # z(s) is column s of Theta
            at = idx[:, 0] * self.n_runs + self.rows
            # Preallocated buffers: fresh B x d temporaries each step cost page faults.
            column = self._y if self._pure_expected else self._column
            rows.take(at, axis=0, out=column)
            np.subtract(target, column, out=self._step)
            self._step *= beta[:, None]
            column += self._step
            rows[at] = column
            return column
        at = idx * self.n_runs + self.rows[:, None]
        z = rows[at[:, 0]] * val[:, :1]
        for j in range(1, idx.shape[1]):
            z += rows[at[:, j]] * val[:, j:j + 1]
        step = target - z
        step *= beta[:, None]
        for j in range(idx.shape[1]):
            rows[at[:, j]] += val[:, j:j + 1] * step
        z += step * (val * val).sum(axis=1)[:, None]
        return z

    def _add_gradient(self, trace: np.ndarray, idx: np.ndarray, val: np.ndarray) -> None:
        """``trace += x_t`` (accumulating) or ``trace[i] = x_t[i]`` where ``x_t[i] != 0`` (replacing)."""
        if self._one_hot and self.trace_kind == "accumulating":
            trace.reshape(-1)[self._row_starts + idx[:, 0]] += val[:, 0]
            return
        where = (self.rows[:, None], idx)
        if self.trace_kind == "accumulating":
            trace[where] += val
        else:
            trace[where] = np.where(val != 0, val, trace[where])
