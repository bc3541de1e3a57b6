"""``walks``: node2vec's second-order walks (eq. 4.5) on a maze's state graph.

Prints ``{"states": [...], "walks": [[i, ...], ...]}``: ``num_walks`` rounds of one walk
of ``walk_length`` states from every state, as indices into ``states``.  A state without
edges (isolated on the estimated graph) gives a walk that stays where it is.
``--p``, ``--q``, ``--num-walks`` and ``--walk-length`` are checked by node2vec's registered
parameters (:data:`rlcore.representations.node2vec.WALK_PARAMS`), and the output's size by
:func:`walks_cost` against the CLI's budget before any walk is drawn.
"""

import numpy as np

from ..errors import InputError
from ..representations.common import GRAPH_PARAMS, state_graph
from ..representations.node2vec import WALK_PARAMS
from ..walks import check_walk_params, node2vec_walks
from ._shared import add_env_arguments, check_budget, load, states_json

NAME = "walks"
HELP = "node2vec's biased random walks (eq. 4.5) from every state, as state indices"

_DEFAULTS = {p.name: p.default for p in WALK_PARAMS + GRAPH_PARAMS}
_CHECKS = {p.name: p for p in WALK_PARAMS}
#: Measured cost of one state of the output (walks drawn, listed and written as JSON): tracemalloc
#: peak ~50 B; 1.1-1.7 us CPU at load ~3 (15 Dec: four-room, two-room and the three-room's 3.6 M
#: entries), so 2.5 us with room for load (tests/test_work_estimates.py checks both at small size).
ENTRY_BYTES = 56
ENTRY_SECONDS = 2.5e-6
#: The command's fixed allocations (the environment, its graph and walk tables), bytes.
BASE_BYTES = 2**20


def walks_cost(n_states: int, num_walks: int, walk_length: int) -> tuple[float, int]:
    """Estimated ``(seconds, bytes)`` of the command: ``num_walks * n_states`` walks of
    ``walk_length`` states, :data:`ENTRY_SECONDS` and :data:`ENTRY_BYTES` each, and
    :data:`BASE_BYTES`."""
    entries = float(n_states) * num_walks * walk_length
    return entries * ENTRY_SECONDS, int(min(BASE_BYTES + entries * ENTRY_BYTES, 2.0**62))


def add_arguments(p):
    add_env_arguments(p, gamma=False)
    p.add_argument("--p", type=float, default=_DEFAULTS["p"],
                   help=f"return parameter p > 0 (default {_DEFAULTS['p']})")
    p.add_argument("--q", type=float, default=_DEFAULTS["q"],
                   help=f"in-out parameter q > 0 (default {_DEFAULTS['q']})")
    p.add_argument("--num-walks", type=int, default=_DEFAULTS["num_walks"],
                   help=f"walks from every state, >= 1 (default {_DEFAULTS['num_walks']})")
    p.add_argument("--walk-length", type=int, default=_DEFAULTS["walk_length"],
                   help=f"states per walk, start included, >= 1 (default {_DEFAULTS['walk_length']})")
    p.add_argument("--graph", choices=("true", "estimated"), default="true",
                   help="ground-truth graph or the graph estimated from random walks (default true)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random generator (default 0)")


def run(args):
    for name in ("p", "q", "num_walks", "walk_length"):
        _CHECKS[name].check(getattr(args, name))
    check_walk_params(args.p, args.q, args.num_walks, args.walk_length)
    if args.seed < 0:
        raise InputError(f"The seed must be a non-negative whole number, got {args.seed}.")
    mdp = load(args)
    check_budget(f"{args.num_walks} walks of {args.walk_length} states from each of {mdp.n_states:,} states",
                 *walks_cost(mdp.n_states, args.num_walks, args.walk_length),
                 "use fewer or shorter walks (--num-walks, --walk-length)")
    rng = np.random.default_rng(args.seed)
    graph = state_graph(mdp, {**_DEFAULTS, "graph": args.graph}, rng)
    walks = node2vec_walks(graph, args.num_walks, args.walk_length, args.p, args.q, rng)
    return {"states": states_json(mdp), "walks": walks}
