"""Frames for the app: the three learners, trajectories, reward moments, expected traces."""

import numpy as np

from rlcore.credit import animation_frames, expected_traces, multichain_history
from rlcore.environments import multichain_mdp, open_world_mdp


def test_frames_follow_the_episodes_and_mark_rewards():
    mdp = open_world_mdp(size=4)
    frames = animation_frames(mdp, 30, seed=3)
    F = frames.values.shape[0]
    assert frames.values.shape == (F, 3, mdp.n_states) and F == 30 * 7     # 6 moves + the final action
    f = int(np.flatnonzero(frames.episode == 2)[3])
    path = frames.trajectory(f)
    assert path[0] == 0 and len(path) == 5                                 # start cell, four transitions
    assert np.all(np.isin(np.diff(path), (1, 4)))                          # right or down
    np.testing.assert_array_equal(frames.reward_frames, np.flatnonzero(frames.reward != 0))
    # Before the first positive reward every value is still exactly zero.
    first = frames.reward_frames[0]
    assert np.all(frames.values[:first] == 0) and np.any(frames.values[first] != 0)


def test_frames_expected_trace_is_z_of_the_clicked_state():
    """On a single path the learned z(s) is the exact expected trace (eq. 6.6) from episode 1 on."""
    mdp = multichain_mdp(1, 4)
    frames = animation_frames(mdp, 5, seed=0, lam=0.9)
    exact = expected_traces(mdp, 0.9)
    for s in range(mdp.n_states - 1):
        np.testing.assert_allclose(frames.expected_trace(s, episode=0), exact[s], atol=1e-6)
        np.testing.assert_allclose(frames.expected_trace(s), exact[s], atol=1e-6)


def test_multichain_history_shapes_and_final_rmse():
    out = multichain_history(m=3, n=2, n_episodes=40, seeds=range(3))
    S = multichain_mdp(3, 2).n_states
    assert np.array(out["values"]).shape == (2, 40, S)
    assert np.array(out["rmse"]).shape == (2, 40) and np.all(np.array(out["stderr"]) >= 0)
    assert np.all(np.array(out["rmse"])[:, -1] < np.array(out["rmse"])[:, 0])
    assert list(out["chain_of_state"]) == [-1, 0, 0, 1, 1, 2, 2, -1, -1]
