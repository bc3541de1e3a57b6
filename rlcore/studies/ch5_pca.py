"""Fig 5.2, 5.5 and 5.9 (thesis §5.1, §5.4, §5.5): 2-D PCA of node2vec, state2vec and the exact SR.

All on the four-room (§5.1 variant: the preset's dynamics, +1 at the goal, gamma 0.9;
the representations do not see rewards).  Each embedding (one row per state) is
projected on its first two principal components (scikit-learn ``PCA``, centred, no
scaling).  Settings:

* Fig 5.2, node2vec as §5.1: ``d = |S| / 2``, ``p = 1``, ``q = 4`` (see
  :data:`rlcore.studies._common.SHOWN_Q`), walk length 10, window 3, ground-truth graph;
* Fig 5.5, state2vec as §5.4: ``d = 50``, the method's defaults (300 walks of 100
  steps, discount 0.8);
* Fig 5.9, the rows of the exact SR ``Psi = (I - gamma P_pi)^-1`` of the random policy
  (:func:`rlcore.solvers.successor_representation`, ``|S|``-dimensional as in the
  thesis) next to the state2vec of Fig 5.5; ``gamma`` is state2vec's discount (0.8), so
  both look equally far ahead (the thesis does not say which it used).

"Rooms cluster, doorways isolated" is measured by

* the silhouette score (scikit-learn) of the room labels of the non-doorway states,
  in the 2-D projection and in the full space (1 = tight separate rooms, 0 = no
  structure);
* doorway isolation: each doorway's distance to its nearest room state, over the
  median nearest-neighbour distance among room states (above 1: the doorway sits
  apart from the room clouds);

each next to the same numbers for random Gaussian features of the same dimension
(one draw), the no-structure baseline.  The figure shows one embedding (the study's
seed); Fig 5.2 and 5.5 also give the spread of the scores over 5 seeds (2 with
``quick``), and the number of doorways with isolation above 1.  Fig 5.9 adds how alike
state2vec and the SR are: linear CKA of the full embeddings and the Procrustes
disparity of the 2-D projections (scipy), with the random baseline again.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..environments import load_maze
from ..environments import with_gamma
from ..maze import DOORWAY, room_labels
from ..plots import PALETTE, embedding_scatter
from ..representations import REGISTRY, FeatureSpec
from ..solvers import random_policy_values, successor_representation
from . import Study, register_study
from ._common import SECTION51_NODE2VEC, SHOWN_Q, features, one_blas_thread, run_seeds, section51_env, spread

go = lazy.module("plotly.graph_objects")
make_subplots = lazy.function("plotly.subplots", "make_subplots")
procrustes = lazy.function("scipy.spatial", "procrustes")
cdist = lazy.function("scipy.spatial.distance", "cdist")
PCA = lazy.function("sklearn.decomposition", "PCA")
silhouette_score = lazy.function("sklearn.metrics", "silhouette_score")

ENV = "four-room"
STATE2VEC_DIM = 50
#: Embeddings (seeds) whose scores are summarised next to the one drawn.
N_SEEDS = 5


def pca_2d(F: np.ndarray) -> tuple[np.ndarray, list[float]]:
    pca = PCA(n_components=2, svd_solver="full")
    return pca.fit_transform(F), pca.explained_variance_ratio_.tolist()


def room_scores(F: np.ndarray, points: np.ndarray, labels: list[str]) -> dict:
    """Silhouettes of the rooms (2-D and full space) and doorway isolation (module docstring)."""
    labels = np.asarray(labels)
    room = labels != DOORWAY
    out = {"silhouette_2d": float(silhouette_score(points[room], labels[room])),
           "silhouette_full": float(silhouette_score(F[room], labels[room]))}
    inner = cdist(points[room], points[room])
    np.fill_diagonal(inner, np.inf)
    scale = float(np.median(inner.min(axis=1)))
    doors = cdist(points[~room], points[room]).min(axis=1) / scale
    out["doorway_isolation"] = doors.tolist()
    out["doorway_isolation_mean"] = float(doors.mean())
    out["doorways_isolated"] = int((doors > 1.0).sum())
    return out


def scores_over_seeds(embed, labels: list[str], seed: int, n_seeds: int) -> dict:
    """Spread of the room scores over ``n_seeds`` embeddings: ``seed`` (the one drawn) and
    seeds spawned from it, so one lucky or unlucky draw does not decide the verdict."""
    runs = []
    for s in [seed] + run_seeds(seed, n_seeds - 1):
        F = embed(s)
        runs.append(room_scores(F, pca_2d(F)[0], labels))
    return {key: spread([r[key] for r in runs])
            for key in ("silhouette_2d", "silhouette_full", "doorway_isolation_mean", "doorways_isolated")}


def linear_cka(X: np.ndarray, Y: np.ndarray) -> float:
    """Linear centred kernel alignment (Kornblith et al. 2019) of two embeddings of the same states:
    ``||Y^T X||_F^2 / (||X^T X||_F ||Y^T Y||_F)`` on column-centred ``X, Y``; 1 = the same up to a
    rotation and a scale, whatever the two dimensions."""
    X = X - X.mean(axis=0)
    Y = Y - Y.mean(axis=0)
    return float(np.linalg.norm(Y.T @ X) ** 2 / (np.linalg.norm(X.T @ X) * np.linalg.norm(Y.T @ Y)))


def embedding_entry(name: str, F: np.ndarray, labels: list[str], seed: int) -> dict:
    points, explained = pca_2d(F)
    baseline = np.random.default_rng(seed).standard_normal(F.shape)
    base_points, _ = pca_2d(baseline)
    return {"name": name, "dim": int(F.shape[1]), "points": points.tolist(), "explained_variance": explained,
            "scores": room_scores(F, points, labels),
            "random_baseline_scores": room_scores(baseline, base_points, labels)}


def node2vec_embedding(seed: int) -> np.ndarray:
    mdp = section51_env(ENV)
    spec = FeatureSpec.of("node2vec", mdp.n_states // 2, seed, **dict(SECTION51_NODE2VEC, q=SHOWN_Q))
    return features(ENV, spec, section51=True)


def state2vec_embedding(seed: int) -> np.ndarray:
    return features(ENV, FeatureSpec.of("state2vec", STATE2VEC_DIM, seed), section51=True)


def sr_embedding(gamma: float) -> np.ndarray:
    """Rows of the exact SR matrix: the registry's ``sr`` method returns an orthonormal
    reduction (singular vectors), whose PCA would only show the whitened basis."""
    return successor_representation(with_gamma(section51_env(ENV), gamma))


def _base(embeddings: list[dict], settings: dict) -> dict:
    mdp = section51_env(ENV)
    return {"env": ENV, "n_states": mdp.n_states, "coords": mdp.coords.tolist(),
            "labels": room_labels(load_maze(ENV)).tolist(), "values": random_policy_values(mdp).tolist(),
            "embeddings": embeddings, "settings": settings}


def run_node2vec_pca(quick: bool = False, seed: int = 0, n_seeds: int | None = None) -> dict:
    n_seeds = n_seeds or (2 if quick else N_SEEDS)
    labels = room_labels(load_maze(ENV))
    entry = embedding_entry("node2vec", node2vec_embedding(seed), labels, seed)
    entry["over_seeds"] = scores_over_seeds(node2vec_embedding, labels, seed, n_seeds)
    return _base([entry], dict(SECTION51_NODE2VEC, q=SHOWN_Q, dim="|S|/2", seed=seed, n_seeds=n_seeds))


def run_state2vec_pca(quick: bool = False, seed: int = 0, n_seeds: int | None = None) -> dict:
    n_seeds = n_seeds or (2 if quick else N_SEEDS)
    labels = room_labels(load_maze(ENV))
    entry = embedding_entry("state2vec", state2vec_embedding(seed), labels, seed)
    entry["over_seeds"] = scores_over_seeds(state2vec_embedding, labels, seed, n_seeds)
    return _base([entry], {"dim": STATE2VEC_DIM, "seed": seed, "state2vec": "registry defaults (§5.4)",
                           "n_seeds": n_seeds})


def run_sr_pca(quick: bool = False, seed: int = 0, sr_gamma: float | None = None) -> dict:
    labels = room_labels(load_maze(ENV))
    sr_gamma = sr_gamma or REGISTRY["state2vec"].defaults()["discount"]
    sr, s2v = sr_embedding(sr_gamma), state2vec_embedding(seed)
    entries = [embedding_entry("exact SR", sr, labels, seed), embedding_entry("state2vec", s2v, labels, seed)]
    p_sr, p_s2v = np.asarray(entries[0]["points"]), np.asarray(entries[1]["points"])
    rand = np.random.default_rng(seed).standard_normal(s2v.shape)
    data = _base(entries, {"state2vec_dim": STATE2VEC_DIM, "seed": seed,
                           "state2vec": "registry defaults (§5.4)", "sr_gamma": sr_gamma,
                           "sr": "rows of the exact SR of the random policy"})
    data["similarity"] = {
        "cka_state2vec_sr": linear_cka(s2v, sr), "cka_random_sr": linear_cka(rand, sr),
        "procrustes_state2vec_sr": float(procrustes(p_sr, p_s2v)[2]),
        "procrustes_random_sr": float(procrustes(p_sr, pca_2d(rand)[0])[2]),
    }
    return data


def pca_figure(data: dict) -> go.Figure:
    entries = data["embeddings"]
    hover = [f"cell {tuple(c)}" for c in data["coords"]]
    titles = []
    for e in entries:
        titles += [f"{e['name']} (d = {e['dim']}) by room", f"{e['name']} by value"]
    fig = make_subplots(rows=len(entries), cols=2, subplot_titles=titles)
    for row, e in enumerate(entries, start=1):
        pts = np.asarray(e["points"])
        for trace in embedding_scatter(pts, data["labels"], hover, "", categorical=True, palette=PALETTE).data:
            trace.update(showlegend=row == 1, legendgroup=trace.name)
            if trace.name == DOORWAY:
                trace.update(marker_symbol="diamond")
            fig.add_trace(trace, row=row, col=1)
        for trace in embedding_scatter(pts, data["values"], hover, "").data:
            # the colour bar sits under the room legend, which shares the right margin
            trace.update(marker_showscale=row == 1,
                         marker_colorbar=dict(lenmode="pixels", len=110, y=0, yanchor="bottom"))
            fig.add_trace(trace, row=row, col=2)
    fig.update_xaxes(title_text="PC 1")
    fig.update_yaxes(title_text="PC 2")
    scores = ", ".join(f"{e['name']} silhouette {e['scores']['silhouette_2d']:.2f}" for e in entries)
    fig.update_layout(title=f"2-D PCA on {data['env']}: {scores}", height=380 * len(entries) + 60)
    return fig


def pca_summary(data: dict) -> str:
    parts = []
    for e in data["embeddings"]:
        s, b = e["scores"], e["random_baseline_scores"]
        text = (f"{e['name']}: room silhouette 2-D {s['silhouette_2d']:.2f} (random {b['silhouette_2d']:.2f}), "
                f"doorway isolation {s['doorway_isolation_mean']:.2f} (random {b['doorway_isolation_mean']:.2f}), "
                f"{s['doorways_isolated']}/{len(s['doorway_isolation'])} doorways isolated")
        if "over_seeds" in e:
            o = e["over_seeds"]
            text += (f"; over {o['silhouette_2d']['n']} seeds silhouette {o['silhouette_2d']['mean']:.2f} ± "
                     f"{o['silhouette_2d']['std']:.2f}, isolated doorways {o['doorways_isolated']['min']:.0f}-"
                     f"{o['doorways_isolated']['max']:.0f}")
        parts.append(text)
    if "similarity" in data:
        sim = data["similarity"]
        parts.append(f"CKA(state2vec, SR) {sim['cka_state2vec_sr']:.2f} (random {sim['cka_random_sr']:.2f}), "
                     f"Procrustes {sim['procrustes_state2vec_sr']:.2f} (random {sim['procrustes_random_sr']:.2f})")
    return "; ".join(parts)


register_study(Study(
    id="fig5.2", title="2-D PCA of node2vec on the four-room",
    claim="node2vec captures the rooms: in the 2-D PCA states of a room group together.",
    run=one_blas_thread(run_node2vec_pca), figure=pca_figure, summary=pca_summary,
))
register_study(Study(
    id="fig5.5", title="2-D PCA of state2vec (d = 50) on the four-room",
    claim="state2vec clusters the states of each room together and isolates the doorway states.",
    run=one_blas_thread(run_state2vec_pca), figure=pca_figure, summary=pca_summary,
))
register_study(Study(
    id="fig5.9", title="2-D PCA of the exact SR and of state2vec on the four-room",
    claim="state2vec is a close approximation of the exact SR: both group the rooms and isolate the doorways.",
    run=one_blas_thread(run_sr_pca), figure=pca_figure, summary=pca_summary,
))
