"""``rlcore reproduce --jobs N`` and ``--dask ADDRESS``: the sequential run's JSON, bit for bit.

The cluster is real: a ``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1 at free
ports, and the CLI as a user runs it (a subprocess).  A worker killed while the study runs: the
run still writes the sequential numbers (Dask gives its tasks to the other worker) or fails with
one line, never a wrong result.  The progress bar is read off a pseudo-terminal.
"""

import json
import os
import pty
import re
import select
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rlcore.errors import InputError
from rlcore.sweep import Workers, run_sweep, workers

ROOT = Path(__file__).resolve().parent.parent
STUDY = ["reproduce", "fig6.4", "--quick"]
# the checkout's rlcore for the CLI and the workers (an installed rlcore needs none)
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))


def _rlcore(args, cwd, **kwargs):
    return subprocess.run([sys.executable, "-m", "rlcore", *args], cwd=cwd, env=ENV, capture_output=True, text=True,
                          timeout=300, **kwargs)


def _written(folder: Path) -> str:
    return (folder / "fig6.4.json").read_text()


@pytest.fixture(scope="module")
def sequential(tmp_path_factory) -> str:
    out = tmp_path_factory.mktemp("sequential")
    proc = _rlcore([*STUDY, "--out", str(out)], out)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""                       # stderr is a pipe here: no progress bar
    return _written(out)


def test_jobs_2_writes_the_sequential_json(sequential, tmp_path):
    proc = _rlcore([*STUDY, "--jobs", "2", "--out", str(tmp_path)], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert _written(tmp_path) == sequential
    data = json.loads(sequential)
    assert data and "per-step" in json.dumps(data)       # the study's data, not an empty file


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for(predicate, timeout: float, what: str):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(0.1)
    pytest.fail(f"timed out waiting for {what}")


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two single-threaded workers (no nanny: a killed worker stays dead)."""
    distributed = pytest.importorskip("distributed")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "dask"]
    logs = tmp_path / "logs"
    logs.mkdir()
    procs = [subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              env=ENV, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=open(logs / "scheduler", "w"))]
    for i in range(2):
        procs.append(subprocess.Popen([*dask, "worker", address, "--host", "127.0.0.1", "--nthreads", "1", "--no-nanny",
                                       "--no-dashboard", "--name", f"w{i}"],
                                      env=ENV, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=open(logs / f"w{i}", "w")))
    try:
        client = distributed.Client(address, timeout=60)
        _wait_for(lambda: len(client.scheduler_info()["workers"]) == 2, 90, "two workers")
        yield address, client, procs[1:]
        client.close()
    finally:
        for p in procs:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


def test_dask_cluster_writes_the_sequential_json_on_its_workers(sequential, cluster, tmp_path):
    address, client, _ = cluster
    proc = _rlcore([*STUDY, "--dask", address, "--out", str(tmp_path)], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert _written(tmp_path) == sequential
    # the study's tasks ran on the cluster's workers, both of them
    counts = client.run(lambda dask_worker: dask_worker.state.executed_count)
    assert len(counts) == 2 and all(n > 0 for n in counts.values()), counts


def test_a_worker_killed_mid_run_gives_the_same_numbers_or_one_line(sequential, cluster, tmp_path):
    address, client, worker_procs = cluster
    run = subprocess.Popen([sys.executable, "-m", "rlcore", *STUDY, "--dask", address, "--out", str(tmp_path)],
                           cwd=tmp_path, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # wait until the study's tasks are on the workers, then kill one of them (SIGKILL: no goodbye)
    busy = lambda: any(n > 0 for n in client.run(lambda dask_worker: len(dask_worker.state.executing)).values())
    _wait_for(lambda: busy() or run.poll() is not None, 120, "the study's tasks to start")
    assert run.poll() is None, "the run ended before a worker could be killed"
    worker_procs[0].kill()
    out, err = run.communicate(timeout=300)
    if run.returncode == 0:
        assert _written(tmp_path) == sequential
        assert len(client.scheduler_info()["workers"]) == 1
    else:
        assert run.returncode == 2 and len(err.strip().splitlines()) == 1 and err.startswith("error: "), err
        assert not (tmp_path / "fig6.4.json").exists()


def test_an_unreachable_scheduler_and_bad_worker_counts_are_one_line():
    with pytest.raises(InputError, match="between 1 and 1024"):
        Workers(jobs=0)
    with pytest.raises(InputError, match="not both"):
        Workers(jobs=2, dask="tcp://127.0.0.1:1")
    with pytest.raises(InputError, match=r"Cannot reach the Dask scheduler at tcp://127\.0\.0\.1:\d+"):
        with workers(Workers(dask=f"tcp://127.0.0.1:{_free_port()}"), connect_timeout=1):
            pass


def _square(i):
    return i * i


def test_inside_workers_the_command_lines_choice_replaces_a_studys_n_jobs(monkeypatch):
    seen = []
    from rlcore import sweep
    real = sweep.Parallel

    def spy(n_jobs=None, **kwargs):
        seen.append(n_jobs)
        return real(n_jobs=n_jobs, **kwargs)

    monkeypatch.setattr(sweep, "Parallel", spy)
    with workers(Workers(jobs=1)):
        assert run_sweep(_square, [dict(i=i) for i in range(4)], n_jobs=-1) == [0, 1, 4, 9]
    with workers(Workers(jobs=2)):
        assert run_sweep(_square, [dict(i=i) for i in range(4)], n_jobs=-1) == [0, 1, 4, 9]
    assert run_sweep(_square, [dict(i=i) for i in range(2)], n_jobs=1) == [0, 1]
    assert seen == [1, 2, 1]


def _on_a_terminal(args, cwd) -> tuple[int, str]:
    """Run the CLI with stderr on a pseudo-terminal (stdout a pipe); what the terminal showed."""
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "rlcore", *args], cwd=cwd, env=ENV, stdout=subprocess.PIPE,
                            stderr=slave, stdin=subprocess.DEVNULL)
    os.close(slave)
    shown = b""
    while True:
        ready, _, _ = select.select([master], [], [], 300)
        if not ready:
            proc.kill()
            pytest.fail("no output on the terminal for 300 s")
        try:
            chunk = os.read(master, 4096)
        except OSError:            # EIO: the child closed the terminal
            break
        if not chunk:
            break
        shown += chunk
    os.close(master)
    proc.stdout.read()
    return proc.wait(timeout=60), shown.decode("utf-8", "replace")


def test_the_progress_bar_shows_counts_elapsed_and_eta_on_a_terminal_only(sequential, tmp_path):
    code, shown = _on_a_terminal([*STUDY, "--out", str(tmp_path / "a")], tmp_path)
    assert code == 0, shown
    # tqdm's bar, named after the task: "multichain_sweep: 100%|...| 8/8 [00:03<00:00, 2.31run/s]"
    final = re.findall(r"multichain_sweep: 100%\|[^|]*\| (\d+)/(\d+) \[(\d\d:\d\d)<(\d\d:\d\d)", shown)
    assert final and all(done == total for done, total, _, _ in final), shown[-500:]
    assert re.search(r"multichain_sweep:\s+\d+%\|[^|]*\| \d+/\d+ \[\d\d:\d\d<", shown)
    assert _written(tmp_path / "a") == sequential            # the bar changes nothing in the numbers
    code, shown = _on_a_terminal([*STUDY, "--quiet", "--out", str(tmp_path / "b")], tmp_path)
    assert code == 0 and "multichain_sweep" not in shown and "%|" not in shown, shown
