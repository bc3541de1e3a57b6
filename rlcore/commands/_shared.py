"""Arguments and conversions the subcommands share."""

from __future__ import annotations

import argparse

from ..budgets import BUDGET_BYTES, CLI_BUDGET_SECONDS, check_budget  # noqa: F401 - the commands' budget
from ..environments import load_env
from ..errors import InputError
from ..mdp import FiniteMDP
from ..representations import REGISTRY, FeatureSpec, get_method

def add_env_arguments(p: argparse.ArgumentParser, gamma: bool = True) -> None:
    p.add_argument("--maze", required=True, help="a preset name or the path of a maze file")
    if gamma:
        p.add_argument("--gamma", type=float, default=None,
                       help="discount in (0, 1] (default: the environment's own, 0.9 for mazes)")


def add_policy_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--policy", choices=("random", "optimal"), default="random",
                   help="whose values: the random policy or the optimal one (default random)")


def load(args) -> FiniteMDP:
    gamma = getattr(args, "gamma", None)
    if gamma is not None and not 0.0 < gamma <= 1.0:
        raise InputError(f"gamma must be in (0, 1], got {gamma}.")
    return load_env(args.maze, gamma)


def states_json(mdp: FiniteMDP) -> list:
    """Every state: ``[row, col]`` on grids (``[-1, -1]`` for a non-cell state), else its label."""
    if mdp.coords is not None:
        return mdp.coords.tolist()
    return mdp.state_names()


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def add_feature_arguments(p: argparse.ArgumentParser, omit: tuple[str, ...] = (),
                          rename: dict[str, str] | None = None) -> None:
    """``--method``, ``--dim``, ``--seed`` and one flag per hyperparameter of any method;
    hyperparameters in ``omit`` get no flag, those in ``rename`` the flag of their new name
    (for a command whose own flags already use the name)."""
    rename = rename or {}
    p.add_argument("--method", required=True, help=f"one of {', '.join(sorted(REGISTRY))}")
    p.add_argument("--dim", type=int, required=True, help="number of features d")
    p.add_argument("--seed", type=int, default=0, help="seed of the method's random generator")
    seen = set(omit)
    for method in REGISTRY.values():
        for param in method.params:
            if param.name in seen:
                continue
            seen.add(param.name)
            p.add_argument(_flag(rename.get(param.name, param.name)), dest=f"hp_{param.name}", default=None,
                           help=f"[{method.name}] {param.help} (default {param.default})".replace("%", "%%"))


def feature_spec(args, rename: dict[str, str] | None = None) -> FeatureSpec:
    """The :class:`FeatureSpec` of the parsed flags (``rename`` as given to :func:`add_feature_arguments`)."""
    rename = rename or {}
    method = get_method(args.method)
    names = {p.name for p in method.params}
    given = {k[3:]: v for k, v in vars(args).items() if k.startswith("hp_") and v is not None}
    for name in given:
        if name not in names:
            raise InputError(f"{_flag(rename.get(name, name))} does not apply to {args.method}.")
    return FeatureSpec.of(args.method, args.dim, args.seed, **given)
