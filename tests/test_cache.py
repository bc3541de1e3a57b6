"""The app's byte-bounded caches (appkit/cache.py): sizes counted, bounds kept, Streamlit's semantics."""

import re
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from appkit import cache, control_cache, downloads, ui
from appkit.cache import ByteLRU, bounded, nbytes

ROOT = Path(__file__).resolve().parent.parent
MB = 2**20


def test_nbytes_counts_buffers_once_and_follows_what_holds_them():
    a = np.ones((100, 100))
    assert 80_000 <= nbytes(a) < 80_200
    assert nbytes([a, a[:10], a.T]) < 80_000 + 1_000             # views share the base's buffer
    m = sp.random(500, 500, density=0.02, format="csr", random_state=0)
    held = m.data.nbytes + m.indices.nbytes + m.indptr.nbytes
    assert held <= nbytes(m) < held + 2_000

    @dataclass(frozen=True)
    class Held:
        values: np.ndarray
        extra: dict

    assert 2 * 80_000 <= nbytes(Held(a, {"b": a + 1, "c": a})) < 2 * 80_000 + 2_000
    big = np.zeros(1_000_000)

    def closure(i):
        return big[i]

    assert nbytes(closure) >= big.nbytes                          # a cached function keeps its cells alive
    assert nbytes(np.mean) < 10_000                               # but not the module it comes from


