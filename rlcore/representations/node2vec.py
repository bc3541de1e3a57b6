"""node2vec state features (thesis §4.1.3.1, eq. 4.2-4.5; §5.1-5.2).

``num_walks`` rounds of one second-order walk (eq. 4.5, :mod:`rlcore.walks`) of
``walk_length`` nodes from every state of the ground-truth or estimated graph, then
skip-gram with negative sampling (:mod:`rlcore.skipgram`); the features of a state are
its ``d``-dimensional embedding, rows in state order.

Defaults: ``p = 1, q = 4`` (the best setting of §4.3.1 / Fig 4.10), walk length 10 and
window 3 (§5.1), 10 walks per state and 5 negative samples (the node2vec reference
code's defaults), and, for the gensim engine, 10 epochs.  The epochs are a reading, not a given: the thesis
does not state them, and the reference code makes one pass.  10 is the default because
the walks of a ~100-state maze hold only ~10^4 tokens, too few for one pass to train a
``|S|/2``-dimensional embedding (the loss is still falling); with one epoch every MSE
of Fig 5.1 is 2-10x higher.  Fig 5.1's four-room trend in q depends on this choice,
and that study runs both (``REPRODUCTION.md``).  Four-room at these defaults takes
well under a second.

Two skip-gram engines (``engine``): ``"counts"`` (default; :func:`rlcore.skipgram.sgns_from_counts`:
the SGNS objective over the walks' pair counts, ``steps`` full-batch Adam steps; no gensim
import, deterministic on any thread count, its time set by the distinct pairs, not the corpus
length) and ``"gensim"`` (word2vec's per-pair SGD, one thread, ``epochs`` passes: the engine of
every study recorded in ``REPRODUCTION.md``, which pin it).  200 steps: the number after which
doubling them lowers the objective by under 2 % at d >= 10 on four-room and two-room
(``bench/bench_sgns_convergence.py``; at d = 4 it is still falling at 800).  The closed form both
approach is the ``netmf`` method.

States with no edge (on the estimated graph: states the samples never reached) start no
walk and appear in none, so they get all-zero feature rows: the fit predicts 0 there.
"""

from __future__ import annotations

import numpy as np

from ..mdp import FiniteMDP
from ..sampling import Transitions
from ..skipgram import cooccurrence_counts, sgns_from_counts, skipgram_embedding
from ..walks import node2vec_walks
from .common import GRAPH_PARAMS, state_graph
from .registry import Method, Param, register

WALK_PARAMS = (
    Param("p", 1.0, "Return parameter p of eq. 4.5: a step back to the previous state weighs 1/p.",
          float, low=1e-3, high=1e3),
    Param("q", 4.0, "In-out parameter q of eq. 4.5: a step away from the previous state weighs 1/q "
          "(q > 1: local, BFS-like walks; q < 1: DFS-like).", float, low=1e-3, high=1e3),
    Param("num_walks", 10, "Walks started from every state.", int, low=1, high=100),
    Param("walk_length", 10, "States per walk, the start included (§5.1: 10).", int, low=1, high=1000),
)
SKIPGRAM_PARAMS = (
    Param("engine", "counts", "How skip-gram is trained: 'counts' (default: the SGNS objective summed over the "
          "walks' pair counts, full-batch steps on numpy/BLAS, rlcore.skipgram.sgns_from_counts) or 'gensim' "
          "(word2vec's per-pair SGD, one thread; the engine of the recorded studies).", str,
          choices=("counts", "gensim")),
    Param("steps", 200, "Full-batch gradient steps of the 'counts' engine (the 'gensim' engine ignores it).",
          int, low=1, high=2000),
    Param("window", 3, "Skip-gram context window: states up to this many steps apart in a walk are "
          "neighbours (§5.1: 3).", int, low=1, high=50),
    Param("epochs", 10, "Passes of the 'gensim' engine over the walks (the 'counts' engine ignores it).",
          int, low=1, high=100),
    Param("negative", 5, "Negative samples per positive pair.", int, low=1, high=50),
)


def node2vec_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict,
                      data: Transitions | None = None) -> np.ndarray:
    """Skip-gram embeddings of eq.-4.5 walks on the state graph; zero rows for isolated states."""
    W = state_graph(mdp, params, rng, data)
    connected = np.flatnonzero(np.diff(W.tocsr().indptr) > 0)
    walks = node2vec_walks(W, params["num_walks"], params["walk_length"], params["p"], params["q"],
                           rng, starts=connected)
    if params["engine"] == "gensim":
        return skipgram_embedding(walks, mdp.n_states, dim, params["window"], params["epochs"],
                                  params["negative"], rng)
    counts, tokens = cooccurrence_counts(walks, mdp.n_states, params["window"])
    return sgns_from_counts(counts, tokens, dim, params["negative"], params["steps"], rng)


NODE2VEC = register(Method(
    name="node2vec",
    label="node2vec",
    description="Skip-gram embeddings of second-order biased random walks with return p and "
                "in-out q (§4.1.3.1, eq. 4.5).",
    build=node2vec_features,
    uses_data=True,
    params=WALK_PARAMS + SKIPGRAM_PARAMS + GRAPH_PARAMS,
))
