"""Small pieces the Chapter 4-5 studies share: seeds of repeated runs, spread of results,
the §5.1 environments and cached feature matrices."""

from __future__ import annotations

from functools import lru_cache, wraps

import numpy as np

from .. import _lazy as lazy
from ..environments import PRESETS, load_env, load_maze
from ..maze import GridDynamics, maze_to_mdp
from ..mdp import FiniteMDP
from ..representations import FeatureSpec, compute_features

threadpool_limits = lazy.function("threadpoolctl", "threadpool_limits")

#: node2vec's skip-gram engine in every recorded study (REPRODUCTION.md): gensim's, pinned here
#: because the method's default became the count engine after those verdicts were measured.
RECORDED_NODE2VEC_ENGINE = {"engine": "gensim"}
#: node2vec as §5.1 runs it: p = 1, walk length 10, window 3 (q varies; d = |S| / 2).
SECTION51_NODE2VEC = {"p": 1.0, "walk_length": 10, "window": 3, **RECORDED_NODE2VEC_ENGINE}
#: The in-out parameter used where the thesis shows "the best" node2vec embedding
#: (Fig 5.2, 5.3, A.2-A.6): q = 4, the grid-search optimum of §4.3.1 and the BFS-like end
#: of Fig 5.1's range; fixed here rather than re-tuned per run.
SHOWN_Q = 4.0


def one_blas_thread(run):
    """Run a study with BLAS limited to one thread.

    The studies solve many small dense problems (eigendecompositions of ~100 x 100
    Laplacians, least squares); on a shared 2-core machine a multi-threaded BLAS spends
    more time synchronising than computing on those (measured: ``eigh`` of a 117 x 117
    matrix 40x slower with 2 threads under load than with 1).
    """
    @wraps(run)
    def limited(*args, **kwargs):
        with threadpool_limits(limits=1, user_api="blas"):
            return run(*args, **kwargs)
    return limited


def run_seeds(seed: int, n_runs: int) -> list[int]:
    """Independent seeds of ``n_runs`` repetitions, derived from a study's root seed.

    Spawned with :class:`numpy.random.SeedSequence`, so the first ``k`` of ``n`` runs do
    not depend on ``n``: a quick run is a prefix of the full one.
    """
    return [int(child.generate_state(1)[0]) for child in np.random.SeedSequence(seed).spawn(n_runs)]


def spread(values) -> dict:
    """Mean, standard deviation (ddof 0), min and max of repeated measurements."""
    v = np.asarray(values, dtype=float)
    return {"mean": float(v.mean()), "std": float(v.std()), "min": float(v.min()), "max": float(v.max()),
            "n": int(v.size)}


@lru_cache(maxsize=None)
def section51_env(name: str) -> FiniteMDP:
    """The environments of §5.1 with reward +1 at the rewarding node and gamma 0.9.

    The tree and torus presets already pay +1 at their rewarding node; the four-room
    maze pays +1 (not the +100 of §5.4) on entering its goal cell, which stays
    terminal as in the maze format.
    """
    if PRESETS[name].maze is None:
        return load_env(name)
    return maze_to_mdp(load_maze(name), GridDynamics(goal_reward=1.0, gamma=0.9))


@lru_cache(maxsize=None)
def cached_env(name: str) -> FiniteMDP:
    return load_env(name)


@lru_cache(maxsize=64)
def _features(env_key: tuple, spec: FeatureSpec) -> np.ndarray:
    mdp = section51_env(env_key[1]) if env_key[0] == "s51" else cached_env(env_key[1])
    out = compute_features(mdp, spec)
    out.setflags(write=False)
    return out


def features(env: str, spec: FeatureSpec, section51: bool = False) -> np.ndarray:
    """``compute_features`` on a preset (or its §5.1 variant), cached within a process:
    the same spec gives the same numbers, so studies that show the same embedding
    (Fig 5.3 and A.2, say) compute it once."""
    return _features(("s51" if section51 else "preset", env), spec)
