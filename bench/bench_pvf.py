"""PVF speed: the app's slider rerun, and rlcore's PVFs against scipy's eigsh.

Prints, for each case, our time and the reference time with their ratio:
* the representations page on four-room: server time of a rerun after moving the
  dimension slider (AppTest, warm caches as in a live session; target < 0.3 s);
* PVFs (d = 50) of a 100 x 100 open maze through ``compute_features`` (target < 1 s),
  against a dense ``numpy.linalg.eigh`` when ``--dense`` is given (about two minutes);
* PVFs within 1.5x of a bare shift-invert ``eigsh`` on the same Laplacian and d, on
  the 100 x 50 three-room and a 316 x 316 open grid, with the subspaces compared.

Run: python bench/bench_pvf.py [--dense] [--quick]

``--quick``: two slider positions, PVFs at d = 10 of a 20 x 20 open maze, the two-room and a 40 x 40
open grid: seconds, the script's check in CI.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import rlcore  # noqa: E402
from rlcore import FeatureSpec, compute_features, laplacian, views  # noqa: E402

#: The Representations page's dimension slider of its first panel on PVFs (:func:`rlcore.views.method_key`).
DIM_SLIDER = views.method_key("repr_0", "pvf", "dim")      # the page's slider, named by its view


def best_of(fn, repeat=3):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def slider_rerun(dims: list[int]) -> None:
    from streamlit.testing.v1 import AppTest

    at = AppTest.from_file(str(ROOT / "app.py"), default_timeout=120)
    at.run()
    at.switch_page("pages/representations.py")
    at.run()
    times = []
    for d in dims + dims:
        at.slider(key=DIM_SLIDER).set_value(d)
        t = time.perf_counter()
        at.run()
        times.append(time.perf_counter() - t)
        assert not at.exception
    first, warm = times[:len(dims)], times[len(dims):]
    print(f"slider rerun, four-room PVFs: first visit of each d {np.median(first):.3f} s (median), "
          f"revisits {np.median(warm):.3f} s (median) [target < 0.3 s]")


def bare_eigsh(L, d):
    v0 = np.random.default_rng(0).standard_normal(L.shape[0])
    return spla.eigsh(sp.csc_matrix(L), k=d, sigma=-1e-3, which="LM", v0=v0)


def compare_with_eigsh(name: str, mdp, d: int = 50) -> None:
    L = laplacian(rlcore.ground_truth_graph(mdp))
    ours, phi = best_of(lambda: compute_features(mdp, FeatureSpec.of("pvf", d)), 2)
    ref, (vals, vecs) = best_of(lambda: bare_eigsh(L, d), 2)
    # Same subspace below the last spectral gap inside the d returned.
    vals = np.sort(vals)
    gap = int(np.flatnonzero(np.diff(vals) > 1e-8)[-1]) + 1
    order = np.argsort(bare_eigsh(L, d)[0])
    ref_vecs = vecs[:, order][:, :gap]
    overlap = np.linalg.svd(phi[:, :gap].T @ ref_vecs, compute_uv=False).min()
    print(f"PVF d={d} on {name} ({mdp.n_states} states): ours {ours:.3f} s, bare eigsh {ref:.3f} s, "
          f"ratio {ours / ref:.2f} [target <= 1.5]; subspace cosines >= {overlap:.6f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dense", action="store_true", help="also a dense eigh of the open maze (minutes)")
    parser.add_argument("--quick", action="store_true", help="tiny sizes, seconds (CI)")
    args = parser.parse_args()
    side, d, maze, big_side = (20, 10, "two-room", 40) if args.quick else (100, 50, "three-room", 316)
    slider_rerun([4, 8] if args.quick else [12, 20, 35, 50])
    open_maze = rlcore.maze_to_mdp(rlcore.open_grid_maze(side, side), rlcore.GridDynamics())
    t, _ = best_of(lambda: compute_features(open_maze, FeatureSpec.of("pvf", d)), 2)
    print(f"PVF d={d} on a {side}x{side} open maze: {t:.3f} s [target < 1 s]")
    if args.dense:
        L = laplacian(rlcore.ground_truth_graph(open_maze)).toarray()
        t0 = time.perf_counter()
        np.linalg.eigh(L)
        dense_t = time.perf_counter() - t0
        print(f"  dense eigh of the same Laplacian: {dense_t:.1f} s (ratio {dense_t / t:.0f}x)")
    compare_with_eigsh(maze, rlcore.load_env(maze), d)
    big = rlcore.maze_to_mdp(rlcore.open_grid_maze(big_side, big_side), rlcore.GridDynamics())
    compare_with_eigsh(f"{big_side}x{big_side} open grid", big, d)


if __name__ == "__main__":
    main()
