"""Drive the credit page through app.py in a process of its own and print, as JSON, each
interaction's peak RSS growth and its answer (run by tests/test_credit_memory.py).

``python tests/credit_memory_probe.py <preset> <episodes> [<episodes> ...]``; an episode
count of ``fit`` means "the most the previous refusal said fit".  The peak is the
kernel's high-water mark (``VmHWM``), reset before each interaction through
``/proc/self/clear_refs``, so each figure is that interaction's own.
"""

import json
import resource
import re
import sys
import time
from pathlib import Path
from charts import charts

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def _status(field: str) -> int:
    """A ``/proc/self/status`` memory field in bytes."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) * 1024
    raise KeyError(field)


def _cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _reset_peak() -> None:
    Path("/proc/self/clear_refs").write_text("5")


def main(preset: str, counts: list[str]) -> list[dict]:
    from streamlit.runtime.pages_manager import PagesManager
    from streamlit.testing.v1 import AppTest

    init = PagesManager.__init__

    def __init__(self, *args, **kwargs):  # as tests/conftest.py's app_py_runs_first: app.py on every run
        init(self, *args, **kwargs)
        PagesManager.uses_pages_directory = False

    PagesManager.__init__ = __init__
    at = AppTest.from_file(str(ROOT / "app.py"), default_timeout=600)
    at.run()
    at.sidebar.selectbox(key="env_preset").set_value(preset)
    at.run()
    at.switch_page("pages/credit.py")
    at.run()
    at.radio(key="cr_env").set_value("the sidebar's environment")
    at.run()
    out, fit = [], None
    for count in counts:
        n = fit if count == "fit" else int(count)
        _reset_peak()
        before = _status("VmRSS")
        start, cpu = time.perf_counter(), _cpu()
        at.number_input(key="cr_n_env").set_value(n)
        at.run()
        seconds, cpu = time.perf_counter() - start, _cpu() - cpu
        errors = [e.value for e in at.error]
        found = [re.search(r"use at most ([\d,]+) episodes", e) for e in errors]
        fit = next((int(f[1].replace(",", "")) for f in found if f), fit)
        out.append(dict(preset=preset, episodes=n, peak_growth=_status("VmHWM") - before, seconds=seconds, cpu_seconds=cpu,
                        errors=errors, exceptions=[e.value for e in at.exception],
                        figures=len(charts(at))))
    return out


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1], sys.argv[2:])))
