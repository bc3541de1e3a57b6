"""``python -m rlcore``: JSON on stdout; bad input gives one line on stderr and status 2.

Each subcommand is a module of :mod:`rlcore.commands` with ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args) -> dict``, listed in
:data:`rlcore.commands.COMMANDS`.  Only the command being run is imported and given its
flags; the others appear in ``--help`` by name and help line alone, so start-up costs
numpy and that one command's modules.
"""

from __future__ import annotations

import argparse
import functools
import importlib
import json
import os
import sys

import numpy as np

from .commands import COMMANDS
from .errors import InputError


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line and exit status 2."""

    def error(self, message):
        raise InputError(f"{self.prog}: {message}")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser with every command listed; ``command`` (if any) gets its flags and its ``run``."""
    parser = _Parser(prog="python -m rlcore", description="Reproduce the thesis's computations as JSON.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, help_line in COMMANDS.items():
        p = sub.add_parser(name, help=help_line, description=help_line)
        if name == command:
            module = importlib.import_module(f"{__package__}.commands.{name}")
            module.add_arguments(p)
            p.set_defaults(run=module.run)
    return parser


def command_of(argv: list[str]) -> str | None:
    """The command ``argv`` names: its first word that is not an option (the top level has only -h)."""
    return next((word for word in argv if not word.startswith("-")), None)


@functools.lru_cache(maxsize=None)
def _parser(command: str | None) -> argparse.ArgumentParser:
    """The parser for ``command``, built once per process; parsing leaves it as it was."""
    return build_parser(command if command in COMMANDS else None)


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
        argv = sys.argv[1:] if argv is None else argv
        args = _parser(command_of(argv)).parse_args(argv)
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
