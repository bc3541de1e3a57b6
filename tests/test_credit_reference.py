"""The fast paths of TraceLearner against the pure functions of rlcore.credit.reference, step for step.

Random small MDPs (a few successors per action, a random chance to end), several seeds, every kind
of batch (algorithm x trace x target x step-size reading), tabular and linear features; each run of
a batch follows its own stream (so streams of unequal length are padded), and each learner is
stepped both batched and as a batch of one.
"""

from dataclasses import replace

import numpy as np
import pytest

from rlcore.credit import (TraceLearner, constant, et, per_episode, per_visit, reference, run_prediction,
                           sample_streams, sparse_from_dense, td)
from rlcore.credit.engine import seed_generators
from rlcore.credit.learners import COLUMN_MIN_DIM, PATHS
from rlcore.errors import InputError
from rlcore.mdp import FiniteMDP
from rlcore.sampling import episodes

from test_credit_step_size import _two_episodes

FAST_PATHS = [p for p in PATHS if p != "reference"]


def random_mdp(rng: np.random.Generator, n_states: int, n_actions: int = 2, successors: int = 3,
               p_end: float = 0.12, gamma: float = 0.9) -> FiniteMDP:
    """``n_states`` states and an absorbing end; each action leads to a few random successors
    (sparse, so a state is reached along several paths) or ends the episode w.p. ``p_end``;
    rewards are Gaussian per (s, a, s')."""
    S = n_states + 1
    P, R = [], []
    for _ in range(n_actions):
        p = np.zeros((S, S))
        for s in range(n_states):
            nxt = rng.choice(n_states, size=successors, replace=False)
            p[s, nxt] = (1.0 - p_end) * rng.dirichlet(np.ones(successors))
            p[s, n_states] = p_end
        p[n_states, n_states] = 1.0
        P.append(p)
        R.append(np.where(p > 0, rng.normal(size=(S, S)), 0.0))
    terminal = np.zeros(S, bool)
    terminal[n_states] = True
    start = np.zeros(S)
    start[rng.choice(n_states, size=3, replace=False)] = 1.0 / 3
    return FiniteMDP(P=tuple(P), R_sas=tuple(R), terminal=terminal, gamma=gamma, name="random", start=start)


def random_features(rng: np.random.Generator, n_states: int, dim: int) -> np.ndarray:
    """Sparse non-negative features with a bias; the end state (last) has ``x = 0``."""
    X = rng.choice([0.0, 0.0, 0.5, 1.0], size=(n_states, dim))
    X[:, 0] = 1.0
    X[-1] = 0.0
    return X


def batch(make, trace, step_size, target="instantaneous", mixed=True):
    """Three configurations of one kind: lambda, eta and the three schedules vary across the runs
    (ET with ``mixed=False`` keeps eta = 0, where the tabular fast path works on the episode support)."""
    kw = dict(trace=trace, step_size=step_size)
    if make is td:
        return [td(0.9, per_visit(0.8), **kw), td(0.0, per_episode(), **kw), td(0.6, constant(0.2), **kw)]
    kw["target"] = target
    etas = (0.0, 0.5, 1.0) if mixed else (0.0, 0.0, 0.0)
    return [et(0.9, per_visit(0.8), eta=etas[0], **kw), et(0.7, per_episode(), eta=etas[1], beta=per_visit(1.0), **kw),
            et(0.5, constant(0.1), eta=etas[2], beta=constant(0.3), **kw)]


KINDS = ([("td", trace, ss, "instantaneous", True) for trace in ("accumulating", "replacing")
          for ss in ("per-step", "per-weight")]
         + [("et", trace, ss, target, mixed) for trace in ("accumulating", "replacing")
            for ss in ("per-step", "per-weight") for target in ("instantaneous", "mixture") for mixed in (False, True)])


def _configs(kind, scale=1.0):
    algo, trace, step_size, target, mixed = kind
    configs = batch(td if algo == "td" else et, trace, step_size, target, mixed)
    if scale == 1.0:
        return configs
    # Linear features: smaller steps (and beta), so that no run diverges.
    return [replace(c, alpha=replace(c.alpha, scale=c.alpha.scale * scale),
                    beta=replace(c.beta_schedule, scale=c.beta_schedule.scale * scale)) for c in configs]


