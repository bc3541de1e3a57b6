"""General Representation Policy Iteration (thesis Alg. 1 in §4.3, setup of §4.3.1 and §5.4).

    1. collect D: N walks of T steps under pi_0             (rlcore.control.collection)
    2. Phi = embed(D, d): a registered representation        (rlcore.representations)
       learned from D, made state-action                     (rlcore.control.features)
    3. theta = LSPI(Phi, D) (or Q-learning on D)             (rlcore.control.lstd / qlearning)
    4. pi = greedy(Phi theta)                                (evaluate: rlcore.control.evaluation)

:class:`GRPIConfig` holds every setting, with §4.3.1's defaults in one place for the
app, the CLI and the tests: 100 walks of at most 100 steps, the random policy (node2vec's
eq.-4.5 walk for node2vec, with the method's ``p``, ``q``: 1 and 4 by default), the
estimated graph of ``D``, LSPI with ``eps = 0.01``, stopping distance ``1e-5`` and at
most 20 iterations from the uniform random policy.

**The text's readings are the defaults** where Alg. 1 speaks; each is a named setting and
the other reading stays available (:data:`TODAYS_READINGS` names what the defaults were
before, for paired reruns):

* ``on_goal = "stop"``: Alg. 1 (§4.2 and §4.3) collects "N episodes ... for maximum T
  steps (terminating earlier if it results in an absorbing goal state)", and §4.3.1 step 1
  "each of length 100 (or terminating early when the goal state was reached)"; the same
  step's "is randomly reset to an accessible interior state" is ``"reset"``;
* PVFs on the normalised Laplacian (:data:`TEXT_READINGS`): Alg. 1 in §4.2, the RPI that
  GRPI generalises and whose PVFs are §4.3.1's baseline, says "Compute the normalised
  Laplacian L = D^-1/2 (D - W) D^-1/2" (the registry keeps §3.3.1's combinatorial one for
  the value fits);
* node2vec trained on the samples' own trajectories (``corpus = "samples"``): §4.3.1
  step 2, "In the case of node2vec, we reuse the samples set to derive the node
  neighbourhoods used in the objective function";
* where the text is silent, today's choices stay: LSPI from the uniform random policy
  (``lspi_start = "zero"``: from ``w = 0``, i.e. action 0 everywhere, as the reference LSPI
  code), and a tie at the PVFs' cut kept as the solver picks it (``ties = "keep"``;
  ``"eigenspace"`` takes the whole tied eigenspace, :mod:`rlcore.representations.pvf`).

The result says how LSPI ended (converged, a cycle of policies and its length, or the cap:
:func:`rlcore.control.lstd.lspi`) and, for PVFs, whether ``lambda_d = lambda_(d+1)`` (``tie``).  §5.4's
collection is ``GRPIConfig(num_walks=50, walk_length=200, on_goal="stop")``; its
pre-trained state2vec features are ``embed_on="own"`` (the method's own 300 walks of 100
steps, not ``D``) or, to share one embedding across tasks, ``grpi(..., features=Phi)``.

Randomness: ``grpi`` spawns three independent Generators from the one it is given, for
the collection, the embedding and the learner, so two configurations that differ only in
``d`` (or in ``N``) see the same embedding seed (or the same first walks): paired runs.

When the samples never reach the goal and carry no reward, LSPI has nothing to learn
(``b = 0``, so ``theta = 0`` and the greedy policy is action 0 everywhere): the result says
so (``reward_samples = 0``) and the CLI refuses it.  For a representation learned from
``D``, a dimension larger than the number of distinct states (state-action pairs, for
state2vec's embeddings) in ``D`` is refused: the features of the states LSPI sees span at
most that many directions.  Fixed bases (one-hot, random, Krylov) are not checked.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Callable

import numpy as np

from ..errors import InputError
from ..mdp import FiniteMDP
from ..representations import FeatureSpec, Method, get_method
from ..representations.node2vec import WALK_PARAMS
from ..representations.pvf import TIE_READINGS, CutTie, pvf_basis_of
from ..sampling import Transitions
from .collection import ON_GOAL, collect, states_seen
from .features import CONSTRUCTIONS, block_features, resolve_construction, state_action_features
from .lstd import EPSILON, MAX_ITERATIONS, STARTS, TOL, greedy_actions, initial_policy_of, lspi, q_values
from .qlearning import ALPHA, EPOCHS, linear_q_learning

#: Most transitions one run may collect (bounded work: ~1 s of sampling).
MAX_SAMPLES = 1_000_000
SAMPLINGS = ("auto", "random", "node2vec")
EMBED_ON = ("samples", "own")
LEARNERS = ("lspi", "qlearning")
GRAPHS = ("estimated", "true")
_BIAS_DEFAULTS = {p.name: p.default for p in WALK_PARAMS}
#: Method hyperparameters GRPI sets itself: the graph (``GRPIConfig.graph``) and the samples it is
#: estimated from (the collected ``D``).
SET_BY_GRPI = ("graph", "sample_walks", "sample_steps")
#: GRPI's defaults for a method's hyperparameters where Alg. 1's text speaks (module docstring);
#: the registry's defaults otherwise.
TEXT_READINGS = {"pvf": {"laplacian": "normalized"}, "node2vec": {"corpus": "samples"}}
#: The readings GRPI defaulted to before the text's (for paired reruns): config settings and,
#: per method, hyperparameters.
TODAYS_READINGS = {"on_goal": "reset", "params": {"pvf": {"laplacian": "combinatorial"},
                                                   "node2vec": {"corpus": "graph"}}}

#: ``progress(fraction in [0, 1], message)``.
Progress = Callable[[float, str], None]


def _choice(name: str, value: str, choices: tuple) -> None:
    if value not in choices:
        raise InputError(f"{name} must be one of {', '.join(choices)}; got {value!r}.")


def _whole(name: str, value, low: int, high: int | None = None) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low or (
            high is not None and value > high):
        bound = f"from {low} to {high}" if high is not None else f"of at least {low}"
        raise InputError(f"{name} must be a whole number {bound}, got {value!r}.")


@dataclass(frozen=True)
class GRPIConfig:
    """Every setting of one GRPI run (module docstring); frozen, hashable, validated when built.

    ``params`` are the representation's hyperparameters as sorted ``(name, value)`` pairs
    (omitted ones take GRPI's :data:`TEXT_READINGS`, then the method's defaults, so equal
    settings compare equal); the state
    graph is ``graph``, not a hyperparameter here.  ``sampling = "auto"`` is node2vec's
    biased walk for node2vec and the random policy otherwise; ``construction`` is the
    state-action construction of :mod:`rlcore.control.features`; ``lspi_start`` LSPI's first
    policy (:data:`rlcore.control.lstd.STARTS`) and ``ties`` what the PVFs do at a tie at the
    cut (:data:`rlcore.representations.pvf.TIE_READINGS`, PVFs only).
    """

    method: str = "pvf"
    dim: int = 30
    params: tuple[tuple[str, Any], ...] = field(default=())
    graph: str = "estimated"
    num_walks: int = 100
    walk_length: int = 100
    sampling: str = "auto"
    on_goal: str = "stop"
    embed_on: str = "samples"
    construction: str = "auto"
    learner: str = "lspi"
    epsilon: float = EPSILON
    tol: float = TOL
    max_iterations: int = MAX_ITERATIONS
    alpha: float = ALPHA
    epochs: int = EPOCHS
    lspi_start: str = "uniform"
    ties: str = "keep"

    def __post_init__(self):
        given = {**TEXT_READINGS.get(self.method, {}), **dict(self.params)}
        if "graph" in given:
            raise InputError("Set the state graph with GRPIConfig.graph, not as a method parameter.")
        _choice("graph", self.graph, GRAPHS)
        _choice("sampling", self.sampling, SAMPLINGS)
        _choice("on_goal", self.on_goal, ON_GOAL)
        _choice("embed_on", self.embed_on, EMBED_ON)
        _choice("construction", self.construction, CONSTRUCTIONS)
        _choice("learner", self.learner, LEARNERS)
        _choice("lspi_start", self.lspi_start, STARTS)
        _choice("ties", self.ties, TIE_READINGS)
        if self.ties != "keep" and self.method != "pvf":
            raise InputError(f"ties = {self.ties!r} is a reading of the PVFs' eigenvectors; {self.method} has none.")
        resolve_construction(self.method, self.construction)
        spec = FeatureSpec(self.method, self.dim, 0, tuple(sorted(given.items())))
        object.__setattr__(self, "params", tuple((k, v) for k, v in spec.params if k != "graph"))
        _whole("num_walks", self.num_walks, 1)
        _whole("walk_length", self.walk_length, 1)
        if self.num_walks * self.walk_length > MAX_SAMPLES:
            raise InputError(f"num_walks x walk_length is limited to {MAX_SAMPLES:,} transitions; got "
                             f"{self.num_walks * self.walk_length:,}.")
        if not (np.isfinite(self.epsilon) and self.epsilon >= 0):
            raise InputError(f"epsilon must be at least 0, got {self.epsilon}.")
        if not (np.isfinite(self.tol) and self.tol >= 0):
            raise InputError(f"tol must be at least 0, got {self.tol}.")
        _whole("max_iterations", self.max_iterations, 1, 1000)
        if not 0.0 < self.alpha <= 1.0:
            raise InputError(f"alpha must be in (0, 1], got {self.alpha}.")
        _whole("epochs", self.epochs, 1, 1000)

    @classmethod
    def of(cls, method: str = "pvf", dim: int = 30, params: dict | None = None, **settings) -> "GRPIConfig":
        """``GRPIConfig.of("node2vec", 30, {"q": 4.0}, num_walks=100)``."""
        return cls(method, dim, tuple(sorted((params or {}).items())), **settings)

    @property
    def kwargs(self) -> dict:
        return dict(self.params)

    @property
    def walk_sampling(self) -> str:
        """``"node2vec"`` or ``"random"``: the behaviour that collects ``D``."""
        if self.sampling == "auto":
            return "node2vec" if self.method == "node2vec" else "random"
        return self.sampling

    @property
    def walk_bias(self) -> tuple[float, float]:
        """``(p, q)`` of the node2vec-biased collection: the method's own, else node2vec's defaults."""
        kw = self.kwargs
        return float(kw.get("p", _BIAS_DEFAULTS["p"])), float(kw.get("q", _BIAS_DEFAULTS["q"]))

    def feature_spec(self, seed: int = 0) -> FeatureSpec:
        """The representation's :class:`FeatureSpec`, with ``graph`` where the method has one."""
        names = {p.name for p in get_method(self.method).params}
        extra = {"graph": self.graph} if "graph" in names else {}
        return FeatureSpec.of(self.method, self.dim, seed, **self.kwargs, **extra)


