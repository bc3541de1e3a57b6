"""The joblib sweep runner: order, progress, and the same numbers on any number of workers."""

import numpy as np

import rlcore
from rlcore import FeatureSpec, grid, run_sweep


def random_feature_mse(dim: int, seed: int) -> float:
    mdp = rlcore.load_env("two-room-small")
    phi = rlcore.compute_features(mdp, FeatureSpec.of("random", dim, seed=seed))
    return rlcore.least_squares_fit(phi, rlcore.random_policy_values(mdp)).mse


def test_grid_is_the_cartesian_product_in_order():
    assert grid(a=[1, 2], b="xy") == [dict(a=1, b="x"), dict(a=1, b="y"), dict(a=2, b="x"), dict(a=2, b="y")]


def test_sweep_results_follow_configs_and_do_not_depend_on_workers():
    configs = grid(dim=[2, 8, 20], seed=[0, 1])
    seen = []
    serial = run_sweep(random_feature_mse, configs, progress=lambda done, total: seen.append((done, total)))
    parallel = run_sweep(random_feature_mse, configs, n_jobs=2)
    assert serial == [random_feature_mse(**c) for c in configs]
    np.testing.assert_array_equal(serial, parallel)
    assert seen == [(k, 6) for k in range(1, 7)]


def test_costly_tasks_are_dispatched_first_and_results_keep_the_config_order():
    calls, seen = [], []

    def square(i):
        calls.append(i)
        return i * i

    costs = [1.0, 5.0, 3.0, 5.0]
    out = run_sweep(square, grid(i=range(4)), cost=lambda c: costs[c["i"]],
                    progress=lambda done, total: seen.append((done, total)))
    assert out == [0, 1, 4, 9]
    assert calls == [1, 3, 2, 0]                      # most expensive first, ties in config order
    assert seen == [(k, 4) for k in range(1, 5)]


def test_the_number_of_workers_comes_from_the_enclosing_parallel_config():
    # Two tasks that can only finish together: run one after the other, the barrier breaks.
    import threading
    import joblib
    barrier = threading.Barrier(2, timeout=10)

    def meet(i):
        barrier.wait()
        return i

    with joblib.parallel_config(backend="threading", n_jobs=2):
        assert run_sweep(meet, grid(i=[0, 1])) == [0, 1]