def _assert_same(fast, ref, runs, active):
    """Weights, values, Theta, the last trace, e_t and delta_t of ``fast`` equal ``ref``'s runs ``runs``."""
    tol = dict(rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(fast.w, ref.w[runs], **tol)
    np.testing.assert_allclose(fast.values(), ref.values()[runs], **tol)
    if fast.expected:
        np.testing.assert_allclose(fast.theta, ref.theta[:, runs], **tol)
    # A finished run's traces move on over the padding in the fast paths (its step sizes are 0).
    live = active[runs]
    np.testing.assert_allclose(fast.trace()[live], ref.trace()[runs][live], **tol)
    np.testing.assert_allclose(fast.e[live], ref.e[runs][live], **tol)
    np.testing.assert_allclose(fast.delta[live], ref.delta[runs][live], **tol)


def lockstep(mdp, configs, seed, n_episodes, features=None, max_steps=60):
    """Step the reference learner, each fast path batched and each run alone on the fast path,
    run ``b`` on stream ``b``, comparing after every transition; returns the reference learner and
    the batched fast-path learners by path."""
    B, S = len(configs), mdp.n_states
    streams = sample_streams(mdp, n_episodes, seed_generators(range(seed, seed + B)), max_steps=max_steps)
    assert not streams.active.all()                   # unequal lengths: the padding is exercised
    sparse = None if features is None else sparse_from_dense(features)
    ref = TraceLearner(configs, S, sparse, path="reference")
    fast = {p: TraceLearner(configs, S, sparse, path=p) for p in FAST_PATHS}
    alone = [TraceLearner([c], S, sparse) for c in configs]
    rows = np.arange(B)
    for t in range(streams.n_steps):
        transition = [getattr(streams, k)[rows, t] for k in ("s", "r", "discount", "s_next")]
        first, active = streams.first[:, t], streams.active[:, t]
        for lrn in [ref, *fast.values()]:
            if first.any():
                lrn.begin_episode(first)
            lrn.step(*transition, active=active)
        for b, lrn in enumerate(alone):
            if active[b]:
                if first[b]:
                    lrn.begin_episode()
                lrn.step(*(a[b:b + 1] for a in transition))
        for lrn in fast.values():
            _assert_same(lrn, ref, rows, active)
        for b, lrn in enumerate(alone):
            _assert_same(lrn, ref, [b], np.ones(B, bool))
    assert np.isfinite(ref.w).all() and np.abs(ref.w).max() < 1e3
    return ref, fast


@pytest.mark.parametrize("kind", KINDS, ids=lambda k: "-".join(str(v) for v in k))
def test_fast_paths_equal_the_reference_on_random_tabular_mdps(kind):
    """120 states: the episode support (S / 8 = 15 states) and, for ET, its column restriction
    run, and episodes longer than the support fall back to the dense update mid-episode."""
    for seed in (0, 10):
        mdp = random_mdp(np.random.default_rng(seed), 120)
        ref, fast = lockstep(mdp, _configs(kind), seed, n_episodes=12)
        assert np.abs(ref.values()).max() > 0.1
    pure = kind[0] == "td" or (kind[3] == "instantaneous" and not kind[4])
    assert (fast["fast"]._support_cap >= 2) == pure and fast["dense"]._support_cap == 0
    if kind[0] == "et":
        assert (fast["fast"]._columns_seen is not None) == pure and mdp.n_states >= COLUMN_MIN_DIM
        assert fast["support"]._columns_seen is None


@pytest.mark.parametrize("kind", KINDS, ids=lambda k: "-".join(str(v) for v in k))
def test_fast_paths_equal_the_reference_with_random_linear_features(kind):
    for seed in (1, 2, 3):
        rng = np.random.default_rng(seed)
        mdp = random_mdp(rng, 15)
        X = random_features(rng, mdp.n_states, 6)
        ref, _ = lockstep(mdp, _configs(kind, scale=0.2), seed, n_episodes=15, features=X)
        assert np.abs(ref.values()).max() > 0.05


@pytest.mark.parametrize("dtype, tol", [(np.float64, 1e-10), (np.float32, 2e-4)])
def test_run_prediction_paths_equal_the_reference_path(dtype, tol):
    """Through the engine: precomputed step sizes (fast paths) against the reference's own visit
    counts, seeds of unequal length, every kind in one call, the RMSE curves too."""
    mdp = random_mdp(np.random.default_rng(5), 110)
    configs = [c for kind in KINDS for c in _configs(kind)]
    ref = run_prediction(mdp, configs, [0, 1, 2], 10, max_steps=80, record_curves=True, path="reference")
    assert np.abs(ref.values).max() > 0.1 and not ref.diverged.any()
    for path in FAST_PATHS:
        res = run_prediction(mdp, configs, [0, 1, 2], 10, max_steps=80, record_curves=True, dtype=dtype, path=path)
        np.testing.assert_allclose(res.values, ref.values, rtol=tol, atol=tol)
        np.testing.assert_allclose(res.curves, ref.curves, rtol=tol, atol=tol)


def test_algorithm_2_loop_is_the_reference_learner_on_the_same_episodes():
    mdp = random_mdp(np.random.default_rng(8), 20)
    trans = episodes(mdp, 30, 50, np.random.default_rng(8))
    X = random_features(np.random.default_rng(9), mdp.n_states, 5)
    config = et(0.8, constant(0.05), eta=0.3, beta=constant(0.1))
    state = reference.run_episodes(config, reference.split_episodes(trans), X)
    lrn = TraceLearner([config], mdp.n_states, sparse_from_dense(X))      # the fast path
    for i in range(len(trans)):
        if i == 0 or trans.episode[i] != trans.episode[i - 1]:
            lrn.begin_episode()
        lrn.step(*(np.array([getattr(trans, k)[i]]) for k in ("s", "r", "discount", "s_next")))
    np.testing.assert_allclose(lrn.w[0], state.w, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(lrn.theta[:, 0, :].T, state.theta, rtol=1e-10, atol=1e-12)
    assert state.episode == trans.episode.max() + 1 and np.abs(state.w).max() > 0.05


def test_reference_tabular_expected_trace_is_the_empirical_mean_of_the_traces_proposition_2():
    """beta = n_t(s)^-1: z(s) is the mean of the instantaneous traces e_t seen in s (Prop. 2),
    computed here by hand from the reference's own e_t."""
    mdp = random_mdp(np.random.default_rng(4), 10)
    trans_eps = reference.split_episodes(episodes(mdp, 40, 30, np.random.default_rng(4)))
    X = np.eye(mdp.n_states)
    config = et(0.8, constant(0.1), beta=per_visit(1.0))
    state = reference.initial_state(config, *X.shape)
    sums, counts = np.zeros((mdp.n_states, mdp.n_states)), np.zeros(mdp.n_states)
    for episode in trans_eps:
        state = reference.begin_episode(state)
        for tr in episode:
            state = reference.step(state, tr, config, X)
            sums[tr.s] += state.e
            counts[tr.s] += 1
    seen = counts > 0
    np.testing.assert_allclose(state.theta[:, seen].T, sums[seen] / counts[seen, None], rtol=1e-12, atol=1e-12)
    assert seen.sum() > 5


def test_reference_path_gives_the_hand_computed_weights():
    """The per-weight and per-step TD(0.5) weights worked by hand in test_credit_step_size."""
    per_weight = _two_episodes(TraceLearner([td(0.5, per_visit(1.0), step_size="per-weight")], 3, path="reference"))
    np.testing.assert_allclose(per_weight, [0.75, 1.5, 0.0], rtol=0, atol=1e-12)
    per_step = _two_episodes(TraceLearner([td(0.5, per_visit(1.0))], 3, path="reference"))
    np.testing.assert_allclose(per_step, [13 / 12, 1.5, 0.0], rtol=0, atol=1e-12)


def test_reference_mixture_trace_with_eta_one_is_td_lambda():
    """eq. 6.3 with eta = 1: y_t = e_t, whatever Theta learned (the reference's own ET and TD)."""
    mdp = random_mdp(np.random.default_rng(6), 12)
    eps = reference.split_episodes(episodes(mdp, 30, 40, np.random.default_rng(6)))
    X = np.eye(mdp.n_states)
    a = reference.run_episodes(td(0.9, per_visit(0.7)), eps, X)
    b = reference.run_episodes(et(0.9, per_visit(0.7), eta=1.0), eps, X)
    c = reference.run_episodes(et(0.9, per_visit(0.7), eta=0.0), eps, X)
    np.testing.assert_allclose(b.w, a.w, rtol=1e-12, atol=1e-12)
    assert np.abs(c.w - a.w).max() > 1e-3


def test_bad_path_is_an_input_error_and_the_reference_takes_no_step_sizes():
    mdp = random_mdp(np.random.default_rng(0), 5)
    with pytest.raises(InputError, match="update path"):
        run_prediction(mdp, [td(0.5, constant(0.1))], [0], 2, path="slow")
    with pytest.raises(InputError, match="update path"):
        TraceLearner([td(0.5, constant(0.1))], 6, path="quick")
    lrn = TraceLearner([td(0.5, constant(0.1))], 6, path="reference")
    with pytest.raises(ValueError, match="own step sizes"):
        lrn.step(np.array([0]), np.array([1.0]), np.array([0.9]), np.array([1]), alpha=np.array([0.1]))
