"""Skip-gram with negative sampling on walks, via gensim's Word2Vec (thesis eq. 4.2-4.4).

node2vec and struc2vec maximise ``sum_w sum_i sum_{u_j in N_w(u_i)} log P(u_j | f(u_i))``
with the softmax of eq. 4.4; like their reference code, we optimise the usual
negative-sampling surrogate (Mikolov et al. 2013):
``log sigma(f'(u_j) . f(u_i)) + sum_{k=1}^{negative} log sigma(-f'(u_k) . f(u_i))`` with
``u_k`` drawn from the unigram distribution to the power 0.75.  The embedding of a node
is its input vector ``f(u)``.

Settings kept at gensim's (and the node2vec reference code's) defaults: initial learning
rate 0.025 decaying linearly to 1e-4, frequent-token down-sampling ``sample = 1e-3``,
and a dynamic window (each centre draws an effective window in ``1..window``).

Determinism: gensim is deterministic only with a single worker thread and a fixed
word-hash function.  We always use ``workers=1`` and a CRC32 ``hashfxn`` (Python's
``hash`` of a string changes between processes), and draw gensim's seed from the
Generator, so the same Generator state gives the same vectors.  Multi-worker training
would split the sentences into jobs trained concurrently on shared weights without
locks (Hogwild): roughly a speed-up by the number of cores, but the order of the
updates, and so the vectors, would then depend on thread scheduling.
"""

from __future__ import annotations

import zlib

import numpy as np

from .errors import InputError


def stable_hash(text: str) -> int:
    """A process-independent string hash for gensim's ``hashfxn``."""
    return zlib.crc32(text.encode("utf-8"))


def skipgram_embedding(walks: np.ndarray, n_nodes: int, dim: int, window: int, epochs: int,
                       negative: int, rng: np.random.Generator, sample: float = 1e-3) -> np.ndarray:
    """``n_nodes x dim`` input vectors learned from ``walks`` (rows of node indices).

    Nodes that appear in no walk get zero rows.
    """
    for name, value in (("dim", dim), ("window", window), ("epochs", epochs), ("negative", negative)):
        if int(value) != value or value < 1:
            raise InputError(f"{name} must be a whole number of at least 1, got {value}.")
    # gensim takes ~2 s to import: load it on first use so that importing rlcore stays fast.
    from gensim.models import Word2Vec

    features = np.zeros((n_nodes, int(dim)))
    walks = np.asarray(walks)
    if walks.size == 0:
        return features
    model = Word2Vec(
        walks.tolist(), vector_size=int(dim), window=int(window), epochs=int(epochs),
        negative=int(negative), min_count=0, sg=1, hs=0, sample=sample, workers=1,
        seed=int(rng.integers(2**31 - 1)), hashfxn=stable_hash,
    )
    nodes = np.fromiter(model.wv.index_to_key, dtype=np.int64, count=len(model.wv.index_to_key))
    features[nodes] = model.wv.vectors
    return features
