"""Chapter 6 studies: TD(lambda) against expected traces ET(lambda) (Fig 6.1, 6.2, 6.4-6.6)
and a small control analogue of the Atari Fig 6.7-6.8 (Q(lambda) vs QET(lambda)).

Every run uses the learners of :mod:`rlcore.credit`; sweeps are vectorised over seeds
and hyperparameters inside one task and spread over environments with
:func:`rlcore.sweep.run_sweep`.  Seeds derive from the study's root seed
(:func:`rlcore.studies._common.run_seeds`); within a seed every learner and
hyperparameter sees the same episodes.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..credit.animation import sample_episodes
from ..credit.learners import STEP_SIZES
# The multi-chain sweep tasks live in a module the sweep's workers import cheaply.
from ..credit.sweeps import EXPONENTS, LAMBDAS, multichain_sweep, multichain_sweep_cost
from ..credit import (
    ControlConfig, animation_frames, constant, et, multichain_features, per_episode, per_visit,
    run_control, run_prediction, sparse_from_dense, td,
)
from ..environments import load_env, multichain_mdp, open_world_mdp
from ..solvers import optimal_values, policy_evaluation
from ..sweep import run_sweep
from . import Study, register_study
from ._common import run_seeds

go = lazy.module("plotly.graph_objects")
make_subplots = lazy.function("plotly.subplots", "make_subplots")

LINEAR_ALPHAS = (0.01, 0.03, 0.1)
COLORS = {"TD": "#1f77b4", "ET": "#ff7f0e", "TD(0)": "#2ca02c", "ET, beta = 1/n": "#d62728"}
#: Line style of each step-size reading (Fig 6.4-6.6 show both).
DASHES = {"per-step": "solid", "per-weight": "dash"}
#: Seeds of the full multi-chain runs (the thesis uses 10; 30 make the standard errors
#: small next to the differences between the readings).
MULTICHAIN_SEEDS = 30


def _stderr(x: np.ndarray, axis: int) -> np.ndarray:
    """Standard error over ``axis``; 0 where a diverged run (inf) makes it undefined."""
    n = x.shape[axis]
    if n < 2:
        return np.zeros(np.delete(x.shape, axis))
    with np.errstate(invalid="ignore"):
        err = x.std(axis=axis, ddof=1) / np.sqrt(n)
    return np.where(np.isfinite(err), err, 0.0)


# -- Fig 6.1 and 6.2: the open world ------------------------------------------------

def _open_world_maps(n_episodes: int, seed: int, lam: float = 0.9) -> dict:
    """Values of TD(0), TD(lambda), ET(lambda) at the end of every episode on the open world
    (one frame per episode: ``frames.values[e - 1]`` after episode ``e``); the rewarded episodes."""
    mdp = open_world_mdp()
    frames = animation_frames(mdp, n_episodes, seed, lam=lam, max_frames=n_episodes, within_budget=False)
    size = mdp.grid_shape[0]
    grid = lambda v: np.asarray(v[: size * size], float).reshape(size, size)
    return {"frames": frames, "rewarded": frames.reward_episodes, "grid": grid, "mdp": mdp}


def _first_reward_maps(mdp, seed: int, n_episodes: int = 200) -> dict | None:
    """Values of TD(0), TD(0.9), ET(0.9) just after the first positive reward of one seed."""
    streams = sample_episodes(mdp, n_episodes, seed)
    active = streams.active[0]
    positive = np.flatnonzero(active & (streams.r[0] > 0))
    if positive.size == 0:
        return None
    t = int(positive[0])
    episode = int(streams.episode[0, t])
    frames = animation_frames(mdp, n_episodes, seed, lam=0.9, view="steps", window=(episode, episode), stride=1,
                              max_frames=int(active.sum()), within_budget=False)
    values = frames.values[int(np.searchsorted(frames.t, t))]
    this_episode = np.flatnonzero(active & (streams.episode[0] == episode))
    on_path = np.zeros(mdp.n_states, bool)
    on_path[streams.s[0, this_episode[0]:t + 1].astype(int)] = True
    on_path[int(streams.s_next[0, t])] = True
    cells = mdp.n_states - 1                                   # the end state is not a cell
    updated = (np.abs(values) > 1e-12)[:, :cells]
    size = mdp.grid_shape[0]
    return {
        "episode": episode + 1, "labels": frames.labels,
        "maps": [v[:cells].reshape(size, size).tolist() for v in values],
        "updated": updated.sum(axis=1).tolist(),
        "off_trajectory": (updated & ~on_path[:cells]).sum(axis=1).tolist(),
        "trajectory_length": int(on_path[:cells].sum()),
        "visited_before": int(np.unique(streams.s[0, :this_episode[0]]).size),
    }


def _fig61_run(quick: bool, seed: int) -> dict:
    """Over several seeds (the first reward can come in episode 1, leaving no earlier
    episodes to credit); the map shown is that of the first seed, in seed order, whose
    first positive reward follows at least one unrewarded episode."""
    mdp = open_world_mdp()
    runs = [_first_reward_maps(mdp, s) for s in run_seeds(seed, 5 if quick else 20)]
    runs = [r for r in runs if r is not None]
    shown = next((i for i, r in enumerate(runs) if r["episode"] > 1), 0)
    later = [r for r in runs if r["episode"] > 1]
    return {
        "labels": runs[0]["labels"], "shown_run": shown, **{k: runs[shown][k] for k in ("episode", "maps")},
        "first_reward_episodes": [r["episode"] for r in runs],
        "updated": [r["updated"] for r in runs], "off_trajectory": [r["off_trajectory"] for r in runs],
        "trajectory_length": [r["trajectory_length"] for r in runs],
        "visited_before": [r["visited_before"] for r in runs],
        "et_credits_earlier_episodes": sum(r["off_trajectory"][2] > 0 for r in later), "runs_with_earlier": len(later),
    }


def _heatmap_row(fig, maps, labels, row, zmax):
    for j, (m, label) in enumerate(zip(maps, labels)):
        fig.add_trace(go.Heatmap(z=m, zmin=0, zmax=zmax, colorscale="Viridis", showscale=j == 2 and row == 1,
                                 name=label), row=row, col=j + 1)
        fig.update_yaxes(autorange="reversed", showticklabels=False, row=row, col=j + 1)
        fig.update_xaxes(showticklabels=False, row=row, col=j + 1)


def _fig61_figure(data: dict):
    fig = make_subplots(rows=1, cols=3, subplot_titles=data["labels"])
    _heatmap_row(fig, data["maps"], data["labels"], 1, max(0.2, max(np.max(m) for m in data["maps"])))
    fig.update_layout(title=f"Open world: values after the first positive reward (episode {data['episode']})")
    return fig


def _fig61_summary(data: dict) -> str:
    off = np.array(data["off_trajectory"])
    return (f"first reward in episodes {data['first_reward_episodes']}; TD(0) updated "
            f"{sorted(set(u[0] for u in data['updated']))} state(s), TD(lambda) only its trajectory "
            f"(off-trajectory max {off[:, 1].max()}); ET(lambda) also credited earlier episodes' states in "
            f"{data['et_credits_earlier_episodes']}/{data['runs_with_earlier']} runs that had any "
            f"(mean {off[:, 2].mean():.1f} off-trajectory states)")


def _fig62_run(quick: bool, seed: int) -> dict:
    """Snapshots after the second positive reward and after 100, 1000 (and 10,000)
    episodes - the thesis's "roughly 20, 200 and 2000 rewards" - with the reward count."""
    n_episodes = 1000 if quick else 10_000
    ow = _open_world_maps(n_episodes, seed)
    frames, rewarded = ow["frames"], ow["rewarded"]
    points = ([int(rewarded[1]) + 1] if rewarded.size >= 2 else []) + [e for e in (100, 1000, 10_000) if e <= n_episodes]
    snapshots = [{"episode": e, "rewards": int(np.sum(rewarded < e)),
                  "maps": [ow["grid"](v).tolist() for v in frames.values[e - 1]]} for e in points]
    n_seeds = 3 if quick else 30
    seeds = run_seeds(seed, n_seeds)
    alpha = per_episode()
    # Two readings of ET's beta: the text's alpha = beta = 1/sqrt(k) (the default), and
    # beta = n_t(s)^-1, which makes z(s) the empirical mean of Proposition 2.
    configs = [td(0.0, alpha), td(0.9, alpha), et(0.9, alpha), et(0.9, alpha, beta=per_visit(1.0))]
    res = run_prediction(ow["mdp"], configs, seeds, n_episodes, record_curves=True)
    curves = res.by_config(res.curves)
    at = np.array([e for e in (10, 30, 100, 300, 1000, 3000, 10_000) if e <= n_episodes]) - 1
    # Paired (same episodes) ET - TD(0.9) under each beta.
    paired = [curves[i][:, at] - curves[1][:, at] for i in (2, 3)]
    return {
        "labels": frames.labels, "curve_labels": [c.label for c in configs[:3]] + ["ET(0.9), beta = 1/n"],
        "snapshots": snapshots, "true_map": ow["grid"](frames.true_values).tolist(),
        "checkpoints": (at + 1).tolist(),
        "rmse": curves.mean(axis=1)[:, at].tolist(),
        "stderr": _stderr(curves, 1)[:, at].tolist(),
        "et_minus_td_paired": [d.mean(axis=0).tolist() for d in paired],
        "et_minus_td_paired_stderr": [_stderr(d, 0).tolist() for d in paired],
        "n_seeds": n_seeds, "n_episodes": n_episodes,
    }


