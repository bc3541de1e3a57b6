"""``grpi``: General Representation Policy Iteration on a maze (thesis Alg. 1, §4.3.1).

Collects ``--num-walks`` walks of ``--walk-length`` steps, learns ``--method``'s features
of dimension ``--dim`` from them (on the ``--graph`` estimated from the samples, or the
true one), runs LSPI and evaluates the greedy policy as §4.3.1 step 4.  Prints

    {"states": [[r, c], ...], "actions": ["up", ...], "policy": [a, ...],
     "avg_steps": x, "exact_avg_steps": z, "optimal_avg_steps": y,
     "lspi_iterations": k, "converged": true, "lspi_ending": "converged", "cycle_length": 0,
     "tie": null, "success": f}

``policy[i]`` is the action of state ``states[i]``, an index into ``actions`` (the maze's
order: up, right, down, left); ``avg_steps`` is the mean over one greedy rollout from
every accessible state of the steps to the goal (at most ``--max-steps``), ``exact_avg_steps``
its expectation and ``optimal_avg_steps`` the optimal policy's; ``success`` the fraction
of rollouts that arrived.  The method's own walk settings are ``--embed-num-walks`` and
``--embed-walk-length`` (node2vec's walks on the graph, state2vec's if it samples its own).

``lspi_ending`` is ``converged``, ``cycle`` (LSPI's greedy policies came back to an earlier one:
``cycle_length`` policies repeat for ever, the result is the cap's) or ``cap``; ``tie`` (PVFs)
is ``{"dim", "value", "first", "last", "extra"}`` when ``lambda_d = lambda_(d+1)`` (the d
smoothest eigenvectors are not unique), else null.  A cycle or a tie is also said in one
line on stderr.  The defaults follow Alg. 1's text (:mod:`rlcore.control.grpi`): episodes
that stop at the goal, the normalised Laplacian for PVFs, node2vec on the samples' own
trajectories (``--corpus``).
"""

import sys


import numpy as np

from ..control import GRPIConfig, grpi, steps_to_goal
from ..control.collection import ON_GOAL
from ..control.evaluation import HORIZON, check_horizon
from ..control.grpi import GRAPHS, SAMPLINGS, SET_BY_GRPI, TEXT_READINGS, grpi_method
from ..control.lstd import STARTS
from ..errors import InputError
from ..representations.pvf import TIE_READINGS
from ._shared import add_env_arguments, add_feature_arguments, feature_spec, load, states_json

NAME = "grpi"
HELP = "GRPI (Alg. 1): collect samples, learn a representation from them, LSPI, steps to goal"

DEFAULT = GRPIConfig()
#: The method hyperparameters whose names GRPI's own flags use.
RENAME = {"num_walks": "embed_num_walks", "walk_length": "embed_walk_length"}
#: Set by GRPI itself: the graph (--graph) and the samples it is estimated from (the collected D).
OMIT = SET_BY_GRPI


