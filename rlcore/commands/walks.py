"""``walks``: node2vec's second-order walks (eq. 4.5) on a maze's state graph.

Prints ``{"states": [...], "walks": [[i, ...], ...]}``: ``num_walks`` rounds of one walk
of ``walk_length`` states from every state, as indices into ``states``.  A state without
edges (isolated on the estimated graph) gives a walk that stays where it is.
"""

import numpy as np

from ..errors import InputError
from ..representations.common import GRAPH_PARAMS, state_graph
from ..representations.node2vec import WALK_PARAMS
from ..walks import check_walk_params, node2vec_walks
from ._shared import add_env_arguments, load, states_json

NAME = "walks"
HELP = "node2vec's biased random walks (eq. 4.5) from every state, as state indices"

_DEFAULTS = {p.name: p.default for p in WALK_PARAMS + GRAPH_PARAMS}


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
    check_walk_params(args.p, args.q, args.num_walks, args.walk_length)
    if args.seed < 0:
        raise InputError(f"The seed must be a non-negative whole number, got {args.seed}.")
    mdp = load(args)
    rng = np.random.default_rng(args.seed)
    graph = state_graph(mdp, {**_DEFAULTS, "graph": args.graph}, rng)
    walks = node2vec_walks(graph, args.num_walks, args.walk_length, args.p, args.q, rng)
    return {"states": states_json(mdp), "walks": walks}