def test_the_bound_is_on_bytes_and_the_least_recently_used_go_first():
    store = ByteLRU("test", 3 * MB + 4096)
    blocks = {k: np.full(MB // 8, k, dtype=float) for k in range(5)}   # 1 MB each
    for k in range(3):
        assert store.put(k, blocks[k])
    assert len(store) == 3 and store.bytes <= store.max_bytes
    store.get_or_compute(0, lambda: pytest.fail("0 is kept"))        # 0 is now the most recent
    store.put(3, blocks[3])                                           # evicts 1, the least recent
    assert 1 not in store and {0, 2, 3} <= set(k for k in range(5) if k in store)
    assert not store.put(4, np.zeros(4 * MB // 8))                    # larger than the whole cache: not kept
    assert 4 not in store and store.bytes <= store.max_bytes
    for k in range(100):                                              # many entries, never past the bound
        store.put(("many", k), np.zeros(MB // 16 + k))
        assert store.bytes <= store.max_bytes
    assert store.bytes == sum(nbytes(v) for v, _ in store._entries.values())


def test_bounded_wrapper_keys_copies_and_errors():
    calls = []

    @bounded(MB, name="test.square")
    def square(x, power=2):
        calls.append(x)
        if x < 0:
            raise ValueError("negative")
        return np.array([x ** power])

    first = square(3)
    first[0] = -1                                                     # a copy: the cache is untouched
    assert square(3)[0] == 9 and square(3, power=2)[0] == 9 and square(x=3)[0] == 9
    assert calls == [3]                                               # defaults bound: one entry
    for _ in range(2):
        with pytest.raises(ValueError):
            square(-1)
    assert calls == [3, -1, -1]                                       # errors are not cached

    @bounded(MB, copy=False, name="test.resource")
    def resource(x):
        return np.array([x])

    assert resource(1) is resource(1)
    square.clear()
    square(3)
    assert calls[-1] == 3 and len(calls) == 4


def test_sessions_asking_for_the_same_missing_result_compute_it_once():
    calls = []

    @bounded(MB, name="test.slow")
    def slow(x):
        calls.append(x)
        time.sleep(0.2)
        return x

    out = []
    threads = [threading.Thread(target=lambda: out.append(slow(7))) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out == [7] * 4 and calls == [7]


def test_every_app_cache_is_byte_bounded_and_the_readme_states_their_total():
    wrappers = [ui.load, ui.parsed_maze, ui._exact_values, ui.greedy, ui.features, ui.study_data, ui._view_data,
                control_cache.learn,
                control_cache.rollout_path, control_cache.exact_steps,
                control_cache.shared_task_features, control_cache.run_tasks]
    stores = [w.cache for w in wrappers] + [downloads._IMAGES, ui._FIGURES]     # rendered images, views' figures
    assert all(isinstance(s, ByteLRU) for s in stores)
    for path in ("appkit/ui.py", "appkit/control_cache.py", "pages/credit.py", "pages/representations.py"):
        assert not re.search(r"st\.cache_(data|resource)\(", (ROOT / path).read_text()), path
    # One byte-bounded LRU, ByteLRU: no second one written by hand beside it.
    for path in [p for p in [*ROOT.glob("appkit/*.py"), *ROOT.glob("pages/*.py")] if p.name != "cache.py"]:
        assert not re.search(r"OrderedDict|lru_cache", path.read_text()), path
    total = sum(s.max_bytes for s in stores)
    assert total == cache.total_max_bytes() - sum(c.max_bytes for n, c in cache.CACHES.items()
                                                    if n.startswith("test."))
    row = next(line for line in (ROOT / "README.md").read_text().splitlines() if line.startswith("| app caches"))
    assert f"{total // MB:,} MB" in row


def test_a_feature_cache_keeps_real_feature_matrices_within_its_bytes():
    import rlcore

    choice = ui.EnvChoice("four-room")
    store = ByteLRU("test.features", 200_000)                    # room for a few 104 x d matrices
    for d in range(1, 40):
        spec = rlcore.FeatureSpec.of("random", d, seed=d)
        phi = store.get_or_compute((choice, spec), lambda: rlcore.compute_features(ui.load(choice)[0], spec))
        assert phi.shape == (104, d) and store.bytes <= store.max_bytes
    assert 0 < len(store) < 39


def test_a_views_figures_are_built_once_for_the_same_environment_settings_and_data_parts(monkeypatch):
    from rlcore import views

    calls = []
    maze = views.pipeline("maze")
    build = maze.figures

    def figures(env, settings, data, *args, **kwargs):
        calls.append((settings, tuple(data), args, kwargs))
        return build(env, settings, data, *args, **kwargs)

    monkeypatch.setattr(maze, "figures", figures)
    ui._FIGURES.clear()
    choice = ui.EnvChoice("two-room-small")
    env = ui.load(choice)
    settings = {s.name: s.default for s in views.MAZE.settings if s.widget not in ("tabs", "state")}
    data = maze.compute(env, settings)
    parts = {p: data[p] for p in maze.POLICIES}
    first = ui.view_figures(views.MAZE, choice, env, settings, parts)
    again = ui.view_figures(views.MAZE, choice, env, dict(settings), dict(parts))
    assert again["maze_random"] is first["maze_random"] and len(calls) == 1    # a hit: the same figures
    with pytest.raises(TypeError):                                  # every session's: read-only
        first["maze_random"] = None
    linear = ui.view_figures(views.MAZE, choice, env, {**settings, "maze_value_scale": "linear"}, parts)
    assert linear["maze_random"] is not first["maze_random"] and len(calls) == 2   # another setting, other colours
    assert linear["maze_random"].to_json() != first["maze_random"].to_json()
    ui.view_figures(views.MAZE, choice, env, settings, {"random": parts["random"]})
    assert len(calls) == 3                                          # other parts of the data: another entry
    other = ui.EnvChoice("two-room")
    ui.view_figures(views.MAZE, other, ui.load(other), settings, maze.compute(ui.load(other), settings))
    assert len(calls) == 4
    with pytest.raises(TypeError):                                  # no key form: refused, never a wrong hit
        ui.view_figures(views.MAZE, choice, env, {**settings, "x": object.__new__(type("U", (), {"__hash__": None}))},
                        parts)


def test_a_cached_figure_is_built_once_per_function_and_arguments():
    from rlcore import plots

    ui._FIGURES.clear()
    dims = [1, 2, 4]
    series = {"PVF": np.array([3.0, 2.0, 1.0])}
    first = ui.cached_figure(plots.mse_curves, dims, series, 10)
    assert ui.cached_figure(plots.mse_curves, list(dims), {"PVF": series["PVF"].copy()}, 10) is first
    other = ui.cached_figure(plots.mse_curves, dims, {"PVF": np.array([3.0, 2.0, 0.5])}, 10)
    assert other is not first and list(other.data[0].y) == [3.0, 2.0, 0.5]      # arrays keyed by their bytes
