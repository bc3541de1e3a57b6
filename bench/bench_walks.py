"""Benchmark: our node2vec walks and node2vec end to end against PecanPy 2.0.9 (+ gensim).

Run: ``/work/.venv/bin/python bench/bench_walks.py [--small | --end-to-end | --quick] [--repeats N]``.

PecanPy pins numpy < 2, so it lives in its own virtual environment (never in
requirements.txt)::

    python3 -m venv /work/bench-venv
    /work/bench-venv/bin/pip install pecanpy==2.0.9 gensim

(or set ``PECANPY_PYTHON`` to another interpreter that has it).  This script runs PecanPy
there through a subprocess, on an edge list it writes to a temporary directory.

Figures printed:

1. Walks on open grids of ~5,000 and ~100,000 cells (ground-truth graph, p = 1, q = 4):
   warm steps/s of ours and of PecanPy SparseOTF with 2 workers (its numba kernel on a
   prepared graph, and its ``simulate_walks``, which also maps indices to node names),
   PecanPy's first-call time (numba compilation included), our start-up time (import of
   ``rlcore.walks`` in a fresh interpreter, graph preparation, first call) and the ratio.
   A step is one transition: a walk of L nodes makes L - 1 steps; PecanPy's
   ``walk_length`` counts steps, ours nodes, so PecanPy gets L - 1.
2. node2vec end to end (walks + skip-gram; 10 walks x 80 nodes, d = 64, window 10, one
   epoch, 5 negatives, p = 1, q = 4) on the 100x50 three-room: ours with the gensim engine (one
   gensim worker, deterministic; the pieces, then ``compute_features``) vs PecanPy + gensim with 1
   and with 2 workers, ``--repeats`` runs each; then the same spec with node2vec's default engine
   (the count-based one, ``engine="counts"``) and NetMF (its exact matrix).  Wall and CPU seconds
   of each, and the default engine's time over PecanPy + gensim's (1 worker), run by run.
3. node2vec and struc2vec on four-room at their default settings.

The machine's 2 cores are shared with other sessions: run twice and compare.

``--small``: parts 1 (the 5,000-cell grid) and 3 only.  ``--quick``: all three parts at tiny sizes
(a 10 x 20 grid, two-room-small, one run): seconds, the script's check in CI.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from rlcore.environments import load_env, open_grid_maze  # noqa: E402
from rlcore.graphs import ground_truth_graph  # noqa: E402
from rlcore.maze import maze_to_mdp  # noqa: E402
from rlcore.representations import FeatureSpec, compute_features  # noqa: E402
from rlcore.skipgram import skipgram_embedding  # noqa: E402
from rlcore.walks import WalkGraph, node2vec_walks  # noqa: E402

PECANPY_PYTHON = os.environ.get("PECANPY_PYTHON", "/work/bench-venv/bin/python")
P, Q = 1.0, 4.0

# Runs inside the PecanPy venv: argv = edge file, mode, p, q, num_walks, steps, [dim window epochs repeats].
PECANPY_SCRIPT = r"""
import json, sys, time
import numpy as np
from numba_progress import ProgressBar
from pecanpy.pecanpy import SparseOTF

path, mode = sys.argv[1], sys.argv[2]
p, q, num_walks, steps = float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6])
out = {}
t = time.perf_counter()
g = SparseOTF(p=p, q=q, workers=2, verbose=False, extend=False, random_state=0)
g.read_edg(path, weighted=True, directed=False)
out["load_s"] = time.perf_counter() - t

def kernel():
    # simulate_walks without the final index -> name mapping, on a compiled move_forward.
    g._preprocess_transition_probs()
    starts = np.concatenate([np.arange(g.num_nodes, dtype=np.uint32)] * num_walks)
    with ProgressBar(total=starts.size, disable=True) as progress:
        return g._random_walks(starts.size, steps, 0, starts, has_nbrs, move_forward, progress)

if mode == "walks":
    t = time.perf_counter(); walks = g.simulate_walks(num_walks, steps); out["first_call_s"] = time.perf_counter() - t
    out["simulate_walks_s"] = []
    for _ in range(2):
        t = time.perf_counter(); g.simulate_walks(num_walks, steps); out["simulate_walks_s"].append(time.perf_counter() - t)
    move_forward, has_nbrs = g.get_move_forward(), g.get_has_nbrs()
    kernel()
    out["kernel_s"] = []
    for _ in range(2):
        t = time.perf_counter(); kernel(); out["kernel_s"].append(time.perf_counter() - t)
    out["walks"] = len(walks)
