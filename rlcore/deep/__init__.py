"""Deep expected traces (§6.4.4-6.5, Alg. 3-4): online Q(lambda) and QET(lambda) on MinAtar, in JAX.

Modules: ``config`` (settings, no JAX needed), ``minatar`` (the games), ``network``
(conv + dense torso, linear head), ``agent`` (the update), ``runner`` (seeds x step
sizes in one vmapped scan, checkpoints).  Everything but ``config`` needs the deep
stack: ``pip install -r requirements-deep.txt``.  Nothing here is imported by
``import rlcore``.
"""

from .config import INSTALL_HINT, DeepConfig, algo_config, require_jax

__all__ = ["INSTALL_HINT", "DeepConfig", "algo_config", "require_jax"]
