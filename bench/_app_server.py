"""The app on a free port for the browser benches and tests: ``with app_server() as url: ...``,
and Debian's Chromium as the tests start it (headless, no sandbox, no GPU, no background network)."""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking"]


def free_port_run(n: int, tries: int = 50) -> int:
    """A port p with p, p+1, ..., p+n-1 all free on 127.0.0.1 (a proxy and its replicas: deploy/serve.sh);
    RuntimeError after ``tries`` draws without one."""
    for _ in range(tries):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            base = s.getsockname()[1]
        if base + n > 65535:
            continue
        socks = []
        try:
            for k in range(n):
                socks.append(socket.socket())
                socks[-1].bind(("127.0.0.1", base + k))
            return base
        except OSError:
            continue
        finally:
            for s in socks:
                s.close()
    raise RuntimeError(f"no run of {n} free ports on 127.0.0.1 in {tries} tries")


@contextmanager
def app_server(timeout: float = 60.0, folder: Path = ROOT, flags: tuple[str, ...] = ()):
    """Start ``streamlit run app.py`` (the real entry point, so pages run under its view-state
    mechanism) and yield its URL once it answers its health check; stop it afterwards.

    ``folder``: where ``app.py`` is (another app for a bench or a test); ``flags``: more of
    ``streamlit run``'s options (``--theme.base dark``, say)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen([sys.executable, "-m", "streamlit", "run", "app.py", "--server.headless", "true",
                             "--server.port", str(port), "--server.address", "127.0.0.1",
                             "--browser.gatherUsageStats", "false", *flags], cwd=folder,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.time() + timeout
        while True:
            try:
                urllib.request.urlopen(f"{url}/_stcore/health", timeout=2)
                break
            except OSError:
                if time.time() > deadline:
                    raise RuntimeError(f"streamlit did not start within {timeout:g} s") from None
                time.sleep(0.5)
        yield url
    finally:
        proc.terminate()
        proc.wait(timeout=20)


def launch_chromium(playwright):
    """Debian's Chromium (``apt-get install chromium``), never a downloaded one."""
    return playwright.chromium.launch(executable_path=shutil.which("chromium"), args=CHROMIUM_FLAGS)
