"""Precomputed frames for the credit-assignment page: TD(0) | TD(lambda) | ET(lambda, eta).

The three learners see the same episodes (one seed, the environment's random
policy), so their value maps differ only by how credit is assigned (Fig 6.1-6.2).
Frames are computed once (numpy, well under a second for 100 open-world episodes)
and then played client-side; every array is plain data.

* ``values[f, l, s]``: ``V(s)`` of learner ``l`` after frame ``f``'s transition;
* ``state, next_state, reward, episode, step``: the transition of each frame (the
  current trajectory of frame ``f`` is ``state[f0..f]`` back to its episode start);
* ``reward_frames``: frames whose reward is non-zero (the moments to mark);
* ``expected_traces[k, s, :]``: ET's ``z(s)`` at the end of episode ``k`` (kept when
  ``n_episodes * S^2`` is at most :data:`MAX_TRACE_SNAPSHOT`, else only the last),
  the predecessor-feature view of eq. 6.6.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from .engine import seed_generators
from .learners import TraceLearner, et, td
from .schedules import Schedule, per_episode
from .trajectories import sample_streams

MAX_TRACE_SNAPSHOT = 20_000_000


@dataclass(frozen=True, eq=False)
class Frames:
    labels: list
    values: np.ndarray
    state: np.ndarray
    next_state: np.ndarray
    reward: np.ndarray
    episode: np.ndarray
    step: np.ndarray
    reward_frames: np.ndarray
    expected_traces: np.ndarray
    trace_episodes: np.ndarray
    true_values: np.ndarray
    every_step: bool = True

    def trajectory(self, frame: int) -> np.ndarray:
        """States of the current episode up to and including frame ``frame``'s next state
        (frames of every step only: per-episode frames do not keep the path)."""
        if not self.every_step:
            raise ValueError("trajectories need frames of every step (every_step=True)")
        start = frame - int(self.step[frame])
        return np.append(self.state[start:frame + 1], self.next_state[frame])

    def expected_trace(self, state: int, episode: int | None = None) -> np.ndarray:
        """ET's ``z(state)`` after ``episode`` (0-based; default the last recorded)."""
        k = len(self.trace_episodes) - 1 if episode is None else int(np.searchsorted(self.trace_episodes, episode))
        return self.expected_traces[min(k, len(self.trace_episodes) - 1), state]


def animation_frames(mdp: FiniteMDP, n_episodes: int = 100, seed: int = 0, lam: float = 0.9,
                     eta: float = 0.0, alpha: Schedule | None = None, beta: Schedule | None = None,
                     policy: np.ndarray | None = None, max_steps: int = 1000,
                     every_step: bool = True) -> Frames:
    """Frames of TD(0), TD(lambda) and ET(lambda, eta) on ``n_episodes`` episodes of ``mdp``.

    Step sizes default to the thesis's ``alpha = beta = 1/sqrt(k)`` (§6.4.1);
    ``every_step=False`` keeps one frame per episode (its last transition).
    """
    from ..solvers import policy_evaluation

    if n_episodes < 1:
        raise InputError(f"The number of episodes must be at least 1, got {n_episodes}.")
    alpha = per_episode() if alpha is None else alpha
    pi = mdp.uniform_policy() if policy is None else policy
    streams = sample_streams(mdp, n_episodes, seed_generators([seed]), pi, max_steps)
    traces = td(0.0, alpha), td(lam, alpha)
    expected = et(lam, alpha, eta, beta=beta)
    tds = TraceLearner(list(traces), mdp.n_states)
    ets = TraceLearner([expected], mdp.n_states)
    S, N = mdp.n_states, int(streams.active[0].sum())
    keep = np.ones(N, bool) if every_step else streams.last[0, :N]
    values = np.zeros((int(keep.sum()), 3, S), dtype=np.float32)
    snapshot_all = n_episodes * S * S <= MAX_TRACE_SNAPSHOT
    snaps, snap_episodes = [], []
    f = 0
    one = np.zeros(1, dtype=int)
    with np.errstate(over="ignore", invalid="ignore"):
        for t in range(N):
            if streams.first[0, t]:
                tds.begin_episode()
                ets.begin_episode()
            s, r, disc, s_next = (one + streams.s[0, t], np.array([streams.r[0, t]]),
                                  np.array([streams.discount[0, t]]), one + streams.s_next[0, t])
            tds.step(s.repeat(2), r.repeat(2), disc.repeat(2), s_next.repeat(2))
            ets.step(s, r, disc, s_next)
            if keep[t]:
                values[f, :2] = tds.values()
                values[f, 2] = ets.values()[0]
                f += 1
            if streams.last[0, t] and (snapshot_all or t == N - 1):
                snaps.append(ets.expected_trace_matrix(0).copy())        # row s = z(s)
                snap_episodes.append(int(streams.episode[0, t]))
    if (tds.diverged().any() or ets.diverged().any()):
        raise InputError("The values diverged (non-finite or beyond 1e6): use smaller or decaying step sizes.")
    first_index = np.flatnonzero(streams.first[0, :N])
    step = np.arange(N) - first_index[np.searchsorted(first_index, np.arange(N), side="right") - 1]
    reward = streams.r[0, :N]
    return Frames(
        labels=["TD(0)", traces[1].label, expected.label], values=values,
        state=streams.s[0, :N][keep], next_state=streams.s_next[0, :N][keep], reward=reward[keep],
        episode=streams.episode[0, :N][keep], step=step[keep],
        reward_frames=np.flatnonzero(reward[keep] != 0), expected_traces=np.array(snaps, dtype=np.float32),
        trace_episodes=np.array(snap_episodes), true_values=policy_evaluation(mdp, pi), every_step=every_step,
    )


def multichain_history(m: int = 8, n: int = 4, lam: float = 0.9, alpha: Schedule | None = None,
                       n_episodes: int = 256, seeds=range(10), eta: float = 0.0) -> dict:
    """TD(lambda) and ET(lambda, eta) on the multi-chain: values after each episode and RMSE curves.

    Returns ``{"labels", "values": [K x S per learner] (mean over seeds),
    "rmse": [K per learner] (mean), "stderr": [K per learner], "true_values",
    "positions", "state_labels", "chain_of_state"}``; ``chain_of_state`` is -1 for
    the start, bottleneck and end states.  Default step size ``n_t(s)^-0.8``.
    """
    from ..environments import multichain_mdp
    from .engine import run_prediction
    from .schedules import per_visit

    alpha = per_visit(0.8) if alpha is None else alpha
    mdp = multichain_mdp(m, n)
    configs = [td(lam, alpha), et(lam, alpha, eta)]
    res = run_prediction(mdp, configs, list(seeds), n_episodes, record_curves=True, record_values=True)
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
