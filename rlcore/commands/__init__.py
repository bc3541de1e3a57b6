"""Subcommands of ``python -m rlcore``, one module each (see :mod:`rlcore.cli`).

:data:`COMMANDS` lists each command's name (the name of its module here) and its
one-line help, so that ``python -m rlcore --help`` and the dispatch import only the
command that runs.  ``tests/test_lazy_imports.py`` checks the table against the
modules' ``NAME`` and ``HELP``.
"""

#: command name (= module of this package) -> its one-line help.
COMMANDS: dict[str, str] = {
    "credit": "TD(lambda) or ET(lambda, eta) prediction: RMSE over seeds against the exact values",
    "deep": "deep Q(lambda) / QET(lambda) on a MinAtar game (JAX): learning curves as JSON",
    "export": ("recompute a view from the app's settings file (JSON) and write its figure as PNG, SVG or CSV "
               "(the credit animation as GIF or CSV)"),
    "features": "features of every state under a registered representation",
    "fit": "fit the exact value function on features by least squares; report the MSE",
    "grpi": "GRPI (Alg. 1): collect samples, learn a representation from them, LSPI, steps to goal",
    "reproduce": "reproduce a figure or table of the thesis as data (JSON) and a plotly figure (HTML)",
    "values": "exact state values of the random or optimal policy",
    "walks": "node2vec's biased random walks (eq. 4.5) from every state, as state indices",
}
