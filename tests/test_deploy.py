"""``deploy/serve.sh 2``: two Streamlit replicas behind Debian's nginx on 127.0.0.1.

Browser sessions (one cookie jar each, so each is routed on its own) open links through the proxy,
two on each replica, each on its own maze, method and dimension, and each shows the MSE rlcore
computes for its own view.  Then one replica is killed: the other's sessions carry on (a slider
moved, the new number shown), the killed one's links reopen their views, and serve.sh starts the
replica again.  The JavaScript comes gzip-compressed.
"""

import os
import shutil
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from bench._app_server import free_port_run
from tests.test_browser import CHROMIUM, FLAGS
from tests.test_browser_sessions import expected_mse

ROOT = Path(__file__).resolve().parent.parent
NGINX = shutil.which("nginx") or ("/usr/sbin/nginx" if Path("/usr/sbin/nginx").exists() else None)
pytestmark = [pytest.mark.skipif(NGINX is None, reason="nginx is not installed (apt-get install nginx)"),
              pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="Debian's chromium is not installed")]
VIEWS = [("two-room-small", "pvf", 3), ("two-room", "random", 4), ("obstacle-room", "pvf", 5), ("four-room", "random", 6)]


def _free_ports(n: int) -> int:
    """A port p with p, p+1, ..., p+n-1 all free on 127.0.0.1."""
    try:
        return free_port_run(n)
    except RuntimeError as err:
        pytest.fail(str(err))


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    run = tmp_path_factory.mktemp("serve")
    port = _free_ports(3)
    proc = subprocess.Popen(["bash", str(ROOT / "deploy" / "serve.sh"), "2"], cwd=ROOT, start_new_session=True,
                            env=dict(os.environ, PORT=str(port), PYTHON=sys.executable, RUN_DIR=str(run)),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        line = proc.stdout.readline()          # serve.sh prints one line once nginx is up
        assert line.startswith(f"serving the app on http://127.0.0.1:{port} with 2 replicas"), \
            line + proc.stdout.read() if proc.poll() is not None else line
        yield f"http://127.0.0.1:{port}", port, run
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=30)
    assert not any(_answers(port + k) for k in range(3))          # serve.sh stopped everything it started


def _answers(port: int) -> bool:
    try:
        urllib.request.urlopen(f"http://127.0.0.1:{port}/_stcore/health", timeout=2)
        return True
    except OSError:
        return False


def test_javascript_comes_gzip_compressed(served):
    url, port, _ = served
    request = urllib.request.Request(f"{url}/app/static/plotly-cartesian-4.1.1.min.js",
                                     headers={"Accept-Encoding": "gzip"})
    with urllib.request.urlopen(request, timeout=30) as r:
        body = r.read()
        assert r.headers["Content-Encoding"] == "gzip" and r.headers["Content-Type"] == "application/javascript"
    plain = (ROOT / "static" / "plotly-cartesian-4.1.1.min.js").stat().st_size
    assert len(body) < plain / 2
    with urllib.request.urlopen(f"http://127.0.0.1:{port + 1}/app/static/plotly-cartesian-4.1.1.min.js") as r:
        assert "Content-Encoding" not in r.headers and len(r.read()) == plain      # the replica itself sends it plain


def _metric(page) -> tuple[str, str]:
    metric = page.locator("[data-testid=stMetricValue]").first
    metric.wait_for(timeout=180_000)
    return page.locator("[data-testid=stMetricLabel]").first.inner_text(), metric.inner_text()


def _shows(page, preset, method, dim) -> None:
    """The page shows, without an error, the MSE rlcore computes for this view."""
    page.get_by_text(f"Representations — {preset}", exact=True).wait_for(timeout=180_000)
    page.wait_for_function(f"() => [...document.querySelectorAll('[data-testid=stMetricLabel]')]"
                           f".some(el => el.innerText.includes('d = {dim})'))", timeout=180_000)
    label, value = _metric(page)
    assert f"d = {dim})" in label, label
    assert value == expected_mse(preset, method, dim), (preset, method, dim)
    assert page.locator("[data-testid=stException]").count() == 0


def test_sessions_stay_on_their_replica_and_survive_the_other_ones_death(served):
    from playwright.sync_api import sync_playwright
    url, port, run = served
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        # one cookie jar per session; keep two sessions routed to each replica
        by_replica: dict[str, list] = {}
        for _ in range(40):
            context = browser.new_context(viewport={"width": 1280, "height": 900})
            replica = context.request.get(f"{url}/_stcore/health").headers["x-rlcore-replica"]
            again = {context.request.get(f"{url}/_stcore/health").headers["x-rlcore-replica"] for _ in range(3)}
            assert again == {replica}                             # the cookie keeps it there
            if len(by_replica.setdefault(replica, [])) < 2:
                by_replica[replica].append(context)
            else:
                context.close()
            if len(by_replica) == 2 and all(len(v) == 2 for v in by_replica.values()):
                break
        assert sorted(by_replica) == [f"127.0.0.1:{port + 1}", f"127.0.0.1:{port + 2}"]
        sessions = []                                             # (replica, page, view)
        for (replica, contexts), views in zip(sorted(by_replica.items()), (VIEWS[:2], VIEWS[2:])):
            for context, view in zip(contexts, views):
                page = context.new_page()
                page.goto(f"{url}/representations?env={view[0]}&method={view[1]}&dim={view[2]}", wait_until="commit",
                          timeout=120_000)
                sessions.append((replica, page, view))
        for _, page, view in sessions:
            _shows(page, *view)

        # kill the first replica (no goodbye); the second's sessions carry on, in the same session
        killed = f"127.0.0.1:{port + 1}"
        pid_file = run / "replica-1.pid"
        old_pid = int(pid_file.read_text())
        os.kill(old_pid, signal.SIGKILL)
        for replica, page, (preset, method, dim) in sessions:
            if replica != killed:
                page.get_by_role("slider").first.focus()
                page.keyboard.press("ArrowRight")
                _shows(page, preset, method, dim + 1)
                assert f"dim={dim + 1}" in page.url              # the session's own link follows it
        # the killed replica's sessions: their links open the same views again
        for replica, page, view in sessions:
            if replica == killed:
                page.goto(f"{url}/representations?env={view[0]}&method={view[1]}&dim={view[2]}", timeout=120_000)
                _shows(page, *view)
        browser.close()
    # serve.sh started the killed replica again
    deadline = time.time() + 120
    while not (int(pid_file.read_text()) != old_pid and _answers(port + 1)):
        assert time.time() < deadline, "the killed replica was not started again"
        time.sleep(0.5)
