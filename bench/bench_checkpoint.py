"""Cost of the deep runner's checkpoints (issue 26): the data format against the pickle it replaced.

For a full run's state (fig6.8's: 5 seeds x 2 step sizes, QET(lambda), whose expected-trace
matrix grows with |A|^2; one game per line) prints the file's size, the seconds to save it
(:func:`rlcore.deep.runner.save_checkpoint`: ``np.savez`` into a new temporary file, fsync,
rename) and to read it back with every check (:func:`rlcore.deep.runner._load_checkpoint`,
``jax.eval_shape`` of the settings included), beside ``pickle.dumps`` / ``pickle.loads`` of the
same state in memory (the old format's serialisation, without the disk; no file is unpickled).  A run saves once per chunk of 50
bins (50,000 frames at fig6.8's ``--bin 1000``).  Best of ``--repeats``; the machine is shared.

    python bench/bench_checkpoint.py [--games breakout seaquest] [--repeats 3] [--quick]

``--quick``: one game, 2 seeds x 1 step size, 5 bins, once (tests/test_bench_quick.py).
"""

from __future__ import annotations

import argparse
import pickle
import sys
import tempfile
from dataclasses import asdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

try:
    import jax  # noqa: E402
    import jax.numpy as jnp  # noqa: E402
except ImportError:
    print("skipped: the deep stack is not installed (JAX); pip install -r requirements-deep.txt")
    raise SystemExit(0)
import numpy as np  # noqa: E402

from rlcore.deep import runner  # noqa: E402
from rlcore.deep.config import algo_config  # noqa: E402
from bench_deep import best_time as best  # noqa: E402  (best of a few timed calls)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--games", nargs="+", default=["breakout", "seaquest"])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="one game, 2 seeds, 1 step size, 5 bins, once")
    args = parser.parse_args()
    lrs, seeds, bin_frames, bins = [3e-4, 1e-3], list(range(5)), 1000, 50
    if args.quick:
        args.games, args.repeats, lrs, seeds, bins = args.games[:1], 1, lrs[:1], [0, 1], 5
    print(f"{'game':<15} {'MB':>7} {'save s':>8} {'read s':>8} {'dumps s':>12} {'loads s':>12}")
    for game in args.games:
        cfg = algo_config("qet", game)
        carry = runner.init_runs(cfg, len(lrs), jnp.asarray(seeds))
        jax.block_until_ready(carry)
        curves = runner.Curves(np.zeros((len(seeds), len(lrs), bins)), np.zeros((len(seeds), len(lrs), bins)),
                               bin_frames)
        carry = carry._replace(frames=jnp.full_like(carry.frames, bins * bin_frames))
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "run.npz"
            save = best(lambda: runner.save_checkpoint(path, cfg, lrs, seeds, bin_frames, carry, curves), args.repeats)
            read = best(lambda: jax.block_until_ready(runner._load_checkpoint(path, cfg, lrs, seeds, bin_frames)[0]),
                        args.repeats)
            state = {"config": asdict(cfg), "lrs": lrs, "seeds": seeds, "bin_frames": bin_frames,
                     "carry": jax.tree.map(np.asarray, carry), "returns": curves.returns, "episodes": curves.episodes}

            blob = pickle.dumps(state)
            p_save = best(lambda: pickle.dumps(state), args.repeats)
            p_read = best(lambda: jax.block_until_ready(jax.tree.map(jnp.asarray, pickle.loads(blob)["carry"])),
                          args.repeats)
            size = path.stat().st_size / 1e6
        print(f"{game:<15} {size:>7.1f} {save:>8.3f} {read:>8.3f} {p_save:>12.3f} {p_read:>12.3f}")


if __name__ == "__main__":
    main()
