"""state2vec (thesis §5.3, eq. 5.9-5.11; Madjiheurem & Toni 2019).

State-action embeddings learned from exploratory trajectories
``L = ((s_0, a_0), ..., (s_n, a_n))`` of the random policy.  Every successor of a pair
is a neighbour (eq. 5.9-5.10),

    max_Phi  sum_L sum_i log P(N(s_i, a_i) | Phi(s_i, a_i)),
    P(N(s_i, a_i) | Phi(s_i, a_i)) = prod_{j > i} P((s_j, a_j) | Phi(s_i, a_i)),
    P((s_j, a_j) | Phi(s_i, a_i)) = gamma^(j-i) sigma(Phi'(s_j, a_j) . Phi(s_i, a_i))     (5.11)

with the normalisation replaced by negative sampling, as in node2vec: ``negative``
tokens drawn from the unigram^0.75 distribution count as non-neighbours,
``log sigma(-Phi'(n) . Phi(s_i, a_i))``.  As in word2vec and node2vec implementations,
centre (``Phi``) and context (``Phi'``) vectors are separate; the features are ``Phi``.

**What is optimised.**  Taken literally, eq. 5.11 makes ``gamma^(j-i)`` a factor of the
likelihood, so ``log gamma^(j-i)`` is an additive constant: it changes no gradient, and
the literal objective weighs every successor within the horizon equally
(``weighting = "uniform"``).  The text's intent ("neighbours further in time should be
further discounted") is met by the default ``weighting = "discounted"``: read
``gamma^(j-i)`` as the probability that ``(s_j, a_j)`` belongs to the neighbourhood (a
geometric horizon, the discounting of the SR) and ``sigma`` as the model's probability
of it; the expected log-likelihood of eq. 5.9-5.10 over such neighbourhoods is then

    J(Phi) = sum_L sum_i sum_{1 <= j-i <= H} w_(j-i) [log sigma(Phi'_j . Phi_i)
             + negative * E_{n ~ q} log sigma(-Phi'_n . Phi_i)],   w_k = gamma^k,

(``w_k = 1`` for ``"uniform"``), cut at the horizon ``H`` (``gamma^H`` of the weight
dropped).  The trainer is plain SGD (word2vec's linearly decaying step) on pairs
sampled so that their expected gradient is ``grad J``: for every position ``i``,
``samples`` offsets ``k`` are drawn with ``P(k) = w_k / sum_{k'<=H} w_k'`` and those past
the end of the trajectory dropped, so pair ``(i, i+k)`` is used ``samples w_k / Z``
times per epoch in expectation, ``Z`` a constant.  (Word2vec's windows would instead
weigh offset ``k`` by ``(H - k + 1) / H``.)  :func:`expected_loss` evaluates ``-J`` exactly
(negatives in expectation, from the weighted co-occurrence counts); the tests check
that the offsets follow ``w_k / Z`` and that ``-J`` falls over training.

**Trajectories.**  ``num_walks`` walks of ``walk_length`` steps of the random policy
(§5.4: 300 walks of 100 steps, gamma 0.8), or the walks of a given sample set ``data``
(GRPI's ``embed(D, d)``), cut where they enter a terminal state:
the terminal state ends its trajectory, paired with an action drawn from the policy,
and the restarted walk is a new trajectory (no neighbours across the reset).

**Work** is bounded before it is done: per-parameter bounds do not cap the product
walks x length x samples x epochs x (1 + negative) x d, so :func:`state2vec_cost` estimates
the seconds and bytes of a training from the corpus size and the settings, and
:func:`check_state2vec_budget` refuses (InputError, the estimate in the message) what exceeds
:data:`TRAINING_BUDGET_SECONDS` or :data:`BUDGET_BYTES`, for the app and the CLI alike.

**State features** (for value fitting): ``phi(s) = sum_a pi(a|s) Phi(s, a)`` over the
pairs that occur in the data, ``pi`` renormalised over them (the features of
``V_pi(s) = sum_a pi(a|s) Q_pi(s, a)`` under the sampling policy); a state that never
occurs gets the zero vector.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _lazy as lazy
from ..errors import InputError
from ..mdp import FiniteMDP
from ..sampling import Transitions, random_walks
from .registry import Method, Param, register

sp = lazy.module("scipy.sparse")
expit = lazy.function("scipy.special", "expit")

#: Pairs per SGD step (their gradients are summed, Hogwild-style, as one update) ...
BATCH = 2048
#: ... and at most this many per token of the vocabulary: a token drawn ``c`` times in one
#: step moves ``c`` times as far as one SGD step, so on a small vocabulary (a 3 x 3 maze
#: has 36 tokens, ~57 per batch of 2048) a full batch diverged to NaN.
BATCH_PER_TOKEN = 8
#: (a floor that keeps the tiniest vocabularies from taking thousands of tiny steps).
MIN_BATCH = 256
#: word2vec's final step size, as a fraction of the initial one.
MIN_LR_FRACTION = 1e-4
NOISE_POWER = 0.75
TABLE_SIZE = 1 << 20

#: Seconds per sampled pair, ``a + b * (1 + negative) * dim``, measured on the quiet 2-core machine (load < 1, bench/bench_estimates.py) and doubled, so a busy machine's
#: slower runs stay near the estimate
#: (four-room, 300 walks x 100 steps, 5 samples x 5 epochs: ~1 us per pair at d = 10, ~2 us at
#: d = 100 measured; tests/test_work_estimates.py).
PAIR_SECONDS = (1.75e-6, 4e-9)
#: Bytes per pair kept for training (centre and context tokens, int64, every epoch drawn up front)
#: and per pair while one epoch is drawn (positions, offsets, uniforms, masks, gathers).
PAIR_BYTES = 16
DRAW_BYTES = 72
#: One training's budget (the README's limits table): the thesis's §5.4 settings (300 walks of
#: 100 steps, 5 epochs) at d = 200 on the largest maze fit; a request that does not is refused.
TRAINING_BUDGET_SECONDS = 60.0
BUDGET_BYTES = 2**30


@dataclass(frozen=True, eq=False)
class Corpus:
    """Trajectories as one token array: token ``s * A + a``; ``end[i]`` ends ``i``'s trajectory."""

    tokens: np.ndarray
    end: np.ndarray
    n_states: int
    n_actions: int

    @property
    def vocabulary(self) -> int:
        return self.n_states * self.n_actions