def _fig62_figure(data: dict):
    snaps = data["snapshots"]
    rows = len(snaps) + 1
    titles = [f"{l} after {s['rewards']} rewards (ep. {s['episode']})" for s in snaps for l in data["labels"]]
    fig = make_subplots(rows=rows, cols=3, subplot_titles=titles + ["RMSE vs episodes", "", ""],
                        vertical_spacing=0.05)
    zmax = float(np.max(data["true_map"])) * 1.2
    for i, s in enumerate(snaps):
        _heatmap_row(fig, s["maps"], data["labels"], i + 1, zmax)
    colors = [COLORS["TD(0)"], COLORS["TD"], COLORS["ET"], COLORS["ET, beta = 1/n"]]
    for label, mean, err, color in zip(data.get("curve_labels", data["labels"]), data["rmse"], data["stderr"], colors):
        fig.add_trace(go.Scatter(x=data["checkpoints"], y=mean, error_y=dict(array=err), name=label,
                                 line=dict(color=color)), row=rows, col=1)
    fig.update_xaxes(type="log", title="episodes", row=rows, col=1)
    fig.update_layout(height=260 * rows, title="Open world: values after 2, 20, 200, 2000 rewards")
    return fig


def _fig62_summary(data: dict) -> str:
    last = [r[-1] for r in data["rmse"]]
    wins = [sum(d < 0 for d in diff) for diff in data["et_minus_td_paired"]]
    n = len(data["checkpoints"])
    return (f"RMSE after {data['checkpoints'][-1]} episodes ({data['n_seeds']} seeds): "
            + ", ".join(f"{l} {v:.4f}" for l, v in zip(data["curve_labels"], last))
            + f"; ET(0.9) below TD(0.9) (paired) at {wins[0]}/{n} checkpoints with beta = 1/sqrt(k), "
            f"{wins[1]}/{n} with beta = 1/n")