@dataclass(frozen=True, eq=False)
class GRPIResult:
    """One GRPI run: the samples ``data``, the state-action ``features`` (row ``s * A + a``),
    ``theta``, ``q`` (``S x A``), the greedy ``policy`` (one action per state),
    ``iterations`` (LSPI iterations; Q-learning epochs), how LSPI ended (``ending``, one of
    :data:`rlcore.control.lstd.ENDINGS`, ``cycle_length``; Q-learning: ``"converged"``),
    ``reward_samples`` (transitions of ``data`` with a nonzero reward) and, for PVFs, the
    ``tie`` at the cut (:class:`~rlcore.representations.pvf.CutTie`, None without one)."""

    data: Transitions
    features: np.ndarray
    theta: np.ndarray
    q: np.ndarray
    policy: np.ndarray
    iterations: int
    ending: str
    cycle_length: int
    reward_samples: int
    tie: CutTie | None = None

    @property
    def converged(self) -> bool:
        return self.ending == "converged"

    @property
    def values(self) -> np.ndarray:
        """``V(s) = max_a Q(s, a)``: the learned value map."""
        return self.q.max(axis=1)


def grpi_method(name: str) -> Method:
    """The registry's method as a GRPI run sets it: without :data:`SET_BY_GRPI`, with
    :data:`TEXT_READINGS` as defaults (the Control page's widgets and the CLI's help)."""
    method = get_method(name)
    ours = TEXT_READINGS.get(name, {})
    return replace(method, params=tuple(replace(p, default=ours.get(p.name, p.default))
                                        for p in method.params if p.name not in SET_BY_GRPI))


