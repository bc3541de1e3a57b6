"""``features``: a representation's feature matrix, one row per state."""

from ..representations import compute_features
from ._shared import add_env_arguments, add_feature_arguments, feature_spec, load, states_json

NAME = "features"
HELP = "features of every state under a registered representation"


def add_arguments(p):
    add_env_arguments(p)
    add_feature_arguments(p)


def run(args):
    spec = feature_spec(args)
    mdp = load(args)
    return {"states": states_json(mdp), "method": spec.method, "dim": spec.dim,
            "params": dict(spec.params), "features": compute_features(mdp, spec)}
