"""run_sweep on a Dask cluster: the README's cluster recipe, run as written, gives the local numbers.

A ``LocalCluster`` of two worker processes (separate interpreters, so every task and
result crosses a pickle boundary and the learners run with their own imports); the
task is the Fig 6.4 study's own (``multichain_sweep``, both step-size readings), on
few seeds and episodes.
"""

import joblib
import pytest

distributed = pytest.importorskip("distributed")

from rlcore import run_sweep  # noqa: E402
from rlcore.studies.credit import multichain_sweep  # noqa: E402

CONFIGS = [dict(m=m, n=4, seeds=[0, 1, 2], n_episodes=64, step_size=reading)
           for reading in ("per-step", "per-weight") for m in (1, 4)]


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as c:
        yield c


def test_sweep_on_a_two_worker_dask_cluster_matches_the_local_run(client):
    local = run_sweep(multichain_sweep, CONFIGS)
    seen = []
    with joblib.parallel_config(backend="dask"), distributed.get_task_stream(client) as tasks:
        remote = run_sweep(multichain_sweep, CONFIGS, progress=lambda done, total: seen.append((done, total)))
    assert remote == local                     # every RMSE bit for bit, in the order of the configs
    assert [(o["m"], o["step_size"]) for o in remote] == [(c["m"], c["step_size"]) for c in CONFIGS]
    assert seen == [(k, len(CONFIGS)) for k in range(1, len(CONFIGS) + 1)]
    # The work ran on the cluster's workers, not in this process.
    workers = {t["worker"] for t in tasks.data}
    assert tasks.data and workers <= set(client.scheduler_info()["workers"])
    assert all("multichain_sweep" in t["key"] for t in tasks.data)


def test_a_bad_config_fails_on_the_cluster_with_the_projects_error(client):
    from rlcore import InputError
    with joblib.parallel_config(backend="dask"), pytest.raises(InputError, match="episodes"):
        run_sweep(multichain_sweep, [dict(m=1, n=4, seeds=[0], n_episodes=0)])
