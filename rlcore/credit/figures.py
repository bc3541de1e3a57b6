"""The Credit page's figures of the three learners: the animation with the true V beside them, and the
error panel (Fig 6.1-6.2; :mod:`rlcore.credit.error_curves`).

The animation is :func:`rlcore.plots.animated_state_maps` with a fourth, still map, the true values
``V_pi``, on the learners' colour scale, and without plotly's own buttons and slider: the app's
player (appkit/chart.js) steps and plays its frames in the browser, at the speed chosen there,
without a rerun.  The scale spans every learner's values in every frame *and* the true V, so a
learner that overshoots (a maze's TD(λ) reaching 150 where V is at most 54) is shown as brighter
than any true value, never clipped; :func:`value_range` says how far each overshoots.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from .. import plots
from ..mdp import FiniteMDP
from .error_curves import Z_BAND, ErrorCurves, verdict

go = lazy.module("plotly.graph_objects")
make_subplots = lazy.function("plotly.subplots", "make_subplots")

TRUE_TITLE = "true V (random policy)"
#: The player's label of a frame where a reward arrived.
REWARD_MARK = "★"


def value_range(frames) -> tuple[float, float]:
    """The animation's one colour range: ``min(0, lowest learned or true value)`` to the highest of
    them (over every frame and the true V): no value is clipped."""
    values = np.asarray(frames.values)
    true = np.asarray(frames.true_values, float)
    return (min(0.0, float(values.min()), float(true.min())), max(float(values.max()), float(true.max())))


def frame_labels(frames) -> list[str]:
    """Each frame's label, as the player and the exports show it: ``"ep 3 · t 12"`` (steps view) or
    ``"episode 3"``, with :data:`REWARD_MARK` where a reward arrived."""
    from ..figure_files import animation_labels

    return [(f"{REWARD_MARK} " if m else "") + label for label, m in zip(animation_labels(frames), frames.marked)]


def opening_frame(frames) -> int:
    """The frame the animation opens on: the first reward's (steps view), the last episode's otherwise."""
    return int(np.argmax(frames.marked)) if frames.view == "steps" else len(frames.t) - 1


def animation_figure(mdp: FiniteMDP, frames, kinds: np.ndarray | None = None, height: int = 400) -> go.Figure:
    """The three learners' value maps animated over ``frames`` and the true V as a fourth map.

    The figure's ``layout.meta["player"]`` tells appkit/chart.js the frames' labels and the frame to
    open on; the learners' value and path traces are the ones the frames update.
    """
    n_frames, n_learners, _ = frames.values.shape
    true = np.broadcast_to(np.asarray(frames.true_values, np.float32), (n_frames, 1, mdp.n_states))
    values = np.concatenate([np.asarray(frames.values, np.float32), true], axis=1)
    labels = frame_labels(frames)
    paths = [frames.trajectory(f) for f in range(n_frames)] if frames.view == "steps" else None
    start = opening_frame(frames)
    fig = plots.animated_state_maps(mdp, values, list(frames.labels) + [TRUE_TITLE], labels, paths=paths,
                                    marked=np.flatnonzero(frames.marked), zrange=value_range(frames),
                                    kinds=kinds, height=height, start=start)
    out = fig.to_dict()
    per_panel = len(out["data"]) // (n_learners + 1)
    true_path = out["data"][n_learners * per_panel + per_panel - 1]
    true_path["x"], true_path["y"] = [], []                     # the agent walks on the learners' maps
    moving = [p * per_panel for p in range(n_learners)] + [p * per_panel + per_panel - 1 for p in range(n_learners)]
    panels = n_learners + 1
    for frame in out["frames"]:                                  # the still map leaves the frames
        z, xy = frame["data"][:panels], frame["data"][panels:]
        frame["data"] = z[:n_learners] + xy[:n_learners]
        frame["traces"] = moving
        frame.pop("layout", None)                               # the player shows the label
    layout = out["layout"]
    layout.pop("updatemenus", None)
    layout.pop("sliders", None)
    layout["title"] = {"text": ""}
    layout["margin"] = dict(l=10, r=10, t=40, b=40)
    layout["meta"] = {"player": {"labels": labels, "start": start, "n": n_frames}}
    return plots.FramedFigure(go.Figure({"data": out["data"], "layout": layout}, skip_invalid=True), out["frames"])


ERROR_COLOURS = {0: plots.PALETTE[2], 1: plots.PALETTE[1], 2: plots.PALETTE[0]}


def error_figure(curves: ErrorCurves, height: int = 520) -> go.Figure:
    """RMSE against episodes (mean over the seeds) of the three learners, and below it the paired
    differences ET − TD(λ) and ET − TD(0) with their bands (± :data:`Z_BAND` s.e. of the paired
    difference, the band the page's verdict reads) and the line at 0."""
    k = np.arange(1, curves.n_episodes + 1)
    mean = curves.mean()
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, vertical_spacing=0.08, row_heights=[0.55, 0.45],
                        subplot_titles=(f"RMSE to the true V, {len(curves.seeds)} seeds",
                                        f"ET − other, paired, ± {Z_BAND:g} s.e."))
    for learner in range(3):
        fig.add_trace(go.Scatter(x=k, y=mean[learner], mode="lines", name=curves.labels[learner],
                                 line=dict(color=ERROR_COLOURS[learner], width=2)), row=1, col=1)
    for other, dash in ((1, "solid"), (0, "dot")):
        d, se = curves.difference(2, other)
        colour = ERROR_COLOURS[other]
        name = f"{curves.labels[2]} − {curves.labels[other]}"
        fig.add_trace(go.Scatter(x=np.r_[k, k[::-1]], y=np.r_[d + Z_BAND * se, (d - Z_BAND * se)[::-1]],
                                 fill="toself", fillcolor="rgba({},{},{},0.2)".format(*plots.hex_rgb(colour)),
                                 line=dict(width=0),
                                 hoverinfo="skip", showlegend=False, name=f"{name} band"), row=2, col=1)
        word = verdict(float(d[-1]), float(se[-1]))
        fig.add_trace(go.Scatter(x=k, y=d, mode="lines", name=f"{name}: {word}",
                                 line=dict(color=colour, width=2, dash=dash)), row=2, col=1)
    fig.add_hline(y=0, line=dict(color="#888888", width=1), row=2, col=1)
    fig.update_xaxes(title_text="episode", row=2, col=1)
    fig.update_yaxes(title_text="RMSE", rangemode="tozero", row=1, col=1)
    fig.update_yaxes(title_text="ET − other", row=2, col=1)
    fig.update_layout(height=height, margin=dict(l=10, r=10, t=40, b=10),
                      legend=dict(orientation="h", y=-0.12, yanchor="top", x=0, xanchor="left"))
    return fig
