"""What several representations share: the state graph they are learned on.

Graph-based methods (PVFs, node2vec, ...) run either on the ground-truth graph of
the MDP or on the graph estimated from samples (thesis Alg. 1 in §4.3: sample
collection, then ``embed(D, d)``).  The sample set is ``n_walks`` random walks of
``walk_steps`` steps under the random policy (§4.3.1: 100 walks of length 100), drawn
with the method's Generator so the whole pipeline follows the spec's seed, unless a
sample set ``data`` is given: then the graph is estimated from exactly those samples
(GRPI's ``embed(D, d)``).
"""

from __future__ import annotations

import numpy as np

from .. import _lazy as lazy
from ..graphs import estimated_graph, ground_truth_graph
from ..mdp import FiniteMDP
from ..sampling import Transitions, random_walks
from .registry import Param

sp = lazy.module("scipy.sparse")

GRAPH_PARAMS = (
    Param("graph", "true", "State graph: 'true' (weighted by transition probabilities) or "
          "'estimated' (unit edges between consecutive sampled states, Alg. 1).", str,
          choices=("true", "estimated")),
    Param("sample_walks", 100, "Random walks collected to estimate the graph (§4.3.1: 100).", int, low=1, high=1000),
    Param("sample_steps", 100, "Steps per sampled walk (§4.3.1: 100).", int, low=1, high=1000),
)


def state_graph(mdp: FiniteMDP, params: dict, rng: np.random.Generator,
                data: Transitions | None = None) -> sp.csr_matrix:
    """The adjacency of the ground-truth or the estimated graph, as ``params['graph']`` says;
    the estimate joins the consecutive states of ``data`` when given, else of
    ``sample_walks`` fresh random walks of ``sample_steps`` steps."""
    if params["graph"] == "true":
        return ground_truth_graph(mdp)
    samples = data if data is not None else random_walks(mdp, params["sample_walks"], params["sample_steps"], rng)
    return estimated_graph(mdp.n_states, samples)
