"""Exports: time of one PNG / SVG of a figure (Chromium's first start, then a warm browser),
the CSV of its data and the credit animation's GIF.
Run from the repository root: python bench/bench_export.py [--quick]

``--quick``: two-room-small only, one run of each, a GIF of 5 episodes (CI)."""

import argparse
import sys
import time
from pathlib import Path
from statistics import median

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import rlcore  # noqa: E402
from rlcore import figure_files, plots  # noqa: E402


def timed(fn, repeats: int = 1):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return median(times), out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="two-room-small, one run of each (CI)")
    quick = parser.parse_args().quick
    presets, first, episodes, window = (("two-room-small",), "two-room-small", 5, (0, 4)) if quick else (
        ("four-room", "three-room"), "four-room", 100, (0, 19))
    runs = 1 if quick else None                 # None: each measurement's own number of runs
    print(f"Chromium: {figure_files.chromium_path()}")
    for preset in presets:
        mdp = rlcore.load_env(preset)
        v = rlcore.state_values(mdp, "optimal")
        maze = rlcore.PRESETS[preset].maze
        fig = plots.state_map(mdp, v, "Optimal V*", kinds=rlcore.cell_kinds(maze()) if maze else None,
                              policy=rlcore.greedy_policy(mdp, v), scale="log")
        if preset == first:
            cold, _ = timed(lambda: figure_files.figure_image(fig, "png"))
            print(f"{preset:>12} ({mdp.n_states} states): first PNG 1600x900, Chromium's start included: {cold:.2f} s")
        for fmt, scale in (("png", 1.0), ("png", 2.0), ("svg", 1.0)):
            t, data = timed(lambda: figure_files.figure_image(fig, fmt, scale=scale), repeats=runs or 3)
            print(f"{preset:>12} ({mdp.n_states} states): {fmt} x{scale:g}, warm browser: {t * 1000:.0f} ms "
                  f"(median of {runs or 3}), {len(data) / 1000:.0f} kB")
        t, text = timed(lambda: figure_files.figure_csv(fig), repeats=runs or 5)
        print(f"{preset:>12}: CSV of the figure's traces {t * 1000:.1f} ms, {len(text) / 1000:.0f} kB")
    world = rlcore.load_env("open-world")
    for view, kw in (("episodes", {}), ("steps", dict(window=window))):
        frames = rlcore.animation_frames(world, n_episodes=episodes, seed=0, view=view, **kw)
        t, gif = timed(lambda: figure_files.animation_gif(frames, world.grid_shape, world.coords), repeats=runs or 3)
        n = frames.values.shape[0]
        print(f"open world, {view} view: GIF of {n} frames {t:.2f} s ({t / n * 1000:.1f} ms a frame), "
              f"{len(gif) / 1e6:.2f} MB")


if __name__ == "__main__":
    main()