else:
    from gensim.models import Word2Vec
    dim, window, epochs, repeats = int(sys.argv[7]), int(sys.argv[8]), int(sys.argv[9]), int(sys.argv[10])
    for run in range(repeats):
        t, c = time.perf_counter(), time.process_time(); walks = g.simulate_walks(num_walks, steps)
        out[f"{run}_walks_s"], out[f"{run}_walks_cpu"] = time.perf_counter() - t, time.process_time() - c
        for workers in (1, 2):
            t, c = time.perf_counter(), time.process_time()
            Word2Vec(walks, vector_size=dim, window=window, min_count=0, sg=1, workers=workers, epochs=epochs, seed=0)
            out[f"{run}_w2v_{workers}w_s"], out[f"{run}_w2v_{workers}w_cpu"] = time.perf_counter() - t, time.process_time() - c
print(json.dumps(out))
"""


def grid_graph(rows: int, cols: int):
    return ground_truth_graph(maze_to_mdp(open_grid_maze(rows, cols)))


def write_edges(W, path: Path) -> None:
    upper = W.tocoo()
    keep = upper.row < upper.col
    np.savetxt(path, np.column_stack([upper.row[keep], upper.col[keep], upper.data[keep]]),
               fmt=["%d", "%d", "%.6g"], delimiter="\t")


def run_pecanpy(W, *args) -> dict | None:
    if not Path(PECANPY_PYTHON).exists():
        print(f"  (PecanPy interpreter {PECANPY_PYTHON} not found: see the docstring)")
        return None
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "graph.edg"
        write_edges(W, path)
        env = dict(os.environ, NUMBA_NUM_THREADS="2")
        res = subprocess.run([PECANPY_PYTHON, "-c", PECANPY_SCRIPT, str(path), *map(str, args)],
                             capture_output=True, text=True, env=env)
    if res.returncode != 0:
        print("  PecanPy failed:", res.stderr.strip().splitlines()[-1:])
        return None
    return json.loads(res.stdout.strip().splitlines()[-1])


def import_time(module: str) -> float:
    code = f"import time; t = time.perf_counter(); import {module}; print(time.perf_counter() - t)"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    return float(res.stdout)


def bench_walks(rows: int, cols: int, num_walks: int, length: int) -> None:
    W = grid_graph(rows, cols)
    n = W.shape[0]
    steps = num_walks * n * (length - 1)
    print(f"\n== walks: {rows}x{cols} open grid, {n} states, {num_walks} walks x {length} nodes, "
          f"p = {P}, q = {Q}: {steps / 1e6:.2f} M steps")
    t = time.perf_counter()
    graph = WalkGraph.from_adjacency(W)
    prep = time.perf_counter() - t
    t = time.perf_counter()
    node2vec_walks(graph, num_walks, length, P, Q, np.random.default_rng(0))
    first = time.perf_counter() - t
    warm = []
    for seed in (1, 2):
        t = time.perf_counter()
        node2vec_walks(graph, num_walks, length, P, Q, np.random.default_rng(seed))
        warm.append(time.perf_counter() - t)
    ours = steps / min(warm)
    print(f"  ours: start-up {import_time('rlcore.walks'):.2f} s import of rlcore.walks (numpy + scipy.sparse "
          f"alone: {import_time('scipy.sparse'):.2f} s) + {prep:.3f} s graph prep + "
          f"{first:.2f} s first call (transition table included); warm {min(warm):.3f} s "
          f"= {ours / 1e6:.2f} M steps/s (runs {', '.join(f'{w:.3f}' for w in warm)} s)")
    pec = run_pecanpy(W, "walks", P, Q, num_walks, length - 1)
    if pec:
        kernel = steps / min(pec["kernel_s"])
        sim = steps / min(pec["simulate_walks_s"])
        print(f"  PecanPy SparseOTF (2 workers): first call {pec['first_call_s']:.2f} s (compile included; "
              f"edge-list load {pec['load_s']:.2f} s); warm kernel {kernel / 1e6:.2f} M steps/s, "
              f"warm simulate_walks {sim / 1e6:.2f} M steps/s")
        print(f"  ratio ours / PecanPy: {ours / kernel:.1f}x its kernel, {ours / sim:.1f}x its simulate_walks")


def timed(fn, *args, **kwargs):
    """``(result, wall seconds, CPU seconds of this process)``: CPU time is less at the mercy of
    other sessions on the shared cores than wall time (every engine timed here is single-threaded)."""
    wall, cpu = time.perf_counter(), time.process_time()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - wall, time.process_time() - cpu


def bench_end_to_end(num_walks: int = 10, length: int = 80, dim: int = 64, window: int = 10,
                     epochs: int = 1, negative: int = 5, repeats: int = 2, maze: str = "three-room") -> None:
    mdp = load_env(maze)
    W = ground_truth_graph(mdp)
    print(f"\n== node2vec end to end: {maze} ({mdp.n_states} states), {num_walks} walks x {length}, "
          f"d = {dim}, window {window}, {epochs} epoch, p = {P}, q = {Q}  (wall s / CPU s)")
    settings = dict(p=P, q=Q, num_walks=num_walks, walk_length=length, window=window, negative=negative)
    spec = FeatureSpec.of("node2vec", dim, 0, engine="gensim", epochs=epochs, **settings)
    print(f"  load average before: {os.getloadavg()[0]:.1f}")
    for run in range(repeats):
        rng = np.random.default_rng(0)
        walks, tw, cw = timed(node2vec_walks, W, num_walks, length, P, Q, rng)
        _, ts, cs = timed(skipgram_embedding, walks, mdp.n_states, dim, window, epochs, negative, rng)
        _, tf, cf = timed(compute_features, mdp, spec)
        print(f"  ours, gensim engine (run {run + 1}): walks {tw:.2f} / {cw:.2f} + skip-gram {ts:.2f} / {cs:.2f} "
              f"= {tw + ts:.2f} / {cw + cs:.2f}; compute_features {tf:.2f} / {cf:.2f}")
    # The same walks and window trained by the default (count-based) engine, then NetMF (the exact
    # matrix it factorises).
    default = FeatureSpec.of("node2vec", dim, 0, **settings)
    others = ((f"node2vec, default engine '{default.kwargs['engine']}' ({default.kwargs['steps']} steps)", default),
              ("netmf", FeatureSpec.of("netmf", dim, 0, p=P, q=Q, walk_length=length, window=window,
                                       negative=negative)))
    default_times = []
    for name, other in others:
        for run in range(repeats):
            _, tf, cf = timed(compute_features, mdp, other)
            print(f"  {name} (run {run + 1}): compute_features {tf:.2f} / {cf:.2f}")
            if other is default:
                default_times.append((tf, cf))
    print(f"  load average after ours: {os.getloadavg()[0]:.1f}")
    pec = run_pecanpy(W, "embed", P, Q, num_walks, length - 1, dim, window, epochs, repeats)
    if pec:
        for run in range(repeats):
            w, cw = pec[f"{run}_walks_s"], pec[f"{run}_walks_cpu"]
            g, cg = pec[f"{run}_w2v_1w_s"], pec[f"{run}_w2v_1w_cpu"]
            print(f"  PecanPy + gensim (run {run + 1}): walks {w:.2f} / {cw:.2f} (2 workers) + Word2Vec 1 worker "
                  f"{g:.2f} / {cg:.2f} = {w + g:.2f} / {cw + cg:.2f}; with 2 workers {w + pec[f'{run}_w2v_2w_s']:.2f} wall")
            tf, cf = default_times[run]
            print(f"  node2vec (default engine) / PecanPy + gensim (run {run + 1}): {tf / (w + g):.2f}x wall, "
                  f"{cf / (cw + cg):.2f}x CPU")
        print(f"  load average after PecanPy: {os.getloadavg()[0]:.1f}")


def bench_four_room(maze: str = "four-room") -> None:
    mdp = load_env(maze)
    print(f"\n== {maze} ({mdp.n_states} states) at default settings, d = {mdp.n_states // 2}")
    for method in ("node2vec", "struc2vec"):
        times = []
        for seed in (0, 1):
            t = time.perf_counter()
            compute_features(mdp, FeatureSpec.of(method, mdp.n_states // 2, seed))
            times.append(time.perf_counter() - t)
        print(f"  {method}: {', '.join(f'{x:.2f}' for x in times)} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--small", action="store_true", help="only the 5,000-cell grid and four-room")
    parser.add_argument("--end-to-end", action="store_true", help="only the three-room end to end")
    parser.add_argument("--repeats", type=int, default=2, help="runs of each end-to-end case")
    parser.add_argument("--quick", action="store_true", help="every part at tiny sizes, seconds (CI)")
    args = parser.parse_args()
    if args.quick:
        bench_walks(10, 20, 2, 10)
        bench_end_to_end(num_walks=2, length=10, dim=4, window=3, repeats=1, maze="two-room-small")
        bench_four_room("two-room-small")
        return
    if args.end_to_end:
        bench_end_to_end(repeats=args.repeats)
        return
    bench_walks(50, 100, 10, 80)
    if not args.small:
        bench_walks(250, 400, 1, 80)
        bench_end_to_end(repeats=args.repeats)
    bench_four_room()


if __name__ == "__main__":
    main()
