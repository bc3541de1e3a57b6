"""Vectorised prediction sweeps: many learners x seeds through one :class:`TraceLearner`.

``run_prediction(mdp, configs, seeds, n_episodes)`` runs every configuration on the
episodes of every seed (``len(configs) * len(seeds)`` runs, config-major).  Runs of
the same kind (algorithm, trace, target, step-size reading) advance together in one batched learner,
one transition per step for all of them, so the cost of a sweep is the number of
steps of its longest seed times a few numpy operations on ``B x d`` arrays - the
update equations are those of :mod:`rlcore.credit.learners`, not a second copy.

The error is the thesis's (§6.4.2): the root mean squared error over every
non-terminal state against the exact values ``V_pi`` of the sampling policy,

    RMSE = sqrt( mean_{s non-terminal} (V_w(s) - V_pi(s))^2 ).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from ..solvers import policy_evaluation
from .features import SparseFeatures
from .learners import DIVERGENCE_LIMIT, TraceConfig, TraceLearner, batch_kind, check_path
from .trajectories import EpisodeStreams, sample_streams

#: Largest expected-trace array of one batch, in bytes; larger sweeps run in chunks.
THETA_BUDGET = 256 * 2**20


@dataclass(frozen=True, eq=False)
class PredictionResult:
    """Per run (``len(configs) * len(seeds)``, config-major): final values, RMSE, divergence."""

    configs: list
    seeds: list
    values: np.ndarray        # R x S
    rmse: np.ndarray          # R
    diverged: np.ndarray      # R
    curves: np.ndarray | None  # R x K: RMSE after each episode, when recorded
    true_values: np.ndarray
    history: np.ndarray | None = None  # R x K x S: values after each episode, when recorded

    def by_config(self, array: np.ndarray) -> np.ndarray:
        """Reshape a per-run array to ``(n_configs, n_seeds, ...)``."""
        return array.reshape(len(self.configs), len(self.seeds), *array.shape[1:])


def rmse(values: np.ndarray, true_values: np.ndarray, terminal: np.ndarray) -> np.ndarray:
    """RMSE over the non-terminal states, for each row of ``values``."""
    err = values[..., ~terminal] - true_values[~terminal]
    with np.errstate(over="ignore", invalid="ignore"):
        return np.sqrt(np.mean(err * err, axis=-1))


def seed_generators(seeds) -> list[np.random.Generator]:
    return [np.random.default_rng(int(s)) for s in seeds]


def visit_counts(states: np.ndarray) -> np.ndarray:
    """``n_t(S_t) = sum_{i<=t} I(S_i = S_t)`` along each row of ``states`` (the visit counted)."""
    counts = np.empty(states.shape)
    for row, s in enumerate(states):
        order = np.argsort(s, kind="stable")
        ranked = s[order]
        group_start = np.r_[0, np.flatnonzero(np.diff(ranked)) + 1]
        starts = np.repeat(group_start, np.diff(np.r_[group_start, ranked.size]))
        counts[row, order] = np.arange(ranked.size) - starts + 1
    return counts


class StreamStepSizes:
    """A learner's ``alpha_t`` and ``beta_t`` for every step of its runs' streams.

    The same schedules as :meth:`TraceLearner.step_sizes`, evaluated for all steps at
    once: visit counts and episode numbers depend only on the stream, so each distinct
    schedule is tabulated once per stream (``N x U x n_streams``) and each step
    gathers the ``B`` values of its runs.
    """

    def __init__(self, learner: TraceLearner, streams: EpisodeStreams, stream_of_run: np.ndarray):
        visits = visit_counts(streams.s).T                          # N x n_streams
        episode = streams.episode.T + 1.0
        self.stream_of_run = stream_of_run
        dtype = learner.w.dtype

        def tabulate(arrays):
            keys = np.stack([arrays.code, arrays.scale, arrays.exponent], axis=1)
            unique, which = np.unique(keys, axis=0, return_inverse=True)
            table = np.empty((visits.shape[0], unique.shape[0], visits.shape[1]), dtype)
            for u, (code, scale, exponent) in enumerate(unique):
                count = visits if code == 2 else episode if code == 1 else np.ones_like(visits)
                table[:, u] = scale * count ** -exponent
            return table, which.ravel()

        self.alpha = tabulate(learner.alpha)
        self.beta = tabulate(learner.beta) if learner.expected else None

    def block(self, t0: int, t1: int) -> tuple[np.ndarray, np.ndarray | None]:
        """``alpha`` and ``beta`` of steps ``t0 .. t1 - 1`` for every run, ``(t1 - t0) x B`` each."""
        def gather(table):
            if table is None:
                return None
            values, which = table
            return values[t0:t1][:, which, self.stream_of_run]
        return gather(self.alpha), gather(self.beta)


#: Steps gathered per block in :func:`run_on_streams` (one fancy index per block, not per step).
BLOCK = 256


def run_on_streams(learner: TraceLearner, streams: EpisodeStreams, stream_of_run: np.ndarray,
                   on_episode_end=None) -> None:
    """Feed run ``b`` the stream ``stream_of_run[b]``, step by step.

    ``on_episode_end(learner, runs, episode)`` is called after the last transition
    of an episode with the mask of the runs that finished one.  A learner on the reference
    path counts its own visits and reads the streams in float64.
    """
    if learner.single:                 # one run: a plain loop over its stream's transitions
        b = int(stream_of_run[0])
        live = streams.active[b]
        steps = np.flatnonzero(live)                  # the stream's own steps (the padding skipped)
        hook = None if on_episode_end is None else (
            lambda t: on_episode_end(learner, np.ones(1, bool), streams.episode[[b], steps[t]]))
        alpha, beta = StreamStepSizes(learner, streams, stream_of_run).block(0, streams.n_steps)
        with np.errstate(over="ignore", invalid="ignore"):
            learner.run_stream(*(a[b][live] for a in (streams.s, streams.r, streams.discount, streams.s_next,
                                                       streams.first, streams.last)),
                               alpha[live, 0], None if beta is None else beta[live, 0], on_last=hook)
        return
    reference = learner.path == "reference"
    step_sizes = None if reference else StreamStepSizes(learner, streams, stream_of_run)
    padded = not streams.active.all()
    # Rewards and discounts in the learner's float type: a float32 learner then computes
    # delta_t and alpha_t delta_t in float32 too (mixed float32 x float64 products cost
    # several times the float32 ones on the B x d arrays).
    dtype = np.float64 if reference else learner.w.dtype
    reward, discount = streams.r.astype(dtype, copy=False), streams.discount.astype(dtype, copy=False)
    with np.errstate(over="ignore", invalid="ignore"):
        for t0 in range(0, streams.n_steps, BLOCK):
            t1 = min(streams.n_steps, t0 + BLOCK)
            # Time-major blocks of the runs' streams: each step then reads one row.
            s, r, disc, s_next, first, last, active = (
                np.ascontiguousarray(a[stream_of_run, t0:t1].T)
                for a in (streams.s, reward, discount, streams.s_next, streams.first, streams.last,
                          streams.active))
            every_start, some_start = first.all(axis=1), first.any(axis=1)
            alpha, beta = (None, None) if reference else step_sizes.block(t0, t1)
            for i in range(t1 - t0):
                if every_start[i]:
                    learner.begin_episode()
                elif some_start[i]:
                    learner.begin_episode(first[i])
                learner.step(s[i], r[i], disc[i], s_next[i], active[i] if padded else None,
                             None if alpha is None else alpha[i], None if beta is None else beta[i])
                if on_episode_end is not None and last[i].any():
                    on_episode_end(learner, last[i], streams.episode[stream_of_run, t0 + i])


def _chunks(n_runs: int, dim: int, expected: bool, itemsize: int) -> list[slice]:
    per_run = dim * dim * itemsize if expected else 1
    size = max(1, min(n_runs, THETA_BUDGET // per_run))
    return [slice(i, min(n_runs, i + size)) for i in range(0, n_runs, size)]


def _run_batches(run_configs: list[TraceConfig], stream_of_run: np.ndarray, streams: EpisodeStreams,
                 n_states: int, features: SparseFeatures | None, dtype, recorder=None,
                 path: str = "fast") -> np.ndarray:
    """Final values (``R x S``) of runs ``r`` (config ``run_configs[r]`` on stream
    ``stream_of_run[r]``), grouped into batched learners of one kind and chunked to
    :data:`THETA_BUDGET`.  ``recorder(runs)`` gives the ``on_episode_end`` hook of a chunk;
    ``path`` is the learners' update path (:data:`rlcore.credit.learners.PATHS`)."""
    dim = n_states if features is None else features.dim
    itemsize = np.dtype(dtype).itemsize
    if any(c.algo == "et" for c in run_configs) and dim * dim * itemsize > THETA_BUDGET:
        raise InputError(f"ET keeps a {dim} x {dim} expected-trace matrix per run, too large here: "
                         "use a smaller environment or linear features.")
    groups: dict[tuple, list[int]] = {}
    for r, c in enumerate(run_configs):
        groups.setdefault(batch_kind(c), []).append(r)
    values = np.zeros((len(run_configs), n_states))
    for (algo, *_), members in groups.items():
        # Runs sharing a stream side by side: they visit the same states, so their
        # expected-trace rows are neighbours in memory.
        runs = np.array(members)[np.argsort(stream_of_run[members], kind="stable")]
        for part in _chunks(runs.size, dim, algo == "et", itemsize):
            chunk = runs[part]
            learner = TraceLearner([run_configs[r] for r in chunk], n_states, features, dtype, path)
            run_on_streams(learner, streams, stream_of_run[chunk], None if recorder is None else recorder(chunk))
            values[chunk] = learner.values()
    return values


