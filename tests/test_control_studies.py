"""The GRPI studies (fig4.8, its readings, fig4.10) and the multi-task studies (fig5.6-5.8).

Each study's data is checked for its shape and for properties that break when the code is
wrong: the one-hot (tabular) reference reaches the optimal policy's steps, a d beyond the
states is reported undefined, the "all cells" reading's first eigenvectors carry only the
constant, same seed same numbers, and the methods that sample with the random policy see
the same samples.  Small settings (one run, few methods, one process) keep each to seconds.
"""

import json

import numpy as np
import pytest

from rlcore.commands.reproduce import _plain
from rlcore.control import accessible_states, expected_steps, optimal_actions
from rlcore.control.multitask import FOUR_ROOM_TASKS
from rlcore.sampling import random_walks
from rlcore.studies import get_study
from rlcore.studies import ch4_grpi, ch5_multitask
from rlcore.studies._common import cached_env
from threadpoolctl import threadpool_limits


@pytest.fixture(autouse=True)
def one_blas_thread():
    """As the registered studies run (small dense solves: a threaded BLAS only waits on a shared machine)."""
    with threadpool_limits(limits=1, user_api="blas"):
        yield


def _round_trip(data):
    return json.loads(json.dumps(data, default=_plain))


def test_every_study_is_registered_with_a_figure():
    for study_id in ("fig4.8", "fig4.8-readings", "fig4.10", "fig5.6", "fig5.7", "fig5.8"):
        study = get_study(study_id)
        assert study.claim and callable(study.run) and callable(study.figure)


def test_onehot_grpi_reaches_the_optimal_steps_and_sampling_agrees():
    mdp = cached_env("two-room")
    optimal = expected_steps(mdp, optimal_actions(mdp))[accessible_states(mdp)].mean()
    run = ch4_grpi.grpi_steps("two-room", "onehot", mdp.n_states, seed=3)
    assert run["defined"] and run["exact"] == pytest.approx(optimal, abs=0.05)
    assert abs(run["sampled"] - run["exact"]) < 3.0   # one rollout per cell: noise only
    assert run == ch4_grpi.grpi_steps("two-room", "onehot", mdp.n_states, seed=3)


def test_a_dimension_beyond_the_states_is_undefined_unless_the_graph_has_every_cell():
    assert not ch4_grpi.grpi_steps("two-room", "pvf", 60, seed=0)["defined"]
    run = ch4_grpi.grpi_steps("two-room", "pvf", 70, seed=0, graph_nodes="all cells")
    assert run["defined"] and 0 < run["exact"] <= 100


def test_all_cells_pvfs_spend_one_eigenvector_per_wall_on_the_constant():
    mdp = cached_env("two-room")
    walls = int(np.prod(mdp.grid_shape)) - mdp.n_states          # 43
    data = random_walks(mdp, 100, 100, np.random.default_rng(0))
    phi = ch4_grpi.all_cells_pvf(mdp, data, walls + 1, normalized=False)
    # Eigenvalue 0 has one eigenvector per isolated wall node and one per component: on the
    # accessible cells they span the constant only.
    assert np.linalg.matrix_rank(phi, tol=1e-8) == 1
    ones = np.ones(mdp.n_states) / np.sqrt(mdp.n_states)
    assert np.linalg.norm(phi - np.outer(ones, ones @ phi)) < 1e-8
    more = ch4_grpi.all_cells_pvf(mdp, data, walls + 11, normalized=False)
    assert np.linalg.matrix_rank(more, tol=1e-8) == 11


def test_fig48_data_is_well_formed_and_paired():
    data = ch4_grpi.run_fig48(quick=True, n_runs=2, methods=("pvf", "random"), envs=("two-room",), n_jobs=1)
    data = _round_trip(data)
    env = data["envs"]["two-room"]
    assert data["dims"] == list(ch4_grpi.QUICK_DIMS) and len(data["seeds"]) == 2
    for method in ("pvf", "random"):
        assert len(env["curves"][method]) == len(data["dims"])
        for point in env["curves"][method]:
            assert point["exact"]["n"] == 2 and 0 < point["exact"]["mean"] <= 100
            assert point["exact"]["se"] >= 0 and 0 <= point["capped"] <= 1
    assert env["onehot"]["exact"]["mean"] == pytest.approx(env["optimal"], abs=0.05)
    fig = get_study("fig4.8").figure(data)
    assert len(fig.data) >= 2 * (2 + 2)
    # Paired: PVF and random features learn from the same samples at the same seed.
    seed = data["seeds"][0]
    a = ch4_grpi.grpi_steps("two-room", "pvf", 10, seed)
    b = ch4_grpi.grpi_steps("two-room", "random", 30, seed)
    assert a["reward_samples"] == b["reward_samples"]


