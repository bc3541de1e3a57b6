"""Fig 5.3 and A.1-A.6 (thesis §5.2, App. A.4): PVF and node2vec feature maps.

On the §5.1 environments (four-room, low-stretch tree, torus): the PVFs of the
ground-truth graph (combinatorial Laplacian, all ``|S|`` of them, ascending
eigenvalue) and node2vec as §5.1 (``d = |S| / 2``, ``p = 1``, ``q = 4``, walk length 10,
window 3; see :mod:`rlcore.studies._common`).

* A.1 / A.3 / A.5: the first 18 PVFs drawn on the environment;
* A.2 / A.4 / A.6: node2vec dimensions 1-18 drawn the same way;
* 5.3: PVFs 4 and 9 (the thesis's choice) each beside the node2vec dimension most
  correlated with it (|Pearson r|).  node2vec's coordinates are defined only up to a
  rotation, so "the 22nd and 10th node2vec vectors" of the thesis have no counterpart
  by index; the best-matching dimension is the reproducible reading of "dimensions
  that have emerged as capturing similar information".

§5.2's claim that node2vec resembles the PVFs (its objective is a smoothness term plus
a regulariser, eq. 5.7) is measured by how much of each PVF ``u_k`` lies in the span of
the node2vec features: ``R^2_k = ||Proj_F u_k||^2 / ||u_k||^2``.  A random
``d``-dimensional subspace captures ``d / |S|`` of any vector on average, so the study
reports the mean ``R^2`` of the 18 smoothest and of the 18 roughest PVFs next to that
baseline.  ``quick`` changes nothing: every map takes about a second.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..graphs import ground_truth_graph, laplacian
from ..plots import DIVERGING, state_maps
from ..representations import FeatureSpec
from ..representations.pvf import smallest_eigenpairs
from . import Study, register_study
from ._common import SECTION51_NODE2VEC, SHOWN_Q, features, one_blas_thread, section51_env

go = lazy.module("plotly.graph_objects")

SHOWN = 18
FIG53_PVFS = (4, 9)


def pvf_basis(env: str) -> tuple[np.ndarray, np.ndarray]:
    """All eigenpairs of the ground-truth Laplacian, ascending."""
    mdp = section51_env(env)
    return smallest_eigenpairs(laplacian(ground_truth_graph(mdp)), mdp.n_states)


def node2vec_basis(env: str, seed: int) -> np.ndarray:
    mdp = section51_env(env)
    spec = FeatureSpec.of("node2vec", mdp.n_states // 2, seed, **dict(SECTION51_NODE2VEC, q=SHOWN_Q))
    return features(env, spec, section51=True)


def span_r2(F: np.ndarray, U: np.ndarray) -> np.ndarray:
    """``R^2`` of each column of ``U`` projected on the column span of ``F``."""
    Q, s, _ = np.linalg.svd(F, full_matrices=False)
    Q = Q[:, s > s.max() * 1e-10]
    return np.sum((Q.T @ U) ** 2, axis=0) / np.sum(U ** 2, axis=0)


def abs_correlations(U: np.ndarray, F: np.ndarray) -> np.ndarray:
    """``|Pearson r|`` between every column of ``U`` (rows) and of ``F`` (columns); 0 for constants."""
    Uc, Fc = U - U.mean(axis=0), F - F.mean(axis=0)
    nu, nf = np.linalg.norm(Uc, axis=0), np.linalg.norm(Fc, axis=0)
    denom = np.outer(np.where(nu > 1e-12, nu, np.inf), np.where(nf > 1e-12, nf, np.inf))
    return np.abs(Uc.T @ Fc) / denom


def resemblance(env: str, seed: int) -> dict:
    """How much of each PVF the node2vec span holds (module docstring)."""
    _, U = pvf_basis(env)
    F = node2vec_basis(env, seed)
    r2 = span_r2(F, U)
    return {"pvf_r2_in_node2vec_span": r2.tolist(), "smoothest_18_mean_r2": float(r2[:SHOWN].mean()),
            "roughest_18_mean_r2": float(r2[-SHOWN:].mean()), "random_subspace_r2": F.shape[1] / U.shape[0]}


def _layout(env: str) -> dict:
    mdp = section51_env(env)
    out = {"env": env, "n_states": mdp.n_states}
    if mdp.coords is not None:
        out["coords"] = mdp.coords.tolist()
    if mdp.positions is not None:
        out["positions"] = np.asarray(mdp.positions).tolist()
    return out


def run_pvf_maps(env: str):
    def run(quick: bool = False, seed: int = 0) -> dict:
        vals, U = pvf_basis(env)
        return dict(_layout(env), method="pvf", eigenvalues=vals[:SHOWN].tolist(),
                    features=U[:, :SHOWN].tolist(), indices=list(range(1, SHOWN + 1)),
                    settings={"graph": "true", "laplacian": "combinatorial"})
    return run


def run_node2vec_maps(env: str):
    def run(quick: bool = False, seed: int = 0) -> dict:
        F = node2vec_basis(env, seed)
        return dict(_layout(env), method="node2vec", features=F[:, :SHOWN].tolist(),
                    indices=list(range(1, SHOWN + 1)), **resemblance(env, seed),
                    settings=dict(SECTION51_NODE2VEC, q=SHOWN_Q, dim=F.shape[1], seed=seed, graph="true"))
    return run


def run_fig53(quick: bool = False, seed: int = 0, env: str = "four-room") -> dict:
    vals, U = pvf_basis(env)
    F = node2vec_basis(env, seed)
    corr = abs_correlations(U[:, [k - 1 for k in FIG53_PVFS]], F)
    pairs = []
    for row, k in enumerate(FIG53_PVFS):
        j = int(np.argmax(corr[row]))
        pairs.append({"pvf": k, "eigenvalue": float(vals[k - 1]), "pvf_values": U[:, k - 1].tolist(),
                      "node2vec_dim": j + 1, "abs_correlation": float(corr[row, j]),
                      "node2vec_values": F[:, j].tolist()})
    return dict(_layout(env), pairs=pairs, **resemblance(env, seed),
                settings=dict(SECTION51_NODE2VEC, q=SHOWN_Q, dim=F.shape[1], seed=seed))


def signed_maps(mdp, panels: list, cols: int, panel_height: int, title: str) -> go.Figure:
    """A gallery of signed features, each on its own scale with 0 at the middle of the colours
    (a feature's sign pattern is what the maps compare; colour bars would not apply across panels)."""
    rows = -(-len(panels) // cols)
    return state_maps(mdp, panels, cols=cols, height=panel_height * rows + 80, title=title, colourbars=False,
                      colourscale=DIVERGING, zmid=0.0)


def maps_study_figure(data: dict) -> go.Figure:
    mdp = section51_env(data["env"])
    columns = np.asarray(data["features"]).T
    if data["method"] == "pvf":
        titles = [f"PVF {k} (λ={lam:.3f})" for k, lam in zip(data["indices"], data["eigenvalues"])]
    else:
        titles = [f"node2vec {k}" for k in data["indices"]]
    return signed_maps(mdp, list(zip(titles, columns)), cols=6, panel_height=170,
                       title=f"{data['method']} features on {data['env']} (first {len(columns)})")


def fig53_figure(data: dict) -> go.Figure:
    mdp = section51_env(data["env"])
    panels = []
    for p in data["pairs"]:
        panels += [(f"PVF {p['pvf']}", p["pvf_values"]),
                   (f"node2vec {p['node2vec_dim']} (|r| = {p['abs_correlation']:.2f})", p["node2vec_values"])]
    return signed_maps(mdp, panels, cols=2, panel_height=300,
                       title=f"Fig 5.3 on {data['env']}: PVFs and their best-matching node2vec dimensions")


def resemblance_text(data: dict) -> str:
    return (f"PVFs in node2vec span: smoothest 18 R² {data['smoothest_18_mean_r2']:.2f}, roughest 18 "
            f"{data['roughest_18_mean_r2']:.2f} (random subspace {data['random_subspace_r2']:.2f})")


def pvf_maps_summary(data: dict) -> str:
    lam = data["eigenvalues"]
    return f"first {len(lam)} PVFs on {data['env']}: eigenvalues {lam[0]:.2g} to {lam[-1]:.3f}"


def node2vec_maps_summary(data: dict) -> str:
    return f"{data['env']}: " + resemblance_text(data)


def fig53_summary(data: dict) -> str:
    pairs = ", ".join(f"PVF {p['pvf']} ~ node2vec {p['node2vec_dim']} (|r| {p['abs_correlation']:.2f})"
                      for p in data["pairs"])
    return f"{pairs}; " + resemblance_text(data)


RESEMBLANCE_CLAIM = ("node2vec dimensions capture information similar to the PVFs (its objective is the PVFs' "
                     "smoothness term plus a regulariser, §5.2).")

register_study(Study(
    id="fig5.3", title="PVFs 4 and 9 beside matching node2vec dimensions (four-room)",
    claim="Selected node2vec dimensions capture the same information as PVFs 4 and 9: " + RESEMBLANCE_CLAIM,
    run=one_blas_thread(run_fig53), figure=fig53_figure, summary=fig53_summary,
))
for number, env in ((1, "four-room"), (3, "tree"), (5, "torus")):
    register_study(Study(
        id=f"figA.{number}", title=f"First 18 PVFs on the {env}",
        claim=f"The smoothest Laplacian eigenvectors of the {env} vary slowly over the graph (App. A.4).",
        run=one_blas_thread(run_pvf_maps(env)), figure=maps_study_figure, summary=pvf_maps_summary,
    ))
    register_study(Study(
        id=f"figA.{number + 1}", title=f"18 node2vec dimensions on the {env}",
        claim=RESEMBLANCE_CLAIM, run=one_blas_thread(run_node2vec_maps(env)), figure=maps_study_figure,
        summary=node2vec_maps_summary,
    ))
