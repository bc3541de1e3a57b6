"""Exports: time of one PNG / SVG of a figure (Chromium's first start, then a warm browser),
the CSV of its data and the credit animation's GIF.
Run from the repository root: python bench/bench_export.py"""

import sys
import time
from pathlib import Path
from statistics import median

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import rlcore  # noqa: E402
from rlcore import export, plots  # noqa: E402


def timed(fn, repeats: int = 1):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return median(times), out


def main() -> None:
    print(f"Chromium: {export.chromium_path()}")
    for preset in ("four-room", "three-room"):
        mdp = rlcore.load_env(preset)
        v = rlcore.state_values(mdp, "optimal")
        maze = rlcore.PRESETS[preset].maze
        fig = plots.state_map(mdp, v, "Optimal V*", kinds=rlcore.cell_kinds(maze()) if maze else None,
                              policy=rlcore.greedy_policy(mdp, v), scale="log")
        if preset == "four-room":
            cold, _ = timed(lambda: export.figure_image(fig, "png"))
            print(f"{preset:>12} ({mdp.n_states} states): first PNG 1600x900, Chromium's start included: {cold:.2f} s")
        for fmt, scale in (("png", 1.0), ("png", 2.0), ("svg", 1.0)):
            t, data = timed(lambda: export.figure_image(fig, fmt, scale=scale), repeats=3)
            print(f"{preset:>12} ({mdp.n_states} states): {fmt} x{scale:g}, warm browser: {t * 1000:.0f} ms "
                  f"(median of 3), {len(data) / 1000:.0f} kB")
        t, text = timed(lambda: export.figure_csv(fig), repeats=5)
        print(f"{preset:>12}: CSV of the figure's traces {t * 1000:.1f} ms, {len(text) / 1000:.0f} kB")
    world = rlcore.load_env("open-world")
    for view, kw in (("episodes", {}), ("steps", dict(window=(0, 19)))):
        frames = rlcore.animation_frames(world, n_episodes=100, seed=0, view=view, **kw)
        t, gif = timed(lambda: export.animation_gif(frames, world.grid_shape, world.coords), repeats=3)
        n = frames.values.shape[0]
        print(f"open world, {view} view: GIF of {n} frames {t:.2f} s ({t / n * 1000:.1f} ms a frame), "
              f"{len(gif) / 1e6:.2f} MB")


if __name__ == "__main__":
    main()
