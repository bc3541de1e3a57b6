"""Skip-gram with negative sampling on walks: gensim's Word2Vec, or full-batch on pair counts (thesis eq. 4.2-4.4).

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

The second engine, :func:`sgns_from_counts`, optimises the same objective summed over the
corpus (Levy & Goldberg 2014): the walks are reduced once to their expected pair counts
(:func:`cooccurrence_counts`: word2vec's dynamic window and down-sampling in expectation),
then every step is a full-batch gradient step over all pairs (sparse products on numpy),
with negatives sampled once a step for all nodes (BLAS products).  It is deterministic on any
thread count, and its cost grows with the number of distinct pairs, not with the length of the
corpus.
"""

from __future__ import annotations

import zlib

import numpy as np

from .adam import adam_step
from .errors import InputError


#: Fills the end of a walk shorter than its row (walks of different lengths in one array).
PAD = -1


def stable_hash(text: str) -> int:
    """A process-independent string hash for gensim's ``hashfxn``."""
    return zlib.crc32(text.encode("utf-8"))


def skipgram_embedding(walks: np.ndarray, n_nodes: int, dim: int, window: int, epochs: int,
                       negative: int, rng: np.random.Generator, sample: float = 1e-3) -> np.ndarray:
    """``n_nodes x dim`` input vectors learned from ``walks`` (rows of node indices, walks
    shorter than the row padded at the end with ``PAD``).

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
    sentences = [row[row != PAD].tolist() for row in walks] if (walks == PAD).any() else walks.tolist()
    model = Word2Vec(
        sentences, vector_size=int(dim), window=int(window), epochs=int(epochs),
        negative=int(negative), min_count=0, sg=1, hs=0, sample=sample, workers=1,
        seed=int(rng.integers(2**31 - 1)), hashfxn=stable_hash,
    )
    nodes = np.fromiter(model.wv.index_to_key, dtype=np.int64, count=len(model.wv.index_to_key))
    features[nodes] = model.wv.vectors
    return features


# --- The same objective trained on BLAS: co-occurrence counts, full-batch steps ------------------

#: Negative samples drawn per step for the count-based trainer's negative term, shared by every node
#: (so the term is three ``S x SHARED_NEGATIVES x d`` matrix products on BLAS, not gathers).
SHARED_NEGATIVES = 64
#: Up to this many (i, j) cells, and no more cells than the walks have tokens, pair counts are
#: tallied in a dense array (8 bytes a cell); else by sorting the pair keys (on the three-room's
#: 4,514 states the dense table of 2 x 10^7 cells took 0.66 s a call against 0.04 s sorted).
DENSE_COUNTS_LIMIT = 1 << 25
#: Slots of the noise table (word2vec uses 1e8 for vocabularies of millions of words).
UNIGRAM_TABLE = 1 << 20
#: Pairs scored per block (bounds the gathered ``block x dim`` arrays).
PAIR_BLOCK = 1 << 17
#: Up to this many nodes, all scores ``W C^T`` come from one matrix product (BLAS); beyond, gathers.
DENSE_SCORES_LIMIT = 2048


def window_weights(window: int) -> np.ndarray:
    """``omega_r = (window - r + 1) / window`` for ``r = 1..window``.

    word2vec's dynamic window draws each centre's reach ``b`` uniformly from ``1..window``;
    a context ``r`` steps away is inside it with probability ``omega_r``.  Counting every
    pair with that weight is the expectation of the draw, so no random number is needed.
    """
    r = np.arange(1, int(window) + 1)
    return (window - r + 1) / window


def keep_probability(frequency: np.ndarray, sample: float) -> np.ndarray:
    """word2vec's down-sampling: a token of relative frequency ``f`` is kept with probability
    ``min(1, (sqrt(f / s) + 1) s / f)`` (gensim's formula; 1 for ``f <= s``)."""
    if sample <= 0:
        return np.ones_like(frequency)
    f = np.maximum(frequency, np.finfo(float).tiny)
    return np.minimum(1.0, (np.sqrt(f / sample) + 1.0) * sample / f)


def cooccurrence_counts(walks: np.ndarray, n_nodes: int, window: int, sample: float = 1e-3):
    """The expected skip-gram pair counts ``#(i, j)`` of ``walks`` as a symmetric CSR matrix.

    ``#(i, j) = sum_r omega_r * (number of times j is r steps before or after i) * k_i k_j``,
    with ``omega_r`` of :func:`window_weights` and ``k`` the keep probabilities of
    :func:`keep_probability` (the expectation of word2vec's down-sampling, the window not
    stretched over dropped tokens).  Also returns the token counts of every node.  ``PAD``
    entries (the end of a walk shorter than its row) are no token and pair with nothing.
    """
    import scipy.sparse as sp

    walks = np.asarray(walks, dtype=np.int64)
    real = walks != PAD
    tokens = np.bincount(walks[real], minlength=n_nodes).astype(float)
    keep = keep_probability(tokens / max(tokens.sum(), 1.0), sample)
    dense = n_nodes * n_nodes <= min(DENSE_COUNTS_LIMIT, walks.size)
    total = np.zeros(n_nodes * n_nodes) if dense else None
    C = sp.csr_matrix((n_nodes, n_nodes))
    for r, weight in enumerate(window_weights(window)[: max(walks.shape[1] - 1, 0)], start=1):
        keys = (walks[:, :-r] * n_nodes + walks[:, r:])[real[:, :-r] & real[:, r:]]  # j r after i: i n + j
        if dense:
            total += weight * np.bincount(keys, minlength=total.size)
        else:
            keys, times = np.unique(keys, return_counts=True)
            C = C + sp.csr_matrix((weight * times, (keys // n_nodes, keys % n_nodes)), shape=(n_nodes, n_nodes))
    if dense:
        keys = np.flatnonzero(total)
        C = sp.csr_matrix((total[keys], (keys // n_nodes, keys % n_nodes)), shape=(n_nodes, n_nodes))
    C = sp.csr_matrix(C + C.T)  # a context r steps after i, or before
    C = sp.csr_matrix(sp.diags(keep) @ C @ sp.diags(keep))
    C.eliminate_zeros()
    return C, tokens


def unigram_table(tokens: np.ndarray, size: int = UNIGRAM_TABLE) -> np.ndarray:
    """word2vec's noise table: node ``j`` fills ``~ size * P_n(j)`` slots, ``P_n(j) ~ tokens_j^0.75``;
    a uniform slot is then a draw from ``P_n`` (exact up to the rounding of the slot counts)."""
    law = tokens ** 0.75
    ends = np.rint(np.cumsum(law) / law.sum() * size).astype(np.int64)
    return np.repeat(np.arange(tokens.size), np.diff(ends, prepend=0))


def _pair_scores(W: np.ndarray, Cv: np.ndarray, rows: np.ndarray, cols: np.ndarray,
                 scores: np.ndarray | None = None) -> np.ndarray:
    """``W[rows[m]] . Cv[cols[m]]`` for every pair: read from ``scores = W C^T`` when given, else in blocks."""
    if scores is not None:
        return scores.ravel().take(rows * scores.shape[1] + cols)
    out = np.empty(rows.size, dtype=W.dtype)
    for lo in range(0, rows.size, PAIR_BLOCK):
        hi = lo + PAIR_BLOCK
        out[lo:hi] = np.einsum("ij,ij->i", W.take(rows[lo:hi], axis=0), Cv.take(cols[lo:hi], axis=0))
    return out


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * x))


def sgns_objective(W: np.ndarray, Cv: np.ndarray, counts, tokens: np.ndarray, negative: int) -> float:
    """The loss the count engine descends, exactly (no sampled negatives): the mean over nodes
    with pairs of ``-(sum_j #(i, j) log s(w_i . c_j) / #(i) + negative E_{j ~ P_n} log s(-w_i . c_j))``.

    Dense (``n x n`` scores): for diagnostics (``bench/bench_sgns_convergence.py``), not training.
    """
    import scipy.sparse as sp

    P = sp.csr_matrix(counts, dtype=float)
    pair_total = np.asarray(P.sum(axis=1)).ravel()
    active = pair_total > 0
    noise = tokens ** 0.75 / (tokens ** 0.75).sum()
    scores = W.astype(float) @ Cv.astype(float).T
    coo = P.tocoo()
    positive = np.bincount(coo.row, coo.data * -np.logaddexp(0.0, -scores[coo.row, coo.col]), minlength=W.shape[0])
    negatives = -np.logaddexp(0.0, scores) @ noise
    per_node = positive[active] / pair_total[active] + negative * negatives[active]
    return float(-per_node.mean())


def sgns_from_counts(counts, tokens: np.ndarray, dim: int, negative: int, steps: int,
                     rng: np.random.Generator, lr: float = 0.2, trace: list | None = None) -> np.ndarray:
    """Input vectors maximising the skip-gram negative-sampling objective summed over a corpus.

    With pair counts ``#(i, j)``, ``#(i) = sum_j #(i, j)`` and the noise law
    ``P_n(j) ~ tokens_j^0.75`` (word2vec's), the corpus objective of SGNS is
    (Levy & Goldberg 2014, eq. 2)

        L = sum_ij #(i, j) log s(w_i . c_j) + negative * sum_i #(i) E_{j ~ P_n} log s(-w_i . c_j).

    Each step is one full-batch gradient step on all of it: the positive term exactly
    over the nonzero counts (sparse matrix products), the expectation over ``P_n`` by
    ``SHARED_NEGATIVES`` draws from the Generator (:func:`unigram_table`), the same for every
    node (an unbiased estimate of each node's expectation; three dense products).  Each node's
    gradient is divided by its ``#(i)`` (the mean over its pairs), and the step is Adam's with
    ``lr`` decaying linearly to zero, as word2vec's rate does.  ``lr = 0.2`` and node2vec's 200
    steps were chosen by the convergence of the objective (:func:`sgns_objective`; REPRODUCTION.md):
    with the earlier 0.05 and 50 steps it ended at 1.15-3x its 800-step value at d = 4-32.  Initial vectors: word2vec's, input
    ``U(-0.5/d, 0.5/d)``, context zero.  float32, one BLAS thread, a Generator: same
    Generator state, same vectors, whatever the machine's thread count.

    ``trace``: a list to which :func:`sgns_objective` is appended before the first step and
    after every step (costs a dense ``n x n`` product a step: diagnostics only).
    """
    import scipy.sparse as sp
    from threadpoolctl import threadpool_limits

    n = tokens.size
    P = sp.csr_matrix(counts, dtype=np.float32)
    P.sum_duplicates()
    P.sort_indices()
    rows = np.repeat(np.arange(n), np.diff(P.indptr))
    cols = P.indices.astype(np.int64)
    pair_total = np.asarray(P.sum(axis=1, dtype=float)).ravel()
    active = (pair_total > 0).astype(np.float32)[:, None]
    pos_coef = (P.data / pair_total[rows]).astype(np.float32)
    pos = P.copy()                      # its data, dL/ds over #(i), rewritten every step
    table = unigram_table(tokens)
    neg_scale = np.float32(negative / SHARED_NEGATIVES)
    W = rng.uniform(-0.5 / dim, 0.5 / dim, (n, dim)).astype(np.float32)
    Cv = np.zeros((n, dim), dtype=np.float32)
    moments = [np.zeros_like(W) for _ in range(4)]
    dense = n <= DENSE_SCORES_LIMIT
    with threadpool_limits(limits=1):
        if trace is not None:
            trace.append(sgns_objective(W, Cv, P, tokens, negative))
        for step in range(int(steps)):
            noise = table[rng.integers(table.size, size=SHARED_NEGATIVES)]   # draws from P_n, shared by all i
            scores = W @ Cv.T if dense else None
            # Coefficients of dL/ds over #(i): a pair's 1 - s(s), a negative's -s(s).
            pos.data = pos_coef * (1 - _sigmoid(_pair_scores(W, Cv, rows, cols, scores)))
            C_noise = Cv[noise]
            neg = (-neg_scale) * _sigmoid(W @ C_noise.T) * active                  # n x SHARED_NEGATIVES
            grad_W = pos @ Cv + neg @ C_noise
            grad_C = pos.T @ W
            np.add.at(grad_C, noise, neg.T @ W)
            rate = np.float32(lr * (1.0 - step / steps))
            adam_step(W, grad_W, moments[0], moments[1], step + 1, rate, ascend=True)
            adam_step(Cv, grad_C, moments[2], moments[3], step + 1, rate, ascend=True)
            if trace is not None:
                trace.append(sgns_objective(W, Cv, P, tokens, negative))
    W[pair_total == 0] = 0.0
    return W.astype(float)
