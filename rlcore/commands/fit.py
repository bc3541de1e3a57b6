"""``fit``: least-squares fit of the exact values on a representation (eq. 4.10)."""

from ..approximation import least_squares_fit
from ..representations import compute_features
from ..solvers import state_values
from ._shared import add_env_arguments, add_feature_arguments, add_policy_argument, feature_spec, load, states_json

NAME = "fit"
HELP = "fit the exact value function on features by least squares; report the MSE"


def add_arguments(p):
    add_env_arguments(p)
    add_feature_arguments(p)
    add_policy_argument(p)


def run(args):
    spec = feature_spec(args)
    mdp = load(args)
    values = state_values(mdp, args.policy)
    fit = least_squares_fit(compute_features(mdp, spec), values)
    return {"mse": fit.mse, "method": spec.method, "dim": spec.dim, "params": dict(spec.params),
            "states": states_json(mdp), "values": values, "fitted": fit.fitted, "weights": fit.weights}