# -- Fig 6.4 and 6.6: tabular multi-chain -------------------------------------------

def _multichain_settings(quick: bool):
    if quick:
        return (1, 4, 16, 64), 5, 1024
    return (1, 2, 4, 8, 16, 32, 64, 128), MULTICHAIN_SEEDS, 1024


def _fig64_run(quick: bool, seed: int) -> dict:
    """Both step-size readings on the same episodes (seeds), each analysed as the thesis does."""
    ms, n_seeds, n_episodes = _multichain_settings(quick)
    seeds = run_seeds(seed, n_seeds)
    results = run_sweep(multichain_sweep, [dict(m=m, n=4, seeds=seeds, n_episodes=n_episodes, step_size=reading)
                                           for reading in STEP_SIZES for m in ms], cost=multichain_sweep_cost)
    by_reading = {reading: _fig64_analysis(results[i * len(ms):(i + 1) * len(ms)])
                  for i, reading in enumerate(STEP_SIZES)}
    return {"ms": list(ms), "n": 4, "n_seeds": n_seeds, "n_episodes": n_episodes, "lambdas": list(LAMBDAS),
            "exponents": list(EXPONENTS), "readings": list(STEP_SIZES), "by_reading": by_reading,
            "diverged": sum(o["diverged"] for o in results)}


