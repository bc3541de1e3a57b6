"""Registers ``rlcore/Maze-v0`` with Gymnasium as Gymnasium is imported, without importing rlcore.

Gymnasium 1.x no longer loads environment plugins from the ``gymnasium.envs`` entry-point group,
so an installed rlcore makes ``gymnasium.make("rlcore/Maze-v0", maze="four-room")`` work in any
script another way: ``rlcore-gymnasium.pth`` (installed beside this module by the wheel; Python
runs it at start-up) calls :func:`install`, which puts a finder on ``sys.meta_path`` that waits for
the import of ``gymnasium`` and registers the environment's spec right after it.  The spec names
its entry point by string, so rlcore itself is imported only when an environment is made.  The
same registration is in :mod:`rlcore.gym` (for a checkout that is not installed);
tests/test_package.py checks the two agree.  Costs nothing when Gymnasium is not imported: one
string comparison per first import of a module.
"""

import importlib.abc
import importlib.machinery
import sys

ENV_ID = "rlcore/Maze-v0"
ENTRY_POINT = "rlcore.gym:MazeEnv"
MAX_EPISODE_STEPS = 100


def register(gymnasium) -> None:
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point=ENTRY_POINT, max_episode_steps=MAX_EPISODE_STEPS)


class _RegisteringLoader(importlib.abc.Loader):
    """Gymnasium's own loader, then :func:`register` on the imported module."""

    def __init__(self, loader):
        self._loader = loader

    def create_module(self, spec):
        return self._loader.create_module(spec)

    def exec_module(self, module):
        self._loader.exec_module(module)
        register(module)


class _GymnasiumFinder(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name != "gymnasium":
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        if spec is not None and spec.loader is not None:
            spec.loader = _RegisteringLoader(spec.loader)
        return spec


def install() -> None:
    if "gymnasium" in sys.modules:
        register(sys.modules["gymnasium"])
    elif not any(isinstance(f, _GymnasiumFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, _GymnasiumFinder())
