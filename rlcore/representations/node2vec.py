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

**Which walks** (``corpus``, a reading of §4.3.1: "In the case of node2vec, we reuse the
samples set to derive the node neighbourhoods used in the objective function"):
``"graph"`` (the default of the value fits, §5.1: ``num_walks`` fresh eq.-4.5 walks from every
state of the state graph) or ``"samples"`` (GRPI's default,
:data:`rlcore.control.grpi.TEXT_READINGS`: the skip-gram corpus is the sample set's own
trajectories, :func:`sample_walks`, exactly as collected, a failed move repeating its state;
``p``, ``q``, ``num_walks``, ``walk_length`` and the graph then play no part in the
embedding, and without ``data`` the trajectories are the ``sample_walks`` random walks the
estimated graph would be built from).
"""

from __future__ import annotations

import numpy as np

from ..mdp import FiniteMDP
from ..sampling import Transitions, random_walks
from ..skipgram import PAD, cooccurrence_counts, sgns_from_counts, skipgram_embedding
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
#: The corpus readings (module docstring).
CORPORA = ("graph", "samples")
CORPUS_PARAM = Param("corpus", "graph", "Skip-gram's walks: 'graph' (fresh eq.-4.5 walks on the state graph, §5.1) "
                     "or 'samples' (the sample set's own trajectories, §4.3.1: 'we reuse the samples set'; "
                     "p, q and the walk counts then play no part).", str, choices=CORPORA)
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


def sample_walks(data: Transitions) -> np.ndarray:
    """The trajectories of a sample set as walks: rows of states, padded with ``PAD`` (-1).

    A trajectory is a maximal run of transitions of one episode in which each starts where
    the last ended (``s_(k+1) = s'_k``); it is ``s_first, ..., s_last, s'_last``.  A reset to a
    random cell after the goal (``on_goal = "reset"``) starts a new one.
    """
    if len(data) == 0:
        return np.zeros((0, 0), dtype=np.int64)
    s, s_next, episode = np.asarray(data.s), np.asarray(data.s_next), np.asarray(data.episode)
    breaks = np.flatnonzero((episode[1:] != episode[:-1]) | (s[1:] != s_next[:-1])) + 1
    starts = np.r_[0, breaks]
    ends = np.r_[breaks, s.size]                      # transitions starts[i] .. ends[i] - 1
    lengths = ends - starts + 1
    walks = np.full((starts.size, int(lengths.max())), PAD, dtype=np.int64)
    row = np.repeat(np.arange(starts.size), ends - starts)
    col = np.arange(s.size) - np.repeat(starts, ends - starts)
    walks[row, col] = s
    walks[np.arange(starts.size), lengths - 1] = s_next[ends - 1]
    return walks


def node2vec_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict,
                      data: Transitions | None = None) -> np.ndarray:
    """Skip-gram embeddings of eq.-4.5 walks on the state graph, or of the samples' own
    trajectories (``corpus``); zero rows for states in no walk."""
    if params["corpus"] == "samples":
        samples = data if data is not None else random_walks(mdp, params["sample_walks"], params["sample_steps"], rng)
        walks = sample_walks(samples)
    else:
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
    params=WALK_PARAMS + (CORPUS_PARAM,) + SKIPGRAM_PARAMS + GRAPH_PARAMS,
))
