"""The prediction learners of Chapter 6 as pure functions of one transition: the reference path.

Each update takes the state of one learner (:class:`TraceState`) and one transition
``(S_t, R_{t+1}, gamma_{t+1}, S_{t+1})`` and returns the new state.  Nothing is batched,
cached, restricted to the states of the episode or to columns: every vector is a dense
numpy array of length ``d`` and ``Theta`` a dense ``d x d`` matrix with
``z_Theta(s) = Theta x(s)``.  This is the readable statement of what
:class:`rlcore.credit.learners.TraceLearner` computes on its fast paths; the tests step
both on random MDPs and compare them step for step.  ``path="reference"`` on
:class:`~rlcore.credit.learners.TraceLearner` or :func:`rlcore.credit.run_prediction`
runs this code through the normal entry points.

Values are linear, ``V_w(s) = w^T x(s)`` (tabular: ``x(s)`` one-hot), so
``grad_w V_w(S_t) = x_t``.  ``gamma_t`` is the discount of the transition into ``S_t``
(0 at an episode start); the state keeps ``decay = gamma_t lambda``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Iterable, NamedTuple

import numpy as np

from .schedules import Schedule

if TYPE_CHECKING:                      # learners.py runs its reference path through this module
    from .learners import TraceConfig


class Transition(NamedTuple):
    """``(S_t, R_{t+1}, gamma_{t+1}, S_{t+1})``: states as indices into the feature matrix."""

    s: int
    r: float
    discount: float
    s_next: int


@dataclass(frozen=True, eq=False)
class TraceState:
    """One learner between two transitions.

    ``w`` the value weights, ``e`` the instantaneous trace ``e_{t-1}``, ``y`` the trace of
    the last value update (``y_{t-1}``: ``e`` for TD, the mixture trace for ET), ``theta``
    ET's ``Theta`` (``d x d``; ``None`` for TD), ``decay = gamma_t lambda`` for the next
    step, ``visits`` the visit count ``n_t(s)`` per state, ``feature_visits`` the number of
    steps at which each feature was active (``x_i != 0``), ``episode`` the episode number
    ``k``; ``delta``, ``alpha`` and ``beta`` those of the last step.
    """

    w: np.ndarray
    e: np.ndarray
    y: np.ndarray
    theta: np.ndarray | None
    decay: float
    visits: np.ndarray
    feature_visits: np.ndarray
    episode: int
    delta: float = 0.0
    alpha: float = 0.0
    beta: float = 0.0


# -- the pieces of one update ------------------------------------------------------------

def td_error(w: np.ndarray, x: np.ndarray, r: float, discount: float, x_next: np.ndarray) -> float:
    """``delta_t = R_{t+1} + gamma_{t+1} V_w(S_{t+1}) - V_w(S_t)`` (eq. 6.1), ``V_w(s) = w^T x(s)``."""
    return r + discount * float(w @ x_next) - float(w @ x)


def accumulating_trace(e: np.ndarray, decay: float, x: np.ndarray) -> np.ndarray:
    """``e_t = gamma_t lambda e_{t-1} + grad_w V_w(S_t)`` (§6.1, TD(lambda); Alg. 2 line 8)."""
    return decay * e + x


def replacing_trace(e: np.ndarray, decay: float, x: np.ndarray) -> np.ndarray:
    """``e_t = gamma_t lambda e_{t-1}``, then ``e_t[i] = x_t[i]`` where ``x_t[i] != 0`` (replacing traces,
    the option beside §6.1's accumulating trace)."""
    return np.where(x != 0, x, decay * e)


TRACE_RULES = {"accumulating": accumulating_trace, "replacing": replacing_trace}


def eligibility_trace(kind: str, e: np.ndarray, decay: float, x: np.ndarray) -> np.ndarray:
    """The instantaneous trace of ``kind`` (``"accumulating"`` or ``"replacing"``)."""
    return TRACE_RULES[kind](e, decay, x)


def expected_trace(theta: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``z_Theta(s) = Theta x(s)`` (§6.3; tabular: column ``s`` of ``Theta``)."""
    return theta @ x


def expected_trace_update(theta: np.ndarray, x: np.ndarray, target: np.ndarray, beta: float) -> np.ndarray:
    """``Theta + beta (target_t - z_Theta(S_t)) x_t^T``: one gradient step on
    ``1/2 ||target_t - Theta x_t||^2`` (§6.2.1; Alg. 2 line 9 with ``target_t = e_t``)."""
    return theta + beta * np.outer(target - expected_trace(theta, x), x)


def mixture_target(kind: str, y_prev: np.ndarray, decay: float, x: np.ndarray) -> np.ndarray:
    """``x_t + gamma_t lambda y_{t-1}`` (eq. 6.8): the expected trace's target from one transition
    (with eta = 0, ``y_{t-1} = z(S_{t-1})``); replacing traces replace where ``x_t != 0``."""
    return eligibility_trace(kind, y_prev, decay, x)


def mixture_trace(kind: str, z: np.ndarray, y_prev: np.ndarray, decay: float, x: np.ndarray,
                  eta: float) -> np.ndarray:
    """``y_t = (1 - eta) z_Theta(S_t) + eta (gamma_t lambda y_{t-1} + x_t)`` (eq. 6.3).

    eta = 0 gives ``z_Theta(S_t)`` (ET(lambda), eq. 6.2), eta = 1 the instantaneous trace
    (TD(lambda)); replacing traces replace where ``x_t != 0`` inside the bracket.
    """
    return (1.0 - eta) * z + eta * eligibility_trace(kind, y_prev, decay, x)


def step_size(schedule: Schedule, episode: int, count: float) -> float:
    """``scale * c^-exponent`` with ``c`` = 1 (constant), the episode number ``k`` (per episode,
    §6.4.1: ``1/sqrt(k)``) or the visit count ``n_t(S_t)``, the current visit included (Fig 6.6)."""
    c = {"constant": 1.0, "episode": float(episode), "visits": float(count)}[schedule.kind]
    return schedule.scale * c ** -schedule.exponent


def weight_step_sizes(config: TraceConfig, alpha: float, feature_visits: np.ndarray) -> np.ndarray:
    """The step size of each weight.

    ``"per-step"``: ``alpha_t`` for every weight.  ``"per-weight"`` with a visit-count schedule:
    ``alpha_i = scale * n_t(i)^-exponent``, ``n_t(i)`` the steps so far (this one included) at
    which feature ``i`` was active, ``scale`` for a feature never active (its trace is zero);
    other schedules give every weight the same count, hence ``alpha_t``.
    """
    if config.step_size == "per-step" or config.alpha.kind != "visits":
        return np.full(feature_visits.shape, alpha)
    return config.alpha.scale * np.maximum(feature_visits, 1.0) ** -config.alpha.exponent


# -- the learner's state and one update ----------------------------------------------------

def initial_state(config: TraceConfig, n_states: int, dim: int) -> TraceState:
    """``w = 0``, ``Theta = 0`` (Alg. 2 line 1), traces zero, no visits, before the first episode."""
    zeros = np.zeros(dim)
    return TraceState(w=zeros, e=zeros, y=zeros, theta=np.zeros((dim, dim)) if config.algo == "et" else None,
                      decay=0.0, visits=np.zeros(n_states), feature_visits=zeros, episode=0)


def begin_episode(state: TraceState) -> TraceState:
    """A new episode: ``e = 0`` (Alg. 2 line 3), ``y = 0``, ``gamma_0 = 0``, ``k += 1``."""
    zeros = np.zeros_like(state.w)
    return replace(state, e=zeros, y=zeros, decay=0.0, episode=state.episode + 1)


def count_visit(state: TraceState, s: int, x: np.ndarray) -> TraceState:
    """``n_t(S_t) += 1`` and ``n_t(i) += 1`` for every active feature, before the step's step sizes."""
    visits = state.visits.copy()
    visits[s] += 1.0
    return replace(state, visits=visits, feature_visits=state.feature_visits + (x != 0))


def td_lambda_step(state: TraceState, transition: Transition, config: TraceConfig,
                   features: np.ndarray) -> TraceState:
    """TD(lambda) (§6.1) on one transition; TD(0) is lambda = 0::

        delta_t = R_{t+1} + gamma_{t+1} w^T x_{t+1} - w^T x_t      (eq. 6.1)
        e_t     = gamma_t lambda e_{t-1} + x_t                     (accumulating; or replacing)
        w      <- w + alpha_t delta_t e_t                          (per weight: alpha_i)

    ``features`` is the dense ``S x d`` matrix, row ``s`` = ``x(s)``.
    """
    s, r, discount, s_next = transition
    x, x_next = features[s], features[s_next]
    delta = td_error(state.w, x, r, discount, x_next)
    state = count_visit(state, s, x)
    alpha = step_size(config.alpha, state.episode, state.visits[s])
    e = eligibility_trace(config.trace, state.e, state.decay, x)
    w = state.w + weight_step_sizes(config, alpha, state.feature_visits) * delta * e
    return replace(state, w=w, e=e, y=e, decay=config.lam * discount, delta=delta, alpha=alpha)


def et_step(state: TraceState, transition: Transition, config: TraceConfig,
            features: np.ndarray) -> TraceState:
    """ET(lambda, eta) on one transition: lines 7-10 of Alg. 2 with the mixture trace of eq. 6.3::

        delta_t = R_{t+1} + gamma_{t+1} w^T x_{t+1} - w^T x_t                 (line 7, eq. 6.1)
        e_t     = gamma_t lambda e_{t-1} + x_t                                (line 8)
        Theta  <- Theta + beta_t (target_t - Theta x_t) x_t^T                  (line 9, §6.2.1)
        y_t     = (1 - eta) Theta x_t + eta (gamma_t lambda y_{t-1} + x_t)     (eq. 6.3, updated Theta)
        w      <- w + alpha_t delta_t y_t                                     (line 10, eq. 6.2)

    ``target_t = e_t`` (Alg. 2, ``target="instantaneous"``) or the eq. 6.8 target
    ``x_t + gamma_t lambda y_{t-1}`` (``target="mixture"``, which needs no ``e_t``: it is
    not kept).  eta = 0 is ET(lambda) (``y_t = z_Theta(S_t)``), eta = 1 TD(lambda).
    """
    s, r, discount, s_next = transition
    x, x_next = features[s], features[s_next]
    delta = td_error(state.w, x, r, discount, x_next)
    state = count_visit(state, s, x)
    alpha = step_size(config.alpha, state.episode, state.visits[s])
    beta = step_size(config.beta_schedule, state.episode, state.visits[s])
    if config.target == "instantaneous":
        e = eligibility_trace(config.trace, state.e, state.decay, x)
        target = e
    else:
        e = state.e
        target = mixture_target(config.trace, state.y, state.decay, x)
    theta = expected_trace_update(state.theta, x, target, beta)
    y = mixture_trace(config.trace, expected_trace(theta, x), state.y, state.decay, x, config.eta)
    w = state.w + weight_step_sizes(config, alpha, state.feature_visits) * delta * y
    return replace(state, w=w, e=e, y=y, theta=theta, decay=config.lam * discount, delta=delta, alpha=alpha,
                   beta=beta)


def step(state: TraceState, transition: Transition, config: TraceConfig, features: np.ndarray) -> TraceState:
    """One transition of ``config``'s learner: :func:`td_lambda_step` or :func:`et_step`."""
    update = et_step if config.algo == "et" else td_lambda_step
    return update(state, transition, config, features)


def split_episodes(transitions) -> list[list[Transition]]:
    """The transitions of each episode, in order, from a :class:`rlcore.sampling.Transitions` record
    (arrays ``s, r, discount, s_next`` and the episode number ``episode`` of each transition)."""
    ends = np.flatnonzero(np.diff(transitions.episode)) + 1
    steps = [Transition(int(s), float(r), float(g), int(s2)) for s, r, g, s2 in
             zip(transitions.s, transitions.r, transitions.discount, transitions.s_next)]
    return [steps[a:b] for a, b in zip(np.r_[0, ends], np.r_[ends, len(steps)])]


def run_episodes(config: TraceConfig, episodes: Iterable[Iterable[Transition]], features: np.ndarray) -> TraceState:
    """Alg. 2 (for ``config.algo == "et"``; the same loop runs TD(lambda))::

        1: initialise w, Theta                      initial_state
        2: for M episodes do
        3:   initialise e = 0                       begin_episode
        5:   repeat for each step in the episode
        6-10:  delta, e, Theta, w                   step (et_step: lines 7-10)
        13: return w

    ``episodes`` yields each episode's transitions in order (:func:`split_episodes`);
    ``features`` is ``S x d``.
    """
    features = np.asarray(features, dtype=float)
    state = initial_state(config, *features.shape)
    for episode in episodes:
        state = begin_episode(state)
        for transition in episode:
            state = step(state, Transition(*transition), config, features)
    return state
