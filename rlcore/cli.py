"""``python -m rlcore``: JSON on stdout; bad input gives one line on stderr and status 2.

Each subcommand is a module of :mod:`rlcore.commands` with ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args) -> dict``; the parser is assembled from
whatever modules that package holds.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import sys

import numpy as np

from . import commands
from .errors import InputError
from .plugins import import_submodules


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line and exit status 2."""

    def error(self, message):
        raise InputError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m rlcore", description="Reproduce the thesis's computations as JSON.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for module in import_submodules(commands.__name__, commands.__path__):
        p = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(run=module.run)
    return parser


@functools.lru_cache(maxsize=1)
def _parser() -> argparse.ArgumentParser:
    """The parser, built once per process (~50 ms: every command's flags); parsing leaves it as it was."""
    return build_parser()


def _jsonable(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating,)):
        return float(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def main(argv: list[str] | None = None) -> int:
    try:
        args = _parser().parse_args(argv)
        result = args.run(args)
    except InputError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if result is not None:
        try:
            json.dump(result, sys.stdout, default=_jsonable)
            sys.stdout.write("\n")
            sys.stdout.flush()
        except BrokenPipeError:  # the reader (e.g. `head`) closed the pipe: not an error
            sys.stdout = open(os.devnull, "w")
    return 0