def _check_dimension(config: GRPIConfig, data: Transitions, n_actions: int) -> None:
    if resolve_construction(config.method, config.construction) == "embedding":
        seen, unit = np.unique(data.s * n_actions + data.a).size, "state-action pairs"
    else:
        seen, unit = states_seen(data).size, "states"
    if config.dim > seen:
        raise InputError(f"d = {config.dim} is larger than the number of {unit} the samples visited ({seen}): "
                         f"use d <= {seen} or collect more samples.")


def grpi(mdp: FiniteMDP, config: GRPIConfig, rng: np.random.Generator, features: np.ndarray | None = None,
         progress: Progress | None = None) -> GRPIResult:
    """Alg. 1: collect ``D``, ``Phi = embed(D, d)``, LSPI (or Q-learning), greedy policy.

    ``features`` (``(S * A) x k``, row ``s * A + a``) skips the embedding and uses these
    (a representation shared across tasks, §5.4).  ``progress(fraction, message)`` is
    called as the phases advance.
    """
    report = progress or (lambda fraction, message: None)
    collect_rng, embed_rng, learn_rng = rng.spawn(3)
    report(0.0, "Collecting samples")
    p, q = config.walk_bias
    data = collect(mdp, config.num_walks, config.walk_length, collect_rng, config.walk_sampling,
                   config.on_goal, p, q)
    A = mdp.n_actions
    tie = None
    if features is None:
        report(0.1, f"Learning {config.method} features")
        if config.embed_on == "samples" and get_method(config.method).uses_data:
            _check_dimension(config, data, A)
        spec = config.feature_spec(int(embed_rng.integers(2**63 - 1)))
        own = data if config.embed_on == "samples" else None
        if config.method == "pvf":          # the basis with its tie report (same PVFs as the registry's)
            basis = pvf_basis_of(mdp, spec, own, config.ties)
            features, tie = block_features(basis.vectors, A), basis.tie
        else:
            features = state_action_features(mdp, spec, own, config.construction)
    features = np.asarray(features, dtype=float)
    if features.shape[0] != mdp.n_states * A:
        raise InputError(f"State-action features need {mdp.n_states * A} rows (S x A); got {features.shape[0]}.")
    if config.learner == "lspi":
        report(0.6, "LSPI")
        result = lspi(features, data, A, config.epsilon, config.tol, config.max_iterations,
                      initial_policy_of(config.lspi_start, mdp.n_states, A),
                      progress=lambda k, n: report(0.6 + 0.4 * k / n, f"LSPI iteration {k}"))
        theta, q_sa, policy = result.theta, result.q, result.policy
        iterations, ending, cycle = result.iterations, result.ending, result.cycle_length
    else:
        report(0.6, "Q-learning")
        theta = linear_q_learning(features, data, A, learn_rng, config.alpha, config.epochs)
        q_sa = q_values(features, theta, A)
        policy, iterations, ending, cycle = greedy_actions(q_sa), config.epochs, "converged", 0
    report(1.0, "Done")
    return GRPIResult(data, features, theta, q_sa, policy, iterations, ending, cycle,
                      int(np.count_nonzero(data.r)), tie)
