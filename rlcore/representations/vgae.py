"""Variational graph auto-encoder (thesis §4.1.3.4, eq. 4.7-4.9; Kipf & Welling 2016).

Encoder: a two-layer GCN with ``A_hat = D~^-1/2 (A + I) D~^-1/2`` and featureless input
``X = I`` (as in the paper), so the first layer is ``H = ReLU(A_hat W_0)`` and

    mu = A_hat H W_mu,    log sigma = A_hat H W_sigma                       (eq. 4.7)

Reparameterisation ``Z = mu + sigma * eps``, ``eps ~ N(0, I)`` drawn from the method's
Generator; decoder ``p(A_ij = 1 | z_i, z_j) = sigmoid(z_i . z_j)`` (eq. 4.8).  The loss
is the negative ELBO (eq. 4.9) as the reference implementation computes it:

    loss = norm * mean_ij BCE_w(Z Z^T, A + I)
           - (1 / 2N) mean_i sum_k (1 + 2 log sigma_ik - mu_ik^2 - sigma_ik^2),

with positive weight ``pos_weight = (N^2 - E) / E`` on the edges (``E = sum A``) and
``norm = N^2 / (2 (N^2 - E))``.  Gradients are analytic (:func:`loss_and_gradients`,
checked against finite differences in the tests); parameters follow Adam; weights
start Glorot-uniform; the features are ``mu`` after training.

The adjacency the GCN propagates with (``adjacency``): ``"unweighted"`` (default), the
binary ``A = [W > 0]``, as §4.1.3.4 ("an undirected and unweighted graph") and the
VGAE paper state; or ``"weighted"``, the state graph's weights (transition
probabilities on the ground-truth graph: 0.9, 0.2 into difficult cells; 1 on the
estimated one).  The reconstruction target is the unweighted edge set ``A > 0`` plus
self-loops under both, as in the paper.  Choices where the thesis is silent: hidden size 32, 200 epochs, learning rate 0.01 (the paper's
defaults); dimension ``d`` = the latent size (the paper's 16).  The decoder is dense,
``O(N^2 d)`` per epoch, as in the paper.  Isolated states (unvisited in an estimated
graph) only see themselves through ``A + I``; they get a ``mu`` of their own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _lazy as lazy
from ..adam import adam_step
from ..errors import InputError
from ..mdp import FiniteMDP
from ..sampling import Transitions
from .common import GRAPH_PARAMS, state_graph
from .registry import Method, Param, register

sp = lazy.module("scipy.sparse")
expit = lazy.function("scipy.special", "expit")

PARAM_NAMES = ("W0", "W_mu", "W_sigma")

#: The dense decoder costs O(N^2 d) per epoch: 1,000 states train in about 15 s here
#: (1,600 in 30 s, the 4,514-state three-room in minutes), so larger graphs are refused.
MAX_STATES = 1_000


@dataclass(frozen=True, eq=False)
class VGAEProblem:
    """What the loss needs besides the weights: ``A_hat``, targets, BCE weights."""

    A_hat: sp.csr_matrix
    target: np.ndarray
    pos_weight: float
    norm: float


def gcn_propagation(W: sp.spmatrix) -> sp.csr_matrix:
    """``A_hat = D~^-1/2 (A + I) D~^-1/2`` with ``D~`` the degrees of ``A + I``."""
    A = sp.csr_matrix(W, dtype=float) + sp.identity(W.shape[0], format="csr")
    inv_sqrt = 1.0 / np.sqrt(np.asarray(A.sum(axis=1)).ravel())
    return sp.csr_matrix(sp.diags(inv_sqrt) @ A @ sp.diags(inv_sqrt))


ADJACENCIES = ("unweighted", "weighted")


def propagation_adjacency(W: sp.spmatrix, adjacency: str = "unweighted") -> sp.csr_matrix:
    """The adjacency the GCN uses: binary ``[W > 0]`` (``"unweighted"``) or ``W`` itself."""
    if adjacency not in ADJACENCIES:
        raise InputError(f"The VGAE adjacency must be one of {', '.join(ADJACENCIES)}; got {adjacency!r}.")
    W = sp.csr_matrix(W, dtype=float)
    return (W > 0).astype(float).tocsr() if adjacency == "unweighted" else W


def vgae_problem(W: sp.spmatrix, adjacency: str = "unweighted") -> VGAEProblem:
    """The VGAE's fixed data for the graph ``W`` (see module docstring)."""
    n = W.shape[0]
    edges = (sp.csr_matrix(W) > 0).astype(float)
    E = float(edges.sum())
    target = edges.toarray() + np.eye(n)
    pos_weight = (n * n - E) / E if E > 0 else 1.0
    A_hat = gcn_propagation(propagation_adjacency(W, adjacency))
    return VGAEProblem(A_hat, target, pos_weight, n * n / (2.0 * (n * n - E)))