def corpus_from_walks(mdp: FiniteMDP, n_walks: int, walk_length: int, rng: np.random.Generator,
                      policy: np.ndarray | None = None) -> Corpus:
    """Random-policy walks cut into trajectories at terminal states (module docstring)."""
    pi = mdp.uniform_policy() if policy is None else np.asarray(policy, float)
    return corpus_from_transitions(mdp, random_walks(mdp, n_walks, walk_length, rng, pi), rng, pi)


def corpus_from_transitions(mdp: FiniteMDP, data: Transitions, rng: np.random.Generator,
                            policy: np.ndarray | None = None) -> Corpus:
    """The trajectories of a sample set: ``data`` cut at terminal states and where its
    ``episode`` changes; a terminal state closes its trajectory with an action drawn
    from ``policy`` (default the random policy), as in the module docstring."""
    pi = mdp.uniform_policy() if policy is None else np.asarray(policy, float)
    A = mdp.n_actions
    into_terminal = np.flatnonzero(mdp.terminal[data.s_next])
    last_actions = np.array([rng.choice(A, p=pi[s]) for s in data.s_next[into_terminal]], dtype=np.int64)
    tokens = np.insert(data.s * A + data.a, into_terminal + 1, data.s_next[into_terminal] * A + last_actions)
    # Original step t moves right by the number of terminal tokens inserted before it.
    position = np.arange(len(data)) + np.searchsorted(into_terminal, np.arange(len(data)), side="left")
    starts = np.zeros(tokens.shape[0] + 1, dtype=bool)
    starts[0] = True
    starts[position[1:][data.episode[1:] != data.episode[:-1]]] = True
    starts[into_terminal + np.arange(into_terminal.shape[0]) + 2] = True
    starts = starts[:-1]
    boundaries = np.append(np.flatnonzero(starts)[1:], tokens.shape[0])
    end = boundaries[np.cumsum(starts) - 1]
    return Corpus(tokens.astype(np.int64), end.astype(np.int64), mdp.n_states, A)


