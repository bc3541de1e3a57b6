"""Benchmark: the Representations page answering node2vec and NetMF on the three-room (AppTest).

Run: ``/work/.venv/bin/python bench/bench_node2vec_page.py [--gensim] [--quick]`` (``--quick``: the
two-room-small instead of the three-room, the gensim engine too; CI).

Opens the real app.py headless (streamlit's AppTest) on a link to the Representations view on the
three-room (through the view's declarations: bench/_views.py), then times the rerun after choosing each method in the first panel
(default settings, d = 10): NetMF, node2vec with its default engine (the count engine), and with
``--gensim`` node2vec with the gensim engine (the recorded studies').  A cold rerun (nothing cached) and, for the first, a second identical
rerun (st.cache_data hit); wall and CPU seconds of this process (the app runs in it).  Prints the load average, which the 2 shared cores make matter.
"""

from __future__ import annotations

import argparse
import os
import time

from _views import open_view, widget
from rlcore import views
from rlcore.views import REPRESENTATIONS


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gensim", action="store_true", help="also node2vec with the gensim engine")
    parser.add_argument("--quick", action="store_true", help="two-room-small, both engines (CI)")
    args = parser.parse_args()
    at = open_view(REPRESENTATIONS, env="two-room-small" if args.quick else "three-room")
    assert "NetMF (node2vec's matrix)" in widget(at, REPRESENTATIONS, "repr_0_method").options, "NetMF missing"
    engine_key = views.method_key("repr_0", "node2vec", "engine")
    cases = [("netmf", {}), ("node2vec", {})]
    if args.gensim or args.quick:
        cases.append(("node2vec", {engine_key: "gensim"}))
    print(f"load average {os.getloadavg()[0]:.1f} (2 cores)")
    for method, widgets in cases:
        for key, value in widgets.items():  # the method's widgets, set before it is first drawn
            at.session_state[key] = value
        widget(at, REPRESENTATIONS, "repr_0_method").set_value(method)
        t, c = time.perf_counter(), time.process_time()
        at.run()
        cold, cold_cpu = time.perf_counter() - t, time.process_time() - c
        t, c = time.perf_counter(), time.process_time()
        at.run()
        warm, warm_cpu = time.perf_counter() - t, time.process_time() - c
        shown = [m.value for m in at.metric] if at.metric else []
        engine = at.session_state[engine_key] if method == "node2vec" else ""
        print(f"  {method} {engine}: {cold:.2f} s wall / {cold_cpu:.2f} s CPU (cold), {warm:.2f} / {warm_cpu:.2f} s (cached); errors {[e.value for e in at.error]}"
              f"; metrics {shown[:1]}")
    print(f"load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
