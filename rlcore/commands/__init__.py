"""Subcommands of ``python -m rlcore``, one module each (see :mod:`rlcore.cli`)."""