def offset_weights(discount: float, horizon: int, weighting: str) -> np.ndarray:
    """``w_k`` for ``k = 1..H``: ``gamma^k`` ("discounted") or 1 ("uniform")."""
    k = np.arange(1, horizon + 1)
    return discount ** k if weighting == "discounted" else np.ones(horizon)


def cooccurrence(corpus: Corpus, weights: np.ndarray) -> sp.csr_matrix:
    """``N[u, v] = sum`` of ``w_(j-i)`` over pairs with centre token ``u`` and successor ``v``."""
    rows, cols, vals = [], [], []
    n = corpus.tokens.shape[0]
    for k, w in enumerate(weights, start=1):
        i = np.arange(n - k)
        ok = i + k < corpus.end[i]
        rows.append(corpus.tokens[i[ok]])
        cols.append(corpus.tokens[i[ok] + k])
        vals.append(np.full(int(ok.sum()), w))
    V = corpus.vocabulary
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(V, V))


def noise_distribution(corpus: Corpus) -> np.ndarray:
    """Unigram^0.75 over tokens (word2vec's negative-sampling distribution)."""
    counts = np.bincount(corpus.tokens, minlength=corpus.vocabulary).astype(float) ** NOISE_POWER
    return counts / counts.sum()


def expected_loss(W_in: np.ndarray, W_out: np.ndarray, counts: sp.csr_matrix, noise: np.ndarray,
                  negative: int) -> float:
    """``-J / sum(N)``: the objective of the module docstring, negatives in expectation."""
    X = W_in @ W_out.T
    pos = counts.tocoo()
    positive = np.sum(pos.data * -np.logaddexp(0.0, -X[pos.row, pos.col]))
    centre_weight = np.asarray(counts.sum(axis=1)).ravel()
    negatives = negative * centre_weight @ (-np.logaddexp(0.0, X) @ noise)
    return float(-(positive + negatives) / counts.sum())


def _scatter(index: np.ndarray, coefficient: np.ndarray, rows: np.ndarray, size: int) -> np.ndarray:
    """``out[index[b, k]] += coefficient[b, k] * rows[b]``, summed over duplicates.

    A sparse ``size x B`` matrix times ``rows``: faster than ``np.add.at`` and never
    forms the ``B x k x d`` array of products."""
    B, k = index.shape
    m = sp.csr_matrix((coefficient.ravel(), (index.ravel(), np.repeat(np.arange(B), k))), shape=(size, B))
    return m @ rows