def test_fig48_quick_settings_cover_every_method_and_both_mazes():
    assert set(ch4_grpi.METHODS) == {"pvf", "node2vec", "struc2vec", "vgae", "graphwave", "random"}
    assert ch4_grpi.ENVS == ("two-room", "obstacle-room")


def test_a_reading_is_recorded_and_the_readings_figure_draws():
    default = ch4_grpi.run_fig48(quick=True, n_runs=1, methods=("pvf",), envs=("two-room",), n_jobs=1)
    normalised = ch4_grpi.run_fig48(quick=True, n_runs=1, methods=("pvf",), envs=("two-room",), n_jobs=1,
                                    laplacian="combinatorial")
    assert default["settings"]["reading"]["laplacian"] == "normalized"       # Alg. 1's text
    assert normalised["settings"]["reading"] == dict(ch4_grpi.DEFAULT_READING, laplacian="combinatorial")
    data = _round_trip({"dims": default["dims"], "default": default,
                        "variants": {"combinatorial Laplacian": {"reading": {"laplacian": "combinatorial"},
                                                                 "data": normalised}}})
    assert get_study("fig4.8-readings").figure(data).data
    assert "combinatorial Laplacian" in get_study("fig4.8-readings").summary(data)


def test_fig410_quick_is_well_formed_under_both_readings():
    pq = _round_trip(ch4_grpi.run_pq(quick=True, n_runs=1, pairs=((1.0, 4.0), (1.0, 1.0)), n_jobs=1))
    assert set(pq["results"]) == {"text", "today"}
    for name in ("text", "today"):
        assert set(pq["results"][name]["auto"]) == {"p=1, q=4", "p=1, q=1"}
        assert pq["results"][name]["random_best"] in pq["results"][name]["random"]
        refs = pq["references"][name]
        assert refs["onehot"]["exact"]["mean"] == pytest.approx(refs["optimal"], abs=0.05)
    # node2vec on the random policy's samples uses neither p nor q: one run for every pair.
    assert list(pq["results"]["text"]["random"]) == [ch4_grpi.PQ_UNUSED]
    assert set(pq["results"]["today"]["random"]) == {"p=1, q=4", "p=1, q=1"}
    assert get_study("fig4.10").figure(pq).data


def test_multitask_onehot_reaches_the_optimal_return_on_every_task():
    runs = ch5_multitask.multitask_returns("onehot", 104, seed=1)
    assert set(runs) == {t.name for t in FOUR_ROOM_TASKS}
    for task in runs.values():
        assert task["return"] == pytest.approx(task["optimal"], abs=0.5)


def test_fig5x_quick_data_is_well_formed_and_reproducible():
    d56 = _round_trip(ch5_multitask.run_fig56(quick=True, n_runs=1, n_jobs=1))
    assert d56["walks"] == list(ch5_multitask.QUICK_WALKS)
    for task, curve in d56["curves"].items():
        assert len(curve) == len(d56["walks"]) and all(p["mean"] <= p["optimal"] + 1e-9 for p in curve)
    assert get_study("fig5.6").figure(d56).data
    again = _round_trip(ch5_multitask.run_fig56(quick=True, n_runs=1, n_jobs=1))
    assert again["curves"] == d56["curves"]
    d58 = _round_trip(ch5_multitask.run_fig58(quick=True, n_runs=1, n_jobs=1))
    assert set(d58["curves"]) == {"state2vec", "node2vec", "node2vec, d / 4 per action"}
    # The paired difference is state2vec minus the other arm, run by run.
    for arm, diff in d58["paired_difference"].items():
        for x, point in enumerate(diff):
            assert point["mean"] == pytest.approx(d58["curves"]["state2vec"][x]["mean"] - d58["curves"][arm][x]["mean"])
    assert get_study("fig5.8").figure(d58).data


def test_lspi_readings_share_one_representation_and_the_default_matches_a_plain_run():
    readings = {"default": {}, "eps 0.1": {"epsilon": 0.1}}
    both = ch5_multitask.multitask_returns("state2vec", 8, seed=2, n_walks=10, params={"epochs": 1}, tasks=("a",),
                                           lspi_readings=readings)
    plain = ch5_multitask.multitask_returns("state2vec", 8, seed=2, n_walks=10, params={"epochs": 1}, tasks=("a",))
    assert both["default"] == plain
    assert set(both) == set(readings)
