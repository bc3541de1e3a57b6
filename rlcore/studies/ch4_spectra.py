"""Fig 4.4 (thesis §4.1.2): Laplacian eigenvectors 2-7 on the small two-room.

The combinatorial Laplacian ``L = D - W`` of the ground-truth state graph of the 7x8
two-room (preset ``two-room-small``); eigenvectors in ascending order of eigenvalue,
signs fixed by :func:`rlcore.representations.pvf.fix_signs`.  The thesis describes
them in words; the study puts numbers on three of the descriptions:

* eigenvector 1 is constant (rows of ``L`` sum to 0): its spread ``max - min``;
* eigenvector 2 "partitions the environment into the two rooms": the fraction of
  room cells whose sign is their room's majority sign, and whether the two rooms'
  majority signs differ;
* eigenvector 5 "organises the nodes by the distance to the bottleneck": the
  Spearman correlation of each of eigenvectors 2-7 with the shortest-path distance to
  the doorway.

Where eigenvalues repeat, the eigenvectors inside the eigenspace are one basis among
many; the eigenvalues are in the data so a reader can see when that happens.
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..environments import load_maze
from ..graphs import ground_truth_graph, laplacian
from ..maze import DOORWAY, room_labels
from ..plots import DIVERGING, grid_of, state_maps
from ..representations.pvf import smallest_eigenpairs
from . import Study, register_study
from ._common import cached_env, one_blas_thread

go = lazy.module("plotly.graph_objects")
csgraph = lazy.module("scipy.sparse.csgraph")
spearmanr = lazy.function("scipy.stats", "spearmanr")

SHOWN = tuple(range(2, 8))


def _nan_to_none(matrix: np.ndarray) -> list:
    return [[None if np.isnan(x) else float(x) for x in row] for row in matrix]


def run_eigenvectors(quick: bool = False, seed: int = 0, env: str = "two-room-small") -> dict:
    """Deterministic: ``quick`` and ``seed`` change nothing (no sampling)."""
    mdp = cached_env(env)
    labels = room_labels(load_maze(env))
    W = ground_truth_graph(mdp)
    vals, vecs = smallest_eigenpairs(laplacian(W), max(SHOWN))
    rooms = sorted({lab for lab in labels if lab != DOORWAY})
    majority, agreement = {}, []
    v2 = vecs[:, 1]
    for room in rooms:
        signs = np.sign(v2[[i for i, lab in enumerate(labels) if lab == room]])
        majority[room] = 1.0 if (signs > 0).sum() >= (signs < 0).sum() else -1.0
        agreement += list(signs == majority[room])
    doors = [i for i, lab in enumerate(labels) if lab == DOORWAY]
    hops = csgraph.shortest_path((W > 0).astype(float), unweighted=True, indices=doors).min(axis=0)
    corr = {k: float(spearmanr(vecs[:, k - 1], hops).statistic) for k in SHOWN}
    return {
        "env": env, "n_states": mdp.n_states, "grid_shape": list(mdp.grid_shape),
        "coords": mdp.coords.tolist(), "labels": labels.tolist(),
        "eigenvalues": vals.tolist(),
        "eigenvectors": {str(k): vecs[:, k - 1].tolist() for k in SHOWN},
        "grid_maps": {str(k): _nan_to_none(grid_of(mdp, vecs[:, k - 1])) for k in SHOWN},
        "first_eigenvector_spread": float(np.ptp(vecs[:, 0])),
        "v2_room_sign_agreement": float(np.mean(agreement)),
        "v2_rooms_opposite": len(set(majority.values())) == len(rooms) == 2,
        "spearman_with_doorway_distance": corr,
        "most_doorway_ordered": max(corr, key=lambda k: abs(corr[k])),
    }


def eigenvectors_figure(data: dict) -> go.Figure:
    mdp = cached_env(data["env"])
    panels = [(f"eigenvector {k} (λ = {data['eigenvalues'][k - 1]:.3f})", data["eigenvectors"][str(k)])
              for k in SHOWN]
    return state_maps(mdp, panels, cols=3, height=560, colourbars=False, colourscale=DIVERGING, zmid=0.0,
                      title=f"Fig 4.4: Laplacian eigenvectors 2-7 on {data['env']}")


def eigenvectors_summary(data: dict) -> str:
    k = data["most_doorway_ordered"]
    return (f"v1 spread {data['first_eigenvector_spread']:.1e}; v2 sign matches rooms at "
            f"{100 * data['v2_room_sign_agreement']:.0f}% of cells (rooms opposite: {data['v2_rooms_opposite']}); "
            f"eigenvector most ordered by distance to the doorway: {k} "
            f"(Spearman {data['spearman_with_doorway_distance'][k]:.2f})")


register_study(Study(
    id="fig4.4", title="Laplacian eigenvectors 2-7 on the small two-room",
    claim="Eigenvector 2 splits the two rooms; 3 and 4 separate halves of each room; 5 orders states by "
          "distance to the doorway; 6 shows a cardinal symmetry. Eigenvector 1 is constant.",
    run=one_blas_thread(run_eigenvectors), figure=eigenvectors_figure, summary=eigenvectors_summary,
))