def sample_pairs(corpus: Corpus, weights: np.ndarray, samples: int,
                 rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(centre tokens, context tokens, offsets)``: ``samples`` offsets per position, ``P(k) ∝ w_k``."""
    n = corpus.tokens.shape[0]
    centres = np.repeat(np.arange(n), samples)
    cdf = np.cumsum(weights) / np.sum(weights)
    offsets = 1 + np.minimum(np.searchsorted(cdf, rng.random(centres.shape[0]), side="right"), len(weights) - 1)
    ok = centres + offsets < corpus.end[centres]
    centres, offsets = centres[ok], offsets[ok]
    return corpus.tokens[centres], corpus.tokens[centres + offsets], offsets


def state2vec_cost(n_tokens: int, vocabulary: int, dim: int, negative: int = 5, samples: int = 5,
                   epochs: int = 5, track_loss: bool = False) -> tuple[float, int]:
    """Estimated ``(seconds, peak bytes)`` of :func:`train_state2vec` on a corpus of ``n_tokens``.

    ``P = n_tokens * samples`` pairs per epoch at most (offsets past a trajectory's end are
    dropped): seconds ``epochs * P * (a + b * (1 + negative) * dim)`` (:data:`PAIR_SECONDS`);
    bytes ``epochs * P * PAIR_BYTES + P * DRAW_BYTES`` plus the unigram table (int64,
    :data:`TABLE_SIZE`), the two ``V x dim`` float32 embeddings, one batch's gathered context
    vectors and, with ``track_loss``, the ``V x V`` score matrices."""
    pairs = float(n_tokens) * samples
    a, b = PAIR_SECONDS
    seconds = epochs * pairs * (a + b * (1 + negative) * dim)
    batch = BATCH * (1 + negative) * (2 * 4 * dim + 4 * 8)
    memory = (epochs * pairs * PAIR_BYTES + pairs * DRAW_BYTES + 8 * (TABLE_SIZE + vocabulary)
              + 2 * 4 * vocabulary * dim + batch + (3 * 8 * float(vocabulary) ** 2 if track_loss else 0))
    return float(seconds), int(min(memory, 2.0**62))


def check_state2vec_budget(n_tokens: int, vocabulary: int, dim: int, negative: int = 5, samples: int = 5,
                           epochs: int = 5, track_loss: bool = False) -> None:
    """InputError, with the estimate, when :func:`state2vec_cost` exceeds the budget."""
    seconds, memory = state2vec_cost(n_tokens, vocabulary, dim, negative, samples, epochs, track_loss)
    if seconds <= TRAINING_BUDGET_SECONDS and memory <= BUDGET_BYTES:
        return
    raise InputError(
        f"state2vec on {n_tokens:,} trajectory steps x {samples} samples x {epochs} epochs x "
        f"{1 + negative} contexts at d = {dim} would take about {seconds:,.0f} s and {memory / 2**20:,.0f} MB, "
        f"over its budget of {TRAINING_BUDGET_SECONDS:g} s and {BUDGET_BYTES / 2**20:,.0f} MB: use fewer or shorter "
        "walks, fewer epochs, samples or negatives, or a smaller dimension.")


def train_state2vec(corpus: Corpus, dim: int, rng: np.random.Generator, discount: float = 0.8,
                    horizon: int = 20, weighting: str = "discounted", negative: int = 5,
                    samples: int = 5, epochs: int = 5, lr: float = 0.025,
                    track_loss: bool = False) -> tuple[np.ndarray, np.ndarray, list[float]]:
    """SGD with negative sampling on sampled pairs (module docstring).

    Returns ``(Phi, Phi', losses)``; with ``track_loss`` the exact :func:`expected_loss`
    before training and after each epoch (``O(V^2 d)`` each), else ``[]``.  Refused
    (:func:`check_state2vec_budget`) before any work when over the budget.
    """
    V = corpus.vocabulary
    check_state2vec_budget(corpus.tokens.shape[0], V, dim, negative, samples, epochs, track_loss)
    weights = offset_weights(discount, horizon, weighting)
    noise = noise_distribution(corpus)
    # word2vec's unigram table: uniform draws from it follow ``noise`` to 1 / TABLE_SIZE.
    table = np.repeat(np.arange(V), np.round(noise * TABLE_SIZE).astype(np.int64))
    # float32 halves the memory traffic of the gathers, as word2vec's reals do.
    W_in = ((rng.random((V, dim)) - 0.5) / dim).astype(np.float32)
    W_out = np.zeros((V, dim), dtype=np.float32)
    counts = cooccurrence(corpus, weights) if track_loss else None
    losses = [expected_loss(W_in, W_out, counts, noise, negative)] if track_loss else []
    epoch_pairs = [sample_pairs(corpus, weights, samples, rng)[:2] for _ in range(epochs)]
    total = sum(u.shape[0] for u, _ in epoch_pairs)
    done = 0
    batch = min(BATCH, max(MIN_BATCH, BATCH_PER_TOKEN * V))
    for u_all, v_all in epoch_pairs:
        order = rng.permutation(u_all.shape[0])
        for lo in range(0, order.shape[0], batch):
            pick = order[lo:lo + batch]
            u, v = u_all[pick], v_all[pick]
            neg = table[rng.integers(0, table.shape[0], size=(pick.shape[0], negative))]
            step = lr * max(MIN_LR_FRACTION, 1.0 - done / total)
            done += pick.shape[0]
            contexts = np.concatenate([v[:, None], neg], axis=1)          # B x (1 + negative)
            wu, cc = W_in[u], W_out[contexts]
            # d/dx log sigma(x) for the true successor, d/dx log sigma(-x) for the negatives.
            g = -expit(np.einsum("bkd,bd->bk", cc, wu))
            g[:, 0] += 1.0
            grad_in = np.einsum("bk,bkd->bd", g, cc)
            W_out += _scatter(contexts, step * g, wu, V)
            W_in += _scatter(u[:, None], np.full((u.shape[0], 1), step), grad_in, V)
        if not (np.all(np.isfinite(W_in)) and np.all(np.isfinite(W_out))):
            raise InputError(f"state2vec: the embedding diverged at lr {lr}; try a smaller learning rate.")
        if track_loss:
            losses.append(expected_loss(W_in, W_out, counts, noise, negative))
    return W_in, W_out, losses


def state_features_from_pairs(Phi: np.ndarray, corpus: Corpus, policy: np.ndarray) -> np.ndarray:
    """``phi(s) = sum_a pi(a|s) Phi(s, a)`` over the pairs seen, ``pi`` renormalised; 0 if unseen."""
    S, A = corpus.n_states, corpus.n_actions
    seen = (np.bincount(corpus.tokens, minlength=S * A) > 0).reshape(S, A)
    w = np.asarray(policy, float) * seen
    total = w.sum(axis=1, keepdims=True)
    w = np.divide(w, total, out=np.zeros_like(w), where=total > 0)
    return np.einsum("sa,sad->sd", w, Phi.reshape(S, A, -1))


def _train(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict,
           data: Transitions | None = None) -> tuple[np.ndarray, Corpus]:
    if data is None:
        # The corpus has at least num_walks x walk_length tokens: refuse before sampling them.
        check_state2vec_budget(params["num_walks"] * params["walk_length"], mdp.n_states * mdp.n_actions, dim,
                               params["negative"], params["samples"], params["epochs"])
        corpus = corpus_from_walks(mdp, params["num_walks"], params["walk_length"], rng)
    else:
        corpus = corpus_from_transitions(mdp, data, rng)
    Phi = train_state2vec(corpus, dim, rng, params["discount"], params["horizon"], params["weighting"],
                          params["negative"], params["samples"], params["epochs"], params["lr"])[0]
    return Phi, corpus


def state_action_embeddings(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict,
                            data: Transitions | None = None) -> np.ndarray:
    """``Phi(s, a)`` as an ``(S * A) x dim`` array, row ``s * A + a`` (for LSPI, eq. 5.12);
    trained on the trajectories of ``data`` when given, else on fresh random walks."""
    return _train(mdp, dim, rng, params, data)[0]


def state2vec_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict,
                       data: Transitions | None = None) -> np.ndarray:
    """State features: the policy-weighted mean of the state-action embeddings."""
    Phi, corpus = _train(mdp, dim, rng, params, data)
    return state_features_from_pairs(Phi, corpus, mdp.uniform_policy())


STATE2VEC = register(Method(
    name="state2vec",
    label="state2vec",
    description="State-action embeddings from random-policy trajectories, every successor a "
                "neighbour discounted by gamma^(j-i) (§5.3); states average their actions.",
    build=state2vec_features,
    uses_data=True,
    params=(
        Param("num_walks", 300, "Number of random walks sampled (state2vec §5.4: 300).", int, low=1, high=3000),
        Param("walk_length", 100, "Steps per random walk (state2vec §5.4: 100).", int, low=1, high=1000),
        Param("discount", 0.8, "state2vec discount gamma of eq. 5.11 (§5.4: 0.8).", float, low=0.0,
              high=1.0, low_open=True),
        Param("horizon", 20, "state2vec: successors at most this many steps ahead are neighbours "
              "(gamma^20 = 1% of the weight at gamma 0.8).", int, low=1, high=200),
        Param("weighting", "discounted", "state2vec pair weights: 'discounted' (gamma^(j-i)) or "
              "'uniform' (eq. 5.11 read literally: log gamma^(j-i) is a constant).", str,
              choices=("discounted", "uniform")),
        Param("negative", 5, "Negative samples per positive pair.", int, low=1, high=50),
        Param("samples", 5, "state2vec: successor pairs drawn per trajectory position per epoch.", int, low=1, high=50),
        Param("epochs", 5, "Training epochs (full passes over the data).", int, low=1, high=100),
        Param("lr", 0.025, "Initial learning rate (state2vec: SGD, linearly decayed as word2vec).",
              float, low=0.0, low_open=True, high=1.0),
    ),
))