def _fig64_analysis(results: list) -> dict:
    """Best (lambda, d) per learner and m, the paired ET - TD at the best settings, RMSE vs lambda."""
    best_mean, best_err, vs_lambda, vs_lambda_err, best_setting, paired = [], [], {}, {}, [], []
    for out in results:
        r = np.array(out["rmse"])                       # 2 x L x D x seeds
        mean = r.mean(axis=3)
        err = _stderr(r, 3)
        flat = mean.reshape(2, -1)
        i = np.argmin(flat, axis=1)
        # Seeds share their episodes across learners: the paired difference is the sharper test.
        diff = r.reshape(2, -1, r.shape[3])[1, i[1]] - r.reshape(2, -1, r.shape[3])[0, i[0]]
        paired.append([float(diff.mean()), float(_stderr(diff[None], 1)[0])])
        best_mean.append(flat[[0, 1], i].tolist())
        best_err.append(err.reshape(2, -1)[[0, 1], i].tolist())
        best_setting.append([[LAMBDAS[j // len(EXPONENTS)], EXPONENTS[j % len(EXPONENTS)]] for j in i])
        d_best = np.argmin(mean, axis=2)                # best exponent per lambda
        vs_lambda[out["m"]] = np.take_along_axis(mean, d_best[..., None], 2)[..., 0].tolist()
        vs_lambda_err[out["m"]] = np.take_along_axis(err, d_best[..., None], 2)[..., 0].tolist()
    return {"best": best_mean, "best_stderr": best_err, "best_setting": best_setting,
            "vs_lambda": {str(k): v for k, v in vs_lambda.items()},
            "vs_lambda_stderr": {str(k): v for k, v in vs_lambda_err.items()},
            "et_minus_td_paired": paired, "diverged": sum(o["diverged"] for o in results)}


def _fig64_figure(data: dict):
    """TD (blue) and ET (orange); per-step reading solid, per-weight dashed."""
    first = data["by_reading"][data["readings"][0]]["vs_lambda"]
    shown = [m for m in (8, 32, 128) if str(m) in first] or [int(k) for k in first][-3:]
    fig = make_subplots(rows=1, cols=1 + len(shown),
                        subplot_titles=["RMSE vs m (best lambda, d)"] + [f"m = {m}" for m in shown])
    for reading in data["readings"]:
        out = data["by_reading"][reading]
        best, err = np.array(out["best"]), np.array(out["best_stderr"])
        for j, name in enumerate(("TD", "ET")):
            line = dict(color=COLORS[name], dash=DASHES[reading])
            fig.add_trace(go.Scatter(x=data["ms"], y=best[:, j], error_y=dict(array=err[:, j]),
                                     name=f"{name}(lambda), {reading}", line=line), row=1, col=1)
            for c, m in enumerate(shown):
                fig.add_trace(go.Scatter(x=data["lambdas"], y=out["vs_lambda"][str(m)][j],
                                         error_y=dict(array=out["vs_lambda_stderr"][str(m)][j]),
                                         line=line, showlegend=False), row=1, col=c + 2)
                fig.update_xaxes(title="lambda", row=1, col=c + 2)
    fig.update_xaxes(type="log", title="m (chains)", row=1, col=1)
    fig.update_yaxes(title="RMSE after %d episodes" % data["n_episodes"], row=1, col=1)
    fig.update_layout(title="Multi-chain (n = 4): TD(lambda) (blue) vs ET(lambda) (orange); "
                            "step sizes per step (solid) or per weight (dashed)")
    return fig


def _fig64_summary(data: dict) -> str:
    texts = []
    for reading in data["readings"]:
        out = data["by_reading"][reading]
        parts = [f"m={m}: TD {b[0]:.4f}, ET {b[1]:.4f}" for m, b in zip(data["ms"], out["best"])]
        wins = sum(b[1] < b[0] for b in out["best"])
        paired = "; ".join(f"m={m}: {d[0]:+.4f} +- {d[1]:.4f}" for m, d in zip(data["ms"], out["et_minus_td_paired"]))
        texts.append(f"{reading}: best RMSE " + "; ".join(parts) + f"; ET lower at {wins}/{len(data['ms'])} m"
                     + f"; paired ET - TD: {paired}")
    return f"({data['n_seeds']} seeds, the same episodes under both readings) " + " | ".join(texts)


def _fig66_run(quick: bool, seed: int) -> dict:
    n_seeds = 5 if quick else MULTICHAIN_SEEDS
    seeds = run_seeds(seed, n_seeds)
    outs = run_sweep(multichain_sweep, [dict(m=32, n=4, seeds=seeds, n_episodes=1024, step_size=reading)
                                        for reading in STEP_SIZES])
    r = {o["step_size"]: np.array(o["rmse"]) for o in outs}
    return {"m": 32, "n_seeds": n_seeds, "lambdas": list(LAMBDAS), "exponents": list(EXPONENTS),
            "readings": list(STEP_SIZES),
            "rmse": {k: v.mean(axis=3).tolist() for k, v in r.items()},
            "stderr": {k: _stderr(v, 3).tolist() for k, v in r.items()},
            "diverged": sum(o["diverged"] for o in outs)}


def _fig66_figure(data: dict):
    """One row per step-size reading, TD(lambda) left and ET(lambda) right, a line per d."""
    readings = data["readings"]
    fig = make_subplots(rows=len(readings), cols=2, shared_yaxes=True,
                        subplot_titles=[f"{name}(lambda), step sizes {reading}" for reading in readings
                                        for name in ("TD", "ET")])
    palette = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728")
    for row, reading in enumerate(readings, start=1):
        r, e = np.array(data["rmse"][reading]), np.array(data["stderr"][reading])
        for j in range(2):
            for i, d in enumerate(data["exponents"]):
                fig.add_trace(go.Scatter(x=data["lambdas"], y=r[j, :, i], error_y=dict(array=e[j, :, i]),
                                         name=f"alpha = n^-{d:g}", legendgroup=str(d), line=dict(color=palette[i]),
                                         showlegend=j == 0 and row == 1), row=row, col=j + 1)
            fig.update_xaxes(title="lambda", row=row, col=j + 1)
        fig.update_yaxes(title="RMSE after 1024 episodes", row=row, col=1)
    fig.update_layout(height=380 * len(readings), title="Multi-chain m = 32: step-size and lambda sensitivity")
    return fig


def _fig66_summary(data: dict) -> str:
    texts = []
    for reading in data["readings"]:
        r = np.array(data["rmse"][reading])
        lam9 = data["lambdas"].index(0.9)
        texts.append(f"{reading}: RMSE range over (lambda, d) TD {r[0].min():.4f}-{r[0].max():.4f}, "
                     f"ET {r[1].min():.4f}-{r[1].max():.4f}; ET below TD in {int((r[1] < r[0]).sum())}/{r[0].size} "
                     f"settings; lambda 0.9 over d {', '.join(f'{x:g}' for x in data['exponents'])}: "
                     f"TD {' '.join(f'{x:.3f}' for x in r[0, lam9])}, ET {' '.join(f'{x:.3f}' for x in r[1, lam9])}")
    return f"m=32, {data['n_seeds']} seeds: " + " | ".join(texts)


# -- Fig 6.5: linear multi-chain ----------------------------------------------------

def linear_multichain_sweep(m: int, n: int, seeds: list, n_episodes: int, lambdas=LAMBDAS,
                            alphas=LINEAR_ALPHAS, etas=None) -> dict:
    """Linear TD(lambda) and ET(lambda) (or ET(lambda, eta) for each eta) with the §6.4.2 features.

    One constant step size shared by every update (``alpha = beta``).  Returns
    ``rmse[learner][lambda][alpha][seed]`` (or ``rmse[eta][alpha][seed]`` with ``etas``).
    """
    mdp = multichain_mdp(m, n)
    features = sparse_from_dense(multichain_features(m, n))
    if etas is None:
        configs = [make(lam, constant(a)) for make in (td, et) for lam in lambdas for a in alphas]
        shape = (2, len(lambdas), len(alphas), len(seeds))
    else:
        configs = [et(lambdas[0], constant(a), eta=eta) for eta in etas for a in alphas]
        shape = (len(etas), len(alphas), len(seeds))
    res = run_prediction(mdp, configs, seeds, n_episodes, features=features)
    r = np.where(res.diverged, np.inf, res.rmse).reshape(shape)
    by_alpha = np.isinf(r).sum(axis=tuple(i for i in range(r.ndim) if i != r.ndim - 2)).tolist()
    return {"m": m, "rmse": r.tolist(), "diverged": int(res.diverged.sum()), "diverged_by_alpha": by_alpha}


def _fig65_run(quick: bool, seed: int) -> dict:
    if quick:
        ms, n_seeds, n_episodes, lambda_ms = (2, 16, 64), 3, 512, (16, 64)
    else:
        ms, n_seeds, n_episodes, lambda_ms = (1, 2, 4, 8, 16, 32, 64, 128), 10, 1024, (16, 128)
    seeds = run_seeds(seed, n_seeds)
    results = run_sweep(linear_multichain_sweep, [dict(m=m, n=16, seeds=seeds, n_episodes=n_episodes) for m in ms])
    etas = [round(x, 2) for x in np.linspace(0, 1, 11)]
    eta_out = linear_multichain_sweep(16, 16, seeds, n_episodes, lambdas=(0.9,), etas=etas)
    best, best_err, vs_lambda, vs_lambda_err = [], [], {}, {}
    for out in results:
        r = np.array(out["rmse"])                      # 2 x L x A x seeds
        mean, err = r.mean(axis=3), _stderr(r, 3)
        flat = mean.reshape(2, -1)
        i = np.argmin(flat, axis=1)
        best.append(flat[[0, 1], i].tolist())
        best_err.append(err.reshape(2, -1)[[0, 1], i].tolist())
        if out["m"] in lambda_ms:
            a_best = np.argmin(mean, axis=2)
            vs_lambda[str(out["m"])] = np.take_along_axis(mean, a_best[..., None], 2)[..., 0].tolist()
            vs_lambda_err[str(out["m"])] = np.take_along_axis(err, a_best[..., None], 2)[..., 0].tolist()
    e = np.array(eta_out["rmse"])                      # etas x A x seeds
    e_mean, e_err = e.mean(axis=2), _stderr(e, 2)
    a_best = np.argmin(e_mean, axis=1)
    return {"ms": list(ms), "n": 16, "n_seeds": n_seeds, "n_episodes": n_episodes, "lambdas": list(LAMBDAS),
            "alphas": list(LINEAR_ALPHAS), "best": best, "best_stderr": best_err, "vs_lambda": vs_lambda,
            "vs_lambda_stderr": vs_lambda_err, "etas": etas,
            "vs_eta": e_mean[np.arange(len(etas)), a_best].tolist(),
            "vs_eta_stderr": e_err[np.arange(len(etas)), a_best].tolist(),
            "diverged": sum(o["diverged"] for o in results) + eta_out["diverged"],
            "diverged_by_alpha": np.sum([o["diverged_by_alpha"] for o in results + [eta_out]], axis=0).tolist()}


def _fig65_figure(data: dict):
    shown = list(data["vs_lambda"])
    fig = make_subplots(rows=1, cols=2 + len(shown),
                        subplot_titles=["vs m"] + [f"vs lambda, m = {m}" for m in shown] + ["vs eta (lambda 0.9, m 16)"])
    best, err = np.array(data["best"]), np.array(data["best_stderr"])
    for j, name in enumerate(("TD", "ET")):
        fig.add_trace(go.Scatter(x=data["ms"], y=best[:, j], error_y=dict(array=err[:, j]), name=f"{name}(lambda)",
                                 line=dict(color=COLORS[name])), row=1, col=1)
        for c, m in enumerate(shown):
            fig.add_trace(go.Scatter(x=data["lambdas"], y=data["vs_lambda"][m][j],
                                     error_y=dict(array=data["vs_lambda_stderr"][m][j]),
                                     line=dict(color=COLORS[name]), showlegend=False), row=1, col=c + 2)
    fig.add_trace(go.Scatter(x=data["etas"], y=data["vs_eta"], error_y=dict(array=data["vs_eta_stderr"]),
                             name="ET(0.9, eta)", line=dict(color="#9467bd")), row=1, col=2 + len(shown))
    fig.update_xaxes(type="log", title="m", row=1, col=1)
    fig.update_layout(title=f"Linear multi-chain (n = 16), RMSE after {data['n_episodes']} episodes")
    return fig


def _fig65_summary(data: dict) -> str:
    parts = [f"m={m}: TD {b[0]:.3f}, ET {b[1]:.3f}" for m, b in zip(data["ms"], data["best"])]
    v = data["vs_eta"]
    return ("best RMSE " + "; ".join(parts)
            + f"; vs eta (m=16): eta=0 {v[0]:.3f}, eta=0.5 {v[len(v) // 2]:.3f}, eta=1 {v[-1]:.3f}")


# -- control: Q(lambda) vs QET(lambda) ----------------------------------------------

CONTROL_MAZE = "obstacle-room"


def control_run(alpha: float, seeds: list, n_episodes: int, lam: float = 0.95, gamma: float = 0.99,
                max_steps: int = 200) -> dict:
    """Q(lambda) (eta = 1) and QET(lambda) (eta = 0) on the stochastic obstacle room.

    epsilon = 0.1, beta = 0.1 (the thesis's Atari beta); per episode its length and
    return; at the end the exact value of each run's greedy policy relative to ``V*``.
    """
    mdp = load_env(CONTROL_MAZE, gamma=gamma)
    configs = [ControlConfig(lam, eta, alpha, 0.1, 0.1) for eta in (1.0, 0.0)]
    res = run_control(mdp, configs, seeds, n_episodes, max_steps)
    v_star = optimal_values(mdp)
    live = ~mdp.terminal
    ratio = [float(np.mean(policy_evaluation(mdp, np.eye(mdp.n_actions)[np.argmax(q, axis=1)])[live] / v_star[live]))
             for q in res.q]
    n = len(seeds)
    return {"alpha": alpha, "lengths": res.lengths.reshape(2, n, -1).tolist(),
            "greedy_ratio": np.array(ratio).reshape(2, n).tolist(),
            "diverged": res.diverged.reshape(2, n).sum(axis=1).tolist()}


def _control_run(quick: bool, seed: int) -> dict:
    alphas, n_seeds, n_episodes = ((0.1, 0.3), 3, 100) if quick else ((0.03, 0.1, 0.3), 10, 300)
    seeds = run_seeds(seed, n_seeds)
    results = run_sweep(control_run, [dict(alpha=a, seeds=seeds, n_episodes=n_episodes) for a in alphas])
    curves, curve_err, final, final_err, greedy = [], [], [], [], []
    window = max(1, n_episodes // 10)
    for out in results:
        L = np.array(out["lengths"], float)            # 2 x seeds x K
        smooth = np.stack([np.convolve(x, np.ones(window) / window, mode="valid") for x in L.reshape(-1, L.shape[2])])
        smooth = smooth.reshape(2, n_seeds, -1)
        curves.append(smooth.mean(axis=1).tolist())
        curve_err.append(_stderr(smooth, 1).tolist())
        last = L[:, :, -window:].mean(axis=2)
        final.append(last.mean(axis=1).tolist())
        final_err.append(_stderr(last, 1).tolist())
        greedy.append(np.array(out["greedy_ratio"]).mean(axis=1).tolist())
    return {"maze": CONTROL_MAZE, "alphas": list(alphas), "n_seeds": n_seeds, "n_episodes": n_episodes,
            "window": window, "lam": 0.95, "curves": curves, "curve_stderr": curve_err,
            "final_steps": final, "final_stderr": final_err, "greedy_ratio": greedy,
            "diverged": [o["diverged"] for o in results]}


def _control_figure(data: dict):
    fig = make_subplots(rows=1, cols=len(data["alphas"]), subplot_titles=[f"alpha = {a:g}" for a in data["alphas"]],
                        shared_yaxes=True)
    for c, (curve, err) in enumerate(zip(data["curves"], data["curve_stderr"])):
        for j, (name, color) in enumerate((("Q(lambda)", COLORS["TD"]), ("QET(lambda)", COLORS["ET"]))):
            x = np.arange(len(curve[j])) + data["window"]
            y, e = np.array(curve[j]), np.array(err[j])
            fig.add_trace(go.Scatter(x=np.r_[x, x[::-1]], y=np.r_[y + e, (y - e)[::-1]], fill="toself",
                                     line=dict(width=0), fillcolor=color, opacity=0.2, showlegend=False),
                          row=1, col=c + 1)
            fig.add_trace(go.Scatter(x=x, y=y, name=name, line=dict(color=color), showlegend=c == 0),
                          row=1, col=c + 1)
        fig.update_xaxes(title="episode", row=1, col=c + 1)
    fig.update_yaxes(title=f"steps to goal ({data['window']}-episode mean)", row=1, col=1)
    fig.update_layout(title=f"Control on {data['maze']}: Q(lambda) vs QET(lambda), lambda = {data['lam']}")
    return fig


def _control_summary(data: dict) -> str:
    parts = [f"alpha={a:g}: Q {f[0]:.1f} vs QET {f[1]:.1f} steps (greedy value {g[0]:.2f} vs {g[1]:.2f} of V*; "
             f"diverged {d[0]} vs {d[1]})"
             for a, f, g, d in zip(data["alphas"], data["final_steps"], data["greedy_ratio"], data["diverged"])]
    return f"steps per episode over the last {data['window']} episodes ({data['n_seeds']} seeds): " + "; ".join(parts)


register_study(Study("fig6.1", "Open world: values after the first positive reward",
                     "TD(0) updates only the last state, TD(lambda) the rewarded trajectory, ET(lambda) also "
                     "states of earlier, unrewarded episodes.", _fig61_run, _fig61_figure, _fig61_summary))
register_study(Study("fig6.2", "Open world: values after 2, 20, 200 and 2000 rewards",
                     "TD(0) learns slowly, TD(lambda) fast but with high variance, ET(lambda) fast and stable.",
                     _fig62_run, _fig62_figure, _fig62_summary))
register_study(Study("fig6.4", "Multi-chain: RMSE of TD(lambda) vs ET(lambda) as the number of chains grows",
                     "ET(lambda) attains lower error than TD(lambda) for every m, and scales better with m.",
                     _fig64_run, _fig64_figure, _fig64_summary))
register_study(Study("fig6.5", "Linear multi-chain: RMSE vs m, lambda and eta",
                     "With linear features ET(lambda) attains lower error than TD(lambda) for all m and lambda; "
                     "eta interpolates, eta = 0 performing well.", _fig65_run, _fig65_figure, _fig65_summary))
register_study(Study("fig6.6", "Multi-chain m = 32: lambda x step-size sensitivity",
                     "TD(0) needs large steps, TD(1) small ones; ET(lambda) performs well for every combination.",
                     _fig66_run, _fig66_figure, _fig66_summary))
register_study(Study("control-qet", "Control: Q(lambda) vs QET(lambda) on a stochastic maze (stand-in for Fig 6.7-6.8)",
                     "Expected traces speed up online control compared with accumulating traces (Atari, Fig 6.7-6.8).",
                     _control_run, _control_figure, _control_summary))
