"""``values``: the exact value function of the random or the optimal policy."""

from ..solvers import state_values
from ._shared import add_env_arguments, add_policy_argument, load, states_json

NAME = "values"
HELP = "exact state values of the random or optimal policy"


def add_arguments(p):
    add_env_arguments(p)
    add_policy_argument(p)


def run(args):
    mdp = load(args)
    return {"states": states_json(mdp), "values": state_values(mdp, args.policy)}