def glorot(rng: np.random.Generator, fan_in: int, fan_out: int) -> np.ndarray:
    limit = np.sqrt(6.0 / (fan_in + fan_out))
    return rng.uniform(-limit, limit, size=(fan_in, fan_out))


def _softplus(x: np.ndarray) -> np.ndarray:
    return np.logaddexp(0.0, x)


def encode(problem: VGAEProblem, params: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(pre-activation of layer 1, A_hat H, mu, log sigma)``."""
    pre = problem.A_hat @ params["W0"]
    AH = problem.A_hat @ np.maximum(pre, 0.0)
    return pre, AH, AH @ params["W_mu"], AH @ params["W_sigma"]


def loss_and_gradients(problem: VGAEProblem, params: dict, eps: np.ndarray) -> tuple[float, dict]:
    """Negative ELBO (module docstring) for noise ``eps`` and its gradient w.r.t. each weight."""
    pre, AH, mu, log_sigma = encode(problem, params)
    sigma = np.exp(log_sigma)
    Z = mu + sigma * eps
    logits = Z @ Z.T
    y, pw, n = problem.target, problem.pos_weight, mu.shape[0]
    # TF's weighted_cross_entropy_with_logits: pw y softplus(-x) + (1 - y) softplus(x).
    bce = pw * y * _softplus(-logits) + (1.0 - y) * _softplus(logits)
    recon = problem.norm * bce.mean()
    kl = (0.5 / n) * np.mean(np.sum(1.0 + 2.0 * log_sigma - mu ** 2 - sigma ** 2, axis=1))
    p = expit(logits)
    G = problem.norm / (n * n) * (pw * y * (p - 1.0) + (1.0 - y) * p)
    dZ = (G + G.T) @ Z
    d_mu = dZ + mu / (n * n)
    d_log_sigma = dZ * sigma * eps + (sigma ** 2 - 1.0) / (n * n)
    d_AH = d_mu @ params["W_mu"].T + d_log_sigma @ params["W_sigma"].T
    d_pre = (problem.A_hat.T @ d_AH) * (pre > 0)
    grads = {"W0": np.asarray(problem.A_hat.T @ d_pre), "W_mu": AH.T @ d_mu, "W_sigma": AH.T @ d_log_sigma}
    return float(recon - kl), grads


def train_vgae(W: sp.spmatrix, dim: int, rng: np.random.Generator, hidden: int = 32,
               epochs: int = 200, lr: float = 0.01, adjacency: str = "unweighted") -> tuple[np.ndarray, list[float]]:
    """Train the VGAE on ``W`` with Adam; returns ``(mu, loss per epoch)``."""
    problem = vgae_problem(W, adjacency)
    n = W.shape[0]
    params = {"W0": glorot(rng, n, hidden), "W_mu": glorot(rng, hidden, dim), "W_sigma": glorot(rng, hidden, dim)}
    m = {k: np.zeros_like(v) for k, v in params.items()}
    v = {k: np.zeros_like(v) for k, v in params.items()}
    history = []
    for step in range(1, epochs + 1):
        loss, grads = loss_and_gradients(problem, params, rng.standard_normal((n, dim)))
        history.append(loss)
        for k in PARAM_NAMES:
            adam_step(params[k], grads[k], m[k], v[k], step, lr)
        if not np.isfinite(loss):
            raise InputError(f"VGAE: the training diverged at lr {lr}; try a smaller learning rate.")
    mu = encode(problem, params)[2]
    if not np.all(np.isfinite(mu)):
        raise InputError(f"VGAE: the training diverged at lr {lr}; try a smaller learning rate.")
    return mu, history


def vgae_features(mdp: FiniteMDP, dim: int, rng: np.random.Generator, params: dict,
                  data: Transitions | None = None) -> np.ndarray:
    """``mu`` of a VGAE trained on the ground-truth or estimated state graph."""
    if mdp.n_states > MAX_STATES:
        raise InputError(f"VGAE's dense decoder handles at most {MAX_STATES} states; this environment has "
                         f"{mdp.n_states}.")
    W = state_graph(mdp, params, rng, data)
    return train_vgae(W, dim, rng, params["hidden"], params["epochs"], params["lr"], params["adjacency"])[0]


VGAE = register(Method(
    name="vgae",
    label="Variational graph auto-encoder",
    description="Means of a two-layer GCN encoder trained on the ELBO with an inner-product decoder (§4.1.3.4).",
    build=vgae_features,
    uses_data=True,
    params=(
        Param("adjacency", "unweighted", "Adjacency of the GCN: unweighted (binary, §4.1.3.4 and the VGAE "
              "paper) or the state graph's weights.", str, choices=ADJACENCIES),
        Param("hidden", 32, "Hidden units of the first GCN layer (VGAE; paper: 32).", int, low=1, high=512),
        Param("epochs", 200, "Training epochs (full passes over the data).", int, low=1, high=2000),
        Param("lr", 0.01, "Learning rate (VGAE: Adam, paper 0.01).", float, low=0.0, low_open=True,
              high=1.0),
    ) + GRAPH_PARAMS,
))
