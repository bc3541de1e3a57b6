"""The figures' data of a fixed list of views, as digests: recorded once before the views refactor
(issue 22), compared by tests/test_golden_views.py after it, so that no number moved.

Each case opens the app on a link (a page and its settings, as a new browser would) and reads
every chart it drew (tests/charts.py) and every metric.  A trace's numbers (x, y, z, and each
animation frame's) are rounded to 10 significant digits and hashed; the digest also keeps the
count, sum, min and max, so that a failure says what moved.

Record (run from the checkout whose numbers are the reference):
    python tests/golden_views.py tests/golden/views.json
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

TWELVE = "\n".join(["############", "#S.........#", *["#..........#"] * 3, "#####.######",
                    *["#..........#"] * 4, "#.........G#", "############"])
PCA_TAB, GALLERY_TAB = "2-D PCA of the features", "Basis functions"
CHAIN_TAB = "Multi-chain (Fig 6.3-6.6)"
SIDEBAR_ENV = "the sidebar's environment"
#: A maze's step sizes before issue 23 (the open world's 1/sqrt(k); a maze now defaults to n(s)^-0.8).
OLD_MAZE_ALPHA = "1/√k per episode (thesis §6.4.1)"


def cases() -> dict:
    from rlcore.maze_edit import pack_maze

    drawn = pack_maze(TWELVE)
    return {
        "maze-four-room": ("pages/maze.py", {"env": "four-room"}),
        "maze-two-room-linear": ("pages/maze.py", {"env": "two-room", "maze_value_scale": "linear",
                                                   "maze_arrows": "false"}),
        "maze-drawn": ("pages/maze.py", {"maze": drawn}),
        "editor-two-room-small": ("pages/editor.py", {"env": "two-room-small"}),
        "repr-pvf-two-room-small": ("pages/representations.py", {"env": "two-room-small"}),
        "repr-node2vec-pca": ("pages/representations.py", {"env": "four-room", "repr_0_method": "node2vec",
                                                           "repr_0_node2vec_dim": "8", "repr_tab": PCA_TAB}),
        "repr-compare-gallery": ("pages/representations.py", {"maze": drawn, "repr_compare": "true",
                                                              "repr_1_method": "sr", "repr_1_sr_dim": "6",
                                                              "repr_tab": GALLERY_TAB, "repr_policy": "optimal"}),
        "credit-open-world": ("pages/credit.py", {"env": "four-room", "cr_n": "30", "cr_env": "open world (Fig 6.1)"}),
        "credit-drawn-maze": ("pages/credit.py", {"maze": drawn, "cr_env": SIDEBAR_ENV, "cr_n_env": "5",
                                                  "cr_lam": "0.8", "cr_maze_alpha_kind": OLD_MAZE_ALPHA}),
        "credit-chain": ("pages/credit.py", {"env": "four-room", "cr_tab": CHAIN_TAB, "mc_k": "64", "mc_seeds": "2"}),
        "control-preview": ("pages/control.py", {"env": "two-room-small"}),
    }


def _numbers(value, out: list) -> None:
    if isinstance(value, bool) or value is None:
        return
    if isinstance(value, (int, float)):
        out.append(float(value))
    elif isinstance(value, list):
        for v in value:
            _numbers(v, out)
    elif isinstance(value, dict) and "bdata" in value:      # plotly's typed arrays
        import base64

        import numpy as np

        out.extend(np.frombuffer(base64.b64decode(value["bdata"]), dtype=value["dtype"]).astype(float).ravel())


def digest(traces: list) -> dict:
    numbers = []
    for trace in traces:
        for field in ("x", "y", "z"):
            _numbers(trace.get(field), numbers)
    finite = [v for v in numbers if math.isfinite(v)]
    rounded = [float(f"{v:.10g}") if math.isfinite(v) else str(v) for v in numbers]
    return {"sha": hashlib.sha256(json.dumps(rounded).encode()).hexdigest()[:16], "n": len(numbers),
            "sum": float(f"{sum(finite):.10g}"), "min": min(finite, default=None), "max": max(finite, default=None)}


def view_data(page: str, params: dict) -> dict:
    """Every chart's digest (its traces, then each animation frame's) and every metric of a view."""
    from streamlit.testing.v1 import AppTest

    from charts import charts

    at = AppTest.from_file(str(ROOT / "app.py"), default_timeout=300)
    at.query_params.update(params)
    at.run()
    at.switch_page(page)
    at.run()
    assert not at.exception, at.exception
    out = {}
    for chart in charts(at):
        fig = chart.figure
        out[chart.key] = digest(fig.get("data", []))
        for k, frame in enumerate(fig.get("frames", [])):
            out[f"{chart.key}#frame{k}"] = digest(frame.get("data", []))
    for metric in at.metric:
        out[f"metric:{metric.label}"] = metric.value
    return out


def record(path: str) -> None:
    Path(path).write_text(json.dumps({name: view_data(*case) for name, case in cases().items()}, indent=1,
                                     sort_keys=True) + "\n")


if __name__ == "__main__":
    record(sys.argv[1])