def _diverged(values: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        return ~np.isfinite(values).all(axis=1) | (np.abs(values) > DIVERGENCE_LIMIT).any(axis=1)


def _check(configs, seeds, path):
    check_path(path)
    if not seeds:
        raise InputError("Give at least one seed.")
    if not configs:
        raise InputError("Give at least one learner configuration.")


def run_prediction(mdp: FiniteMDP, configs: list[TraceConfig], seeds, n_episodes: int,
                   features: SparseFeatures | None = None, policy: np.ndarray | None = None,
                   record_curves: bool = False, max_steps: int = 1000,
                   streams: EpisodeStreams | None = None, record_values: bool = False,
                   dtype=np.float64, path: str = "fast") -> PredictionResult:
    """Every config on the episodes of every seed; see the module docstring.

    ``record_curves`` keeps the RMSE after every episode, ``record_values`` the values
    (``R x K x S``, small problems); ``dtype`` is the learners' float type; ``path`` how
    they compute their updates (:data:`rlcore.credit.learners.PATHS`: ``"reference"`` runs
    the pure functions of :mod:`rlcore.credit.reference`).
    """
    seeds = list(seeds)
    _check(configs, seeds, path)
    pi = mdp.uniform_policy() if policy is None else np.asarray(policy, dtype=float)
    true_values = policy_evaluation(mdp, pi)
    if streams is None:
        streams = sample_streams(mdp, n_episodes, seed_generators(seeds), pi, max_steps)
    n_seeds, S = len(seeds), mdp.n_states
    R = len(configs) * n_seeds
    curves = np.full((R, n_episodes), np.nan) if record_curves else None
    history = np.zeros((R, n_episodes, S), np.float32) if record_values else None

    def recorder(chunk):
        def record(lrn, ends, episode):
            rows = np.flatnonzero(ends)
            v = lrn.values()[rows]
            if record_curves:
                curves[chunk[rows], episode[rows]] = rmse(v, true_values, mdp.terminal)
            if record_values:
                history[chunk[rows], episode[rows]] = v
        return record

    run_configs = [c for c in configs for _ in seeds]
    values = _run_batches(run_configs, np.tile(np.arange(n_seeds), len(configs)), streams, S, features, dtype,
                          recorder if record_curves or record_values else None, path)
    return PredictionResult(list(configs), seeds, values, rmse(values, true_values, mdp.terminal),
                            _diverged(values), curves, true_values, history)
