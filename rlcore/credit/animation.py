"""Frames for the credit-assignment page: TD(0) | TD(lambda) | ET(lambda, eta) (Fig 6.1-6.2).

The three learners see the same episodes (one seed, the environment's random
policy), so their value maps differ only by how credit is assigned.  Only the
frames shown are kept, in float32: the learners run over the episodes once and
the values are copied out at the chosen transitions (:func:`frame_plan`):

* ``view="episodes"``: the values at the end of each episode (every ``stride``-th
  episode when there are more than fit), learning to the last episode; the run
  also keeps the final values and ET's final expected traces (the summary);
* ``view="steps"``: every ``stride``-th transition of a window of episodes, plus
  every transition with a reward and every episode's last one, learning only up
  to the window's end.

Work is bounded before it is done (:func:`check_budget`): the learning time is
estimated from the number of transitions (sampled first, cheaply) and the number
of states, the memory from the arrays to be allocated; over budget the run is
refused with an :class:`~rlcore.InputError` that says what fits.  The frame count
and stride are chosen so that the frames stay within :data:`MAX_FRAMES` and
:data:`MAX_FRAME_VALUES`.

:func:`exact_expected_trace` gives the closed-form ``z(s)`` of eq. 6.6 for one
state by sparse solves (the dense :func:`rlcore.credit.expected_traces` is ``O(S^3)``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import _lazy as lazy
from ..errors import InputError
from ..mdp import FiniteMDP
from .engine import run_on_streams, seed_generators
from .learners import TraceLearner, et, td
from .schedules import Schedule, per_episode
from .trajectories import EpisodeStreams, sample_streams

sp = lazy.module("scipy.sparse")
spla = lazy.module("scipy.sparse.linalg")

#: Budgets of one run (one interaction of the credit page); see :func:`check_budget`.
LEARN_SECONDS = 4.0
#: Measured cost of one transition for the three learners, ``a + b * S`` seconds
#: (bench/bench_credit.py on the 2-core machine, lightly loaded: ~55 us on 100 states, ~150-240 us on
#: 4,514; the budget leaves a factor 2 for a busy machine).
STEP_COST = (60e-6, 40e-9)
#: Largest memory one run may allocate (learners, episodes, frames).
MEMORY_BYTES = 1024 * 2**20
#: ET's final expected traces are kept for the page (float32, on the visited states) up to this size.
KEEP_TRACES_BYTES = 32 * 2**20
#: Frames of one animation, and float32 values in them (``frames x 3 x cells``, sent to the browser).
MAX_FRAMES = 600
MAX_FRAME_VALUES = 1_500_000
#: States of the trajectory drawn in a frame (the most recent ones).
TAIL = 40
#: Up to this many states the three learners run as one batch (TD as ET with eta = 1, dense);
#: above, TD(0)/TD(lambda) and ET run as two batches on the episode-support path.
ONE_BATCH_STATES = 256
#: Above this many states the learners run in float32 (halves the ``S x S`` expected traces).
FLOAT64_STATES = 6000

VIEWS = ("episodes", "steps")


@dataclass(frozen=True, eq=False)
class Frames:
    """Values of the three learners at chosen transitions of one seed's episodes.

    ``values[f, l, s]`` is ``V(s)`` of learner ``l`` after transition ``t[f]``; ``episode``,
    ``step`` (within the episode) and ``reward`` describe that transition; ``marked[f]`` is
    True when a reward arrived since the previous frame; ``paths[f]`` the last
    :data:`TAIL` states of the trajectory (-1 padded; steps view only).  The summary
    (``final_values``, ``expected_traces`` row ``s`` = ET's ``z(s)``) is there when the run
    learned all its episodes and it fits in :data:`KEEP_TRACES_BYTES`: ``z`` is zero outside the
    visited states (``Theta`` starts at 0 and only visited rows and trace entries change), so
    only the block of ``trace_states`` is kept.
    """

    labels: list
    view: str
    stride: int
    values: np.ndarray
    t: np.ndarray
    episode: np.ndarray
    step: np.ndarray
    reward: np.ndarray
    marked: np.ndarray
    paths: np.ndarray | None
    n_episodes: int
    n_transitions: int
    reward_episodes: np.ndarray
    true_values: np.ndarray
    final_values: np.ndarray | None = None
    expected_traces: np.ndarray | None = None
    trace_states: np.ndarray | None = None

    @property
    def n_rewards(self) -> int:
        return int(self.reward_episodes.size)

    @property
    def nbytes(self) -> int:
        arrays = [self.values, self.t, self.episode, self.step, self.reward, self.marked, self.paths,
                  self.reward_episodes, self.true_values, self.final_values, self.expected_traces,
                  self.trace_states]
        return int(sum(a.nbytes for a in arrays if a is not None))

    def trajectory(self, frame: int) -> np.ndarray:
        """The recent states of frame ``frame``'s episode, up to its next state (steps view)."""
        if self.paths is None:
            raise ValueError("trajectories are kept in the steps view only")
        path = self.paths[frame]
        return path[path >= 0]

    def expected_trace(self, state: int) -> np.ndarray:
        """ET's learned ``z(state)`` after the last episode."""
        if self.expected_traces is None:
            raise ValueError("the expected traces were not kept for this run")
        z = np.zeros(self.true_values.size, dtype=np.float32)
        row = int(np.searchsorted(self.trace_states, state))
        if row < self.trace_states.size and self.trace_states[row] == state:
            z[self.trace_states] = self.expected_traces[row]
        return z


def sample_episodes(mdp: FiniteMDP, n_episodes: int, seed: int, policy: np.ndarray | None = None,
                    max_steps: int = 1000) -> EpisodeStreams:
    """The episodes all three learners see: ``n_episodes`` of ``policy`` from ``default_rng(seed)``."""
    pi = mdp.uniform_policy() if policy is None else policy
    return sample_streams(mdp, n_episodes, seed_generators([seed]), pi, max_steps)


def learning_seconds(n_states: int, n_transitions: int) -> float:
    """Estimated seconds for the three learners to learn ``n_transitions`` (:data:`STEP_COST`)."""
    a, b = STEP_COST
    return n_transitions * (a + b * n_states)


def learner_bytes(n_states: int, n_transitions: int) -> int:
    """Memory of one run's learners and episodes: the expected traces (``S x S`` per ET run) and
    about 200 bytes per transition (the episodes and their step-size tables)."""
    itemsize = 8 if n_states <= FLOAT64_STATES else 4
    et_runs = 3 if n_states <= ONE_BATCH_STATES else 1
    return et_runs * n_states * n_states * itemsize + 200 * n_transitions


def check_budget(n_states: int, streams: EpisodeStreams, up_to: int | None = None) -> None:
    """Refuse (InputError) a run whose learning would exceed :data:`LEARN_SECONDS` or
    :data:`MEMORY_BYTES`, saying how many episodes would fit."""
    n = int(streams.active[0].sum()) if up_to is None else up_to
    seconds, memory = learning_seconds(n_states, n), learner_bytes(n_states, n)
    if seconds <= LEARN_SECONDS and memory <= MEMORY_BYTES:
        return
    ends = np.flatnonzero(streams.last[0] & streams.active[0]) + 1        # transitions after each episode
    fits = (learning_seconds(n_states, ends) <= LEARN_SECONDS) & (learner_bytes(n_states, ends) <= MEMORY_BYTES)
    k = int(fits.sum())
    what = (f"about {seconds:.0f} s of learning (the budget is {LEARN_SECONDS:g} s)" if seconds > LEARN_SECONDS
            else f"about {memory / 2**20:,.0f} MB (the budget is {MEMORY_BYTES / 2**20:,.0f} MB)")
    advice = (f"the first {k} episodes fit: use at most {k} episodes" if k else
              "not even one episode fits: use a smaller environment")
    raise InputError(f"These episodes have {n:,} transitions on {n_states:,} states: {what}. Here {advice}"
                     f"{' (or a window ending earlier)' if up_to is not None and k else ''}.")


def frame_plan(streams: EpisodeStreams, view: str = "episodes", window: tuple[int, int] | None = None,
               stride: int | None = None, max_frames: int = MAX_FRAMES) -> tuple[np.ndarray, int]:
    """The transitions to show and the stride used: ``(t, stride)``.

    ``view="episodes"``: the last transition of every ``stride``-th episode (and always the
    last episode's); ``view="steps"``: every ``stride``-th transition of the episodes
    ``window = (lo, hi)`` (0-based, inclusive), plus those with a reward and each episode's
    last.  ``stride=None`` (or one giving more than ``max_frames`` frames) takes the smallest
    stride that fits; at most ``max_frames`` frames are returned.
    """
    if view not in VIEWS:
        raise InputError(f"The view must be one of {', '.join(VIEWS)}; got {view!r}.")
    active = streams.active[0]
    last = np.flatnonzero(streams.last[0] & active)
    if view == "episodes":
        candidates, always = last, np.zeros(last.size, bool)
    else:
        lo, hi = (0, 0) if window is None else (int(window[0]), int(window[1]))
        n_episodes = last.size
        if not 0 <= lo <= hi < n_episodes:
            raise InputError(f"The window of episodes must lie within 1..{n_episodes}; got {lo + 1}..{hi + 1}.")
        ep = streams.episode[0]
        candidates = np.flatnonzero(active & (ep >= lo) & (ep <= hi))
        always = (streams.r[0, candidates] != 0) | streams.last[0, candidates]
    always[-1] = True
    n_always = int(always.sum())
    if n_always > max_frames:           # too many rewards / episode ends: thin them too
        keep = np.flatnonzero(always)
        pick = keep[np.unique(np.linspace(0, keep.size - 1, max_frames).round().astype(int))]
        return candidates[pick], int(np.ceil(candidates.size / max_frames))
    stride = max(1, int(stride or 1))
    every = np.arange(candidates.size)

    def n_chosen(k: int) -> int:
        return int((always | (every % k == k - 1)).sum())

    if n_chosen(stride) > max_frames:
        # Smallest fitting stride by bisection between a count that cannot fit and one that must.
        low = max(stride, -(-candidates.size // max_frames))
        high = max(low, -(-candidates.size // max(1, max_frames - n_always)))
        while n_chosen(high) > max_frames:
            high += 1
        while low < high:
            mid = (low + high) // 2
            low, high = (low, mid) if n_chosen(mid) <= max_frames else (mid + 1, high)
        stride = high
    return candidates[always | (every % stride == stride - 1)], stride


def frame_cap(n_cells: int, n_learners: int = 3) -> int:
    """Frames of one animation: :data:`MAX_FRAMES`, fewer on large grids (:data:`MAX_FRAME_VALUES`)."""
    return max(1, min(MAX_FRAMES, MAX_FRAME_VALUES // max(1, n_learners * n_cells)))


def _learners(mdp: FiniteMDP, lam: float, eta: float, alpha: Schedule, beta: Schedule | None):
    """Batches of (learner, panels) for TD(0), TD(lambda), ET(lambda, eta), and ET's (learner, run).

    Small problems: one ET batch where TD(0) and TD(lambda) are ET(0, 1) and ET(lambda, 1)
    (eta = 1 makes ``y_t = e_t``, eq. 6.3: the same floating-point updates as TD), one
    step call per transition; large ones: a TD batch and an ET learner on the episode
    support, float32 above :data:`FLOAT64_STATES`.
    """
    S = mdp.n_states
    dtype = np.float64 if S <= FLOAT64_STATES else np.float32
    expected = et(lam, alpha, eta, beta=beta)
    labels = ["TD(0)", td(lam, alpha).label, expected.label]
    if S <= ONE_BATCH_STATES:
        learner = TraceLearner([et(0.0, alpha, 1.0, beta=beta), et(lam, alpha, 1.0, beta=beta), expected], S,
                               dtype=dtype)
        return labels, [(learner, [0, 1, 2])], (learner, 2)
    tds = TraceLearner([td(0.0, alpha), td(lam, alpha)], S, dtype=dtype)
    ets = TraceLearner([expected], S, dtype=dtype)
    return labels, [(tds, [0, 1]), (ets, [2])], (ets, 0)


def default_window(first_rewarded: int | None, n_episodes: int) -> tuple[int, int]:
    """Episodes (1-based, inclusive) around the first reward, where learning starts (Fig 6.1):
    the one before it, its own and the one after (episode 1 onwards when nothing was rewarded)."""
    first = 1 if first_rewarded is None else first_rewarded + 1
    return max(1, first - 1), min(n_episodes, first + 1)


def animation_frames(mdp: FiniteMDP, n_episodes: int = 100, seed: int = 0, lam: float = 0.9,
                     eta: float = 0.0, alpha: Schedule | None = None, beta: Schedule | None = None,
                     policy: np.ndarray | None = None, max_steps: int = 1000, view: str = "episodes",
                     window: tuple[int, int] | None = None, stride: int | None = None,
                     max_frames: int | None = None, within_budget: bool = True) -> Frames:
    """Frames of TD(0), TD(lambda) and ET(lambda, eta) on ``n_episodes`` episodes of ``mdp``.

    Step sizes default to the thesis's ``alpha = beta = 1/sqrt(k)`` (§6.4.1).  ``view``,
    ``window`` and ``stride`` choose the frames (:func:`frame_plan`; ``max_frames``
    defaults to :func:`frame_cap` of the grid).  Raises InputError over budget
    (:func:`check_budget`, unless ``within_budget=False``: a study's offline run) or when
    the values diverge.
    """
    streams, pi, alpha = _episodes(mdp, n_episodes, seed, policy, max_steps, alpha)
    cap = _cap(mdp, max_frames)
    t, stride = frame_plan(streams, view, window, stride, cap)
    return _learn_frames(mdp, streams, pi, n_episodes, lam, eta, alpha, beta, [(view, t, stride)],
                         within_budget)[0]


def animation_views(mdp: FiniteMDP, n_episodes: int = 100, seed: int = 0, lam: float = 0.9,
                    eta: float = 0.0, alpha: Schedule | None = None, beta: Schedule | None = None,
                    policy: np.ndarray | None = None, max_steps: int = 1000,
                    stride: int | None = None, max_frames: int | None = None) -> tuple[Frames, Frames, tuple]:
    """``(episodes, steps, window)``: both views of :func:`animation_frames` from one learning pass.

    The steps view is that of :func:`default_window` (1-based ``window``, returned), what the
    credit page opens on; one pass over the episodes records the frames of both, which costs
    what the episodes view alone costs (the steps window ends before the last episode).
    """
    streams, pi, alpha = _episodes(mdp, n_episodes, seed, policy, max_steps, alpha)
    active = streams.active[0]
    rewarded = streams.episode[0][active & (streams.r[0] != 0)]
    window = default_window(int(rewarded[0]) if rewarded.size else None, n_episodes)
    cap = _cap(mdp, max_frames)
    plans = [("episodes", *frame_plan(streams, "episodes", None, None, cap)),
             ("steps", *frame_plan(streams, "steps", (window[0] - 1, window[1] - 1), stride, cap))]
    episodes, steps = _learn_frames(mdp, streams, pi, n_episodes, lam, eta, alpha, beta, plans, True)
    return episodes, steps, window


def _episodes(mdp, n_episodes, seed, policy, max_steps, alpha):
    if n_episodes < 1:
        raise InputError(f"The number of episodes must be at least 1, got {n_episodes}.")
    pi = mdp.uniform_policy() if policy is None else policy
    streams = sample_episodes(mdp, n_episodes, seed, pi, max_steps)
    return streams, pi, per_episode() if alpha is None else alpha


def _cap(mdp: FiniteMDP, max_frames: int | None) -> int:
    n_cells = int(np.prod(mdp.grid_shape)) if mdp.grid_shape is not None else mdp.n_states
    return frame_cap(n_cells) if max_frames is None else max_frames


def _learn_frames(mdp: FiniteMDP, streams: EpisodeStreams, pi: np.ndarray, n_episodes: int, lam: float,
                  eta: float, alpha: Schedule, beta: Schedule | None, plans: list, within_budget: bool) -> list:
    """One learning pass over ``streams`` recording the values at every plan's transitions;
    ``plans`` are ``(view, t, stride)`` of :func:`frame_plan`.  A :class:`Frames` per plan."""
    from ..solvers import policy_evaluation

    N = int(streams.active[0].sum())
    to_end = any(view == "episodes" for view, _, _ in plans)
    learn_until = N if to_end else max(int(t[-1]) for _, t, _ in plans) + 1
    if within_budget:
        check_budget(mdp.n_states, streams, None if to_end else learn_until)
    S = mdp.n_states
    recorded = np.unique(np.concatenate([t for _, t, _ in plans]))

    labels, batches, (et_learner, et_run) = _learners(mdp, lam, eta, alpha, beta)
    values = np.zeros((recorded.size, 3, S), dtype=np.float32)
    # run_on_streams calls its hook after each transition flagged `last`; the learners read
    # only `first`, so flagging the frames' transitions makes the hook fire exactly there.
    record = np.zeros((1, learn_until), bool)
    record[0, recorded] = True
    cut = {k: getattr(streams, k)[:, :learn_until] for k in ("s", "r", "s_next", "discount", "first", "active",
                                                             "episode")}
    flagged = replace(streams, last=record, **cut)
    for learner, panels in batches:
        count = iter(range(recorded.size))

        def copy_values(lrn, _runs, _episode, panels=panels, count=count):
            values[next(count), panels[0]:panels[-1] + 1] = lrn.values()

        run_on_streams(learner, flagged, np.zeros(learner.n_runs, dtype=int), copy_values)
    if any(learner.diverged().any() for learner, _ in batches):
        raise InputError("The values diverged (non-finite or beyond 1e6): use smaller or decaying step sizes.")

    reward = streams.r[0, :N]
    ep = streams.episode[0, :N]
    first_index = np.flatnonzero(streams.first[0, :N])
    start = first_index[np.searchsorted(first_index, np.arange(N), side="right") - 1]
    rewarded = np.cumsum(reward != 0)
    true_values = policy_evaluation(mdp, pi)
    final = traces = visited = None
    if to_end:
        final = np.concatenate([learner.values() for learner, _ in batches]).astype(np.float32)
        visited = np.unique(np.r_[streams.s[0, :N], streams.s_next[0, :N]])
        if visited.size ** 2 * 4 <= KEEP_TRACES_BYTES:
            theta = et_learner.expected_trace_matrix(et_run)                                # row s = z(s)
            traces = theta[np.ix_(visited, visited)].astype(np.float32)
        else:
            visited = None
    out = []
    for view, t, stride in plans:
        episodes_view = view == "episodes"
        marked = np.diff(np.r_[0, rewarded[t]]) > 0 if episodes_view else reward[t] != 0
        paths = None
        if not episodes_view:
            paths = np.full((t.size, TAIL), -1, dtype=np.int32)
            for f, tf in enumerate(t):
                lo = max(int(start[tf]), int(tf) - TAIL + 2)
                tail = np.append(streams.s[0, lo:tf + 1], streams.s_next[0, tf])
                paths[f, :tail.size] = tail
        summary = dict(final_values=final, expected_traces=traces, trace_states=visited) if episodes_view else {}
        out.append(Frames(
            labels=labels, view=view, stride=stride, values=values[np.searchsorted(recorded, t)], t=t,
            episode=ep[t], step=t - start[t], reward=reward[t], marked=marked, paths=paths,
            n_episodes=n_episodes, n_transitions=N, reward_episodes=ep[reward != 0], true_values=true_values,
            **summary))
    return out


def exact_expected_trace(mdp: FiniteMDP, lam: float, policy: np.ndarray | None = None):
    """``z(s)`` of eq. 6.6 for one state at a time, by sparse solves; returns ``state -> z(state)``.

    With ``M = P_pi diag(1 - terminal)``, the visits ``d`` solve ``(I - M)^T d = mu_0`` and
    column ``s`` of ``N = (I - gamma lambda M)^-1`` solves ``(I - gamma lambda M) n = e_s``;
    ``z(s)[j] = d(j) N[j, s] / d(s)`` (tabular features), as in :func:`rlcore.credit.expected_traces`.
    """
    pi = mdp.uniform_policy() if policy is None else policy
    M = mdp.continuing_matrix(pi)
    eye = sp.identity(mdp.n_states, format="csc")
    try:
        d = spla.spsolve(sp.csc_matrix((eye - M).T), mdp.start_distribution())
    except RuntimeError:
        d = np.full(mdp.n_states, np.inf)
    # A start region that never terminates makes I - M singular: the solve fails or returns
    # huge values of either sign (expected visits are non-negative and, here, finite).
    if not np.all(np.isfinite(d)) or d.min() < -1e-9 or d.max() > 1e12:
        raise InputError("The policy never terminates from some start state: episodic visits are infinite, "
                         "so the exact expected trace is undefined.")
    lu = spla.splu(sp.csc_matrix(eye - mdp.gamma * lam * M))

    def z(state: int) -> np.ndarray:
        if d[state] <= 0:
            return np.zeros(mdp.n_states)
        unit = np.zeros(mdp.n_states)
        unit[state] = 1.0
        return d * lu.solve(unit) / d[state]

    return z


def multichain_history(m: int = 8, n: int = 4, lam: float = 0.9, alpha: Schedule | None = None,
                       n_episodes: int = 256, seeds=range(10), eta: float = 0.0) -> dict:
    """TD(lambda) and ET(lambda, eta) on the multi-chain: values after each episode and RMSE curves.

    Returns ``{"labels", "values": [K x S per learner] (mean over seeds),
    "rmse": [K per learner] (mean), "stderr": [K per learner], "true_values",
    "positions", "state_labels", "chain_of_state"}``; ``chain_of_state`` is -1 for
    the start, bottleneck and end states.  Default step size ``n_t(s)^-0.8``.
    Refused (InputError) over :data:`LEARN_SECONDS` or :data:`MEMORY_BYTES` (:func:`multichain_cost`).
    """
    from ..environments import multichain_mdp
    from .engine import run_prediction
    from .schedules import per_visit

    seeds = list(seeds)
    seconds, memory = multichain_cost(m, n, n_episodes, len(seeds))
    if seconds > LEARN_SECONDS or memory > MEMORY_BYTES:
        raise InputError(f"{m} chains of length {n}, {n_episodes} episodes and {len(seeds)} seeds would take "
                         f"about {seconds:.0f} s and {memory / 2**20:,.0f} MB, over this page's budget of "
                         f"{LEARN_SECONDS:g} s and {MEMORY_BYTES / 2**20:,.0f} MB: use fewer chains, episodes or "
                         "seeds, or shorter chains.")
    alpha = per_visit(0.8) if alpha is None else alpha
    mdp = multichain_mdp(m, n)
    configs = [td(lam, alpha), et(lam, alpha, eta)]
    res = run_prediction(mdp, configs, seeds, n_episodes, record_curves=True, record_values=True)
    curves = res.by_config(res.curves)
    history = res.by_config(res.history)
    n_seeds = curves.shape[1]
    chain = np.full(mdp.n_states, -1)
    chain[1:1 + m * n] = np.repeat(np.arange(m), n)
    return {
        "labels": [c.label for c in configs],
        "values": history.mean(axis=1),
        "rmse": curves.mean(axis=1),
        "stderr": curves.std(axis=1, ddof=1) / np.sqrt(n_seeds) if n_seeds > 1 else np.zeros_like(curves[:, 0]),
        "true_values": res.true_values, "positions": mdp.positions,
        "state_labels": mdp.state_names(), "chain_of_state": chain,
    }


#: Measured cost of one multi-chain transition of a batch of B runs on S states (seconds),
#: ``a + b * B * S`` per learner, for :func:`multichain_cost`.
CHAIN_STEP_COST = (150e-6, 5e-9)


def multichain_cost(m: int, n: int, n_episodes: int, n_seeds: int) -> tuple[float, int]:
    """Estimated ``(seconds, bytes)`` of :func:`multichain_history`: every episode has ``n + 2``
    transitions; ET keeps ``S x S`` float64 per seed (run in chunks of
    :data:`rlcore.credit.engine.THETA_BUDGET`), the history ``2 x seeds x K x S`` float32."""
    from .engine import THETA_BUDGET

    S = m * n + 3
    steps = n_episodes * (n + 2)
    per_run_theta = S * S * 8
    chunk = max(1, min(n_seeds, THETA_BUDGET // per_run_theta))
    n_chunks = -(-n_seeds // chunk)
    a, b = CHAIN_STEP_COST
    seconds = steps * (a + b * n_seeds * S) + n_chunks * steps * (a + b * chunk * S * 4)
    memory = chunk * per_run_theta + 2 * n_seeds * n_episodes * S * 4 * 2 + 2 * n_seeds * n_episodes * 8
    return seconds, int(memory)
