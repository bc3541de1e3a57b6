"""Settings of deep Q(lambda) / QET(lambda) (§6.4.4-6.5), importable without JAX.

One frozen dataclass holds every hyperparameter with the thesis's value as default;
the CLI, the studies, the app page and the tests build it, so defaults live here only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError

GAME_NAMES = ("breakout", "space_invaders", "asterix", "freeway", "seaquest")
TRANSFORMS = ("adam", "sgd")
INSTALL_HINT = "pip install -r requirements-deep.txt"


def jax_installed() -> bool:
    """Whether JAX and optax can be imported, found without importing them (~3 s)."""
    from importlib.util import find_spec

    return find_spec("jax") is not None and find_spec("optax") is not None


def require_jax() -> None:
    """Raise :class:`InputError` with the install command when the deep stack is missing; else
    import it, with JAX's persistent compilation cache in the user's cache folder
    (:func:`use_compilation_cache`).  Every run (CLI, studies, app) passes here first."""
    try:
        import jax
        import optax  # noqa: F401
    except ImportError:
        raise InputError(f"Deep RL needs JAX and optax, which are not installed; run `{INSTALL_HINT}`.") from None
    use_compilation_cache(jax)


def use_compilation_cache(jax) -> None:
    """Keep JAX's compiled programs in ``cache_dir("jax")`` across processes (a game's first run
    compiles for tens of seconds; a later process, or the app after a restart, reads it back),
    unless a cache folder is already set (``JAX_COMPILATION_CACHE_DIR``).  An unusable cache
    folder leaves JAX without a persistent cache: runs still work, only compile again."""
    if jax.config.jax_compilation_cache_dir:
        return
    from ..files import cache_dir

    try:
        folder = cache_dir("jax")
    except InputError:
        return
    jax.config.update("jax_compilation_cache_dir", str(folder))


@dataclass(frozen=True)
class DeepConfig:
    """One learner: ``eta = 1`` is Q(lambda) (Alg. 3), ``eta = 0`` QET(lambda) (Alg. 4).

    ``transform`` is what Alg. 3-4 call "transform": ``adam`` (ADAM's moment
    normalisation applied to the update, §6.4.4, with ``b1, b2, adam_eps``) or ``sgd``
    (the identity; the tabular learners of rlcore.credit).  ``expected_transform`` is
    the same choice for the expected-trace parameters: Alg. 4 line 18 ADAM-ifies them
    too, while the issue's "updated toward e^w with beta" also reads as a plain step.
    The step size of the values is not here: the runner sweeps it (``lrs``)."""

    game: str = "breakout"
    eta: float = 1.0
    lam: float = 0.95
    gamma: float = 0.995
    beta: float = 0.1
    b1: float = 0.9
    b2: float = 0.999
    adam_eps: float = 1e-4
    transform: str = "adam"
    expected_transform: str = "adam"
    epsilon_final: float = 0.01
    epsilon_rate: float = 0.01
    sticky: float = 0.1

    def __post_init__(self):
        if self.game not in GAME_NAMES:
            raise InputError(f"Unknown game {self.game!r}; choose one of {', '.join(GAME_NAMES)}.")
        for name in ("eta", "lam", "gamma", "b1", "b2", "epsilon_final", "epsilon_rate", "sticky"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and 0.0 <= v <= 1.0):
                raise InputError(f"{name} must be in [0, 1]; got {v}.")
        for name in ("beta", "adam_eps"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"{name} must be positive; got {v}.")
        for name in ("transform", "expected_transform"):
            if getattr(self, name) not in TRANSFORMS:
                raise InputError(f"{name} must be one of {', '.join(TRANSFORMS)}; got {getattr(self, name)!r}.")

    @property
    def expected(self) -> bool:
        """Whether the expected trace is learned (the QET code path)."""
        return self.eta < 1.0

    @property
    def label(self) -> str:
        return f"Q({self.lam:g})" if self.eta == 1 else f"QET({self.lam:g})" if self.eta == 0 \
            else f"QET({self.lam:g}, eta={self.eta:g})"


def algo_config(algo: str, game: str = "breakout", **overrides) -> DeepConfig:
    """``q`` -> Q(lambda) (eta = 1), ``qet`` -> QET(lambda) (eta = 0)."""
    etas = {"q": 1.0, "qet": 0.0}
    if algo not in etas:
        raise InputError(f"Unknown algorithm {algo!r}; choose q or qet.")
    return DeepConfig(game=game, eta=etas[algo], **overrides)


def check_lrs(lrs) -> tuple[float, ...]:
    lrs = tuple(float(x) for x in lrs)
    if not lrs or not all(math.isfinite(x) and 0 < x < 1 for x in lrs):
        raise InputError(f"Learning rates must be in (0, 1); got {', '.join(map(str, lrs)) or 'none'}.")
    return lrs