def add_arguments(p):
    add_env_arguments(p)
    p.add_argument("--num-walks", type=int, default=DEFAULT.num_walks,
                   help=f"N: walks collected (default {DEFAULT.num_walks}, §4.3.1)")
    p.add_argument("--walk-length", type=int, default=DEFAULT.walk_length,
                   help=f"T: steps per walk (default {DEFAULT.walk_length}, §4.3.1)")
    p.add_argument("--graph", choices=GRAPHS, default=DEFAULT.graph,
                   help=f"state graph: estimated from the samples (Alg. 1) or the true one (default {DEFAULT.graph})")
    p.add_argument("--sampling", choices=SAMPLINGS, default=DEFAULT.sampling,
                   help="behaviour collecting the samples: random, node2vec's biased walk (eq. 4.5, with the "
                        "method's p and q), or auto = node2vec for node2vec, random otherwise (default auto)")
    p.add_argument("--on-goal", choices=ON_GOAL, default=DEFAULT.on_goal,
                   help="at the goal: reset to a random accessible cell and go on (§4.3.1), or stop the walk "
                        f"(Alg. 1: 'terminating earlier') (default {DEFAULT.on_goal})")
    p.add_argument("--epsilon", type=float, default=DEFAULT.epsilon,
                   help=f"LSTDQ regulariser eps I (eq. 2.24, default {DEFAULT.epsilon})")
    p.add_argument("--tol", type=float, default=DEFAULT.tol,
                   help=f"LSPI stops when the weights move less than this (default {DEFAULT.tol})")
    p.add_argument("--max-iterations", type=int, default=DEFAULT.max_iterations,
                   help=f"LSPI iteration cap (default {DEFAULT.max_iterations})")
    p.add_argument("--lspi-start", choices=STARTS, default=DEFAULT.lspi_start,
                   help="LSPI's first policy: the uniform random policy, or the greedy policy of zero weights "
                        f"(action 0 everywhere) (default {DEFAULT.lspi_start})")
    p.add_argument("--ties", choices=TIE_READINGS, default=DEFAULT.ties,
                   help="PVFs when lambda_d = lambda_(d+1): keep the solver's d eigenvectors, or take the whole "
                        f"tied eigenspace (more than d) (default {DEFAULT.ties})")
    p.add_argument("--max-steps", type=int, default=HORIZON,
                   help=f"evaluation: steps per rollout at most (default {HORIZON}, §4.3.1)")
    # The hyperparameters whose GRPI default is Alg. 1's reading, not the registry's: their help says so.
    ours = [(name, param) for name in TEXT_READINGS for param in grpi_method(name).params
            if param.name in TEXT_READINGS[name]]
    for name, param in ours:
        p.add_argument("--" + param.name.replace("_", "-"), dest=f"hp_{param.name}", default=None,
                       help=f"[{name}] {param.help} (default in grpi: {param.default}, Alg. 1's text)")
    add_feature_arguments(p, omit=OMIT + tuple(param.name for _, param in ours), rename=RENAME)


def run(args):
    if args.seed < 0:
        raise InputError(f"The seed must be a non-negative whole number, got {args.seed}.")
    check_horizon(args.max_steps)
    spec = feature_spec(args, RENAME)
    given = {k[3:] for k, v in vars(args).items() if k.startswith("hp_") and v is not None}
    # Only the hyperparameters given: the others take GRPI's defaults (TEXT_READINGS), then the method's.
    config = GRPIConfig(spec.method, spec.dim, tuple((k, v) for k, v in spec.params if k in given),
                        graph=args.graph, num_walks=args.num_walks, walk_length=args.walk_length,
                        sampling=args.sampling, on_goal=args.on_goal, epsilon=args.epsilon, tol=args.tol,
                        max_iterations=args.max_iterations, lspi_start=args.lspi_start, ties=args.ties)
    mdp = load(args)
    if not mdp.terminal.any():
        raise InputError(f"{args.maze} has no goal: GRPI's steps to the goal are undefined.")
    rng = np.random.default_rng(args.seed)
    result = grpi(mdp, config, rng)
    if not mdp.terminal[result.data.s_next].any() and result.reward_samples == 0:
        raise InputError(f"{config.num_walks} walks of {config.walk_length} steps never reached the goal: "
                         "no reward to learn from; collect more (--num-walks, --walk-length).")
    report = steps_to_goal(mdp, result.policy, rng, args.max_steps)
    if result.ending == "cycle":
        print(f"note: LSPI's greedy policies cycled ({result.cycle_length} policies repeat); the policy is the one "
              f"at the {result.iterations}-iteration cap", file=sys.stderr)
    if result.tie is not None:
        print(f"note: tied eigenvalues at the cut: {result.tie.describe()} (--ties {config.ties})", file=sys.stderr)
    return {"states": states_json(mdp), "actions": list(mdp.action_names), "policy": result.policy,
            "avg_steps": report.avg_steps, "exact_avg_steps": report.exact_avg_steps,
            "optimal_avg_steps": report.optimal_avg_steps, "lspi_iterations": result.iterations,
            "converged": result.converged, "lspi_ending": result.ending, "cycle_length": result.cycle_length,
            "tie": None if result.tie is None else result.tie.as_json(), "success": report.success}
