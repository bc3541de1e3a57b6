"""The BLAS-thread policy (rlcore.threads): one thread below POOL_FROM, every core from it."""

import os

import numpy as np
from threadpoolctl import threadpool_info

from rlcore import FeatureSpec, compute_features, maze_to_mdp, open_grid_maze
from rlcore.threads import POOL_FROM, blas_threads, threads_for


def _blas_threads_now() -> set[int]:
    return {lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"}


def test_threads_by_size():
    assert threads_for(1) == threads_for(POOL_FROM - 1) == 1
    assert threads_for(POOL_FROM) == (os.cpu_count() or 1)


def test_limits_apply_and_nest():
    before = _blas_threads_now()
    with blas_threads(POOL_FROM):
        assert _blas_threads_now() == {os.cpu_count()}
        with blas_threads(10):
            assert _blas_threads_now() == {1}
        assert _blas_threads_now() == {os.cpu_count()}
    assert _blas_threads_now() == before


def test_a_small_eigenproblem_runs_on_one_thread(monkeypatch):
    seen = []
    eigh = np.linalg.eigh

    def recording(a, *args, **kwargs):
        seen.append(_blas_threads_now())
        return eigh(a, *args, **kwargs)

    monkeypatch.setattr(np.linalg, "eigh", recording)
    with blas_threads(POOL_FROM):                     # an outer pool does not leak into a small problem
        compute_features(maze_to_mdp(open_grid_maze(5, 5)), FeatureSpec.of("pvf", 4))
    assert seen and all(s == {1} for s in seen)


def test_closed_forms_of_an_mdp_follow_the_policy(monkeypatch):
    """The credit page's expected traces (a dense S x S inverse) run on one thread for a small MDP."""
    from rlcore.credit import expected_traces

    seen = []
    inv = np.linalg.inv

    def recording(a, *args, **kwargs):
        seen.append(_blas_threads_now())
        return inv(a, *args, **kwargs)

    monkeypatch.setattr(np.linalg, "inv", recording)
    with blas_threads(POOL_FROM):
        expected_traces(maze_to_mdp(open_grid_maze(4, 4)), 0.9)
    assert seen and all(s == {1} for s in seen)
