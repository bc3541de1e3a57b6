"""Every registered representation honours the registry's contract, as an env checker would."""

import numpy as np
import pytest

import rlcore
from rlcore import FeatureSpec, InputError, compute_features

METHODS = sorted(rlcore.REGISTRY)


@pytest.fixture(scope="module")
def mdp():
    return rlcore.load_env("two-room-small")


@pytest.mark.parametrize("name", METHODS)
def test_shape_finiteness_and_same_seed_same_features(mdp, name):
    dim = mdp.n_states if name == "onehot" else 6
    spec = FeatureSpec.of(name, dim, seed=3)
    a = compute_features(mdp, spec)
    assert a.shape == (mdp.n_states, dim)
    assert np.all(np.isfinite(a))
    np.testing.assert_array_equal(a, compute_features(mdp, spec))


@pytest.mark.parametrize("name", METHODS)
def test_every_parameter_has_a_default_that_validates_and_help(name):
    method = rlcore.REGISTRY[name]
    for param in method.params:
        assert param.help.strip()
        assert param.check(param.default) == param.default
    assert FeatureSpec.of(name, method.min_dim).kwargs == method.defaults()


@pytest.mark.parametrize("name", METHODS)
def test_a_dimension_beyond_the_method_is_a_clear_error(mdp, name):
    too_big = rlcore.REGISTRY[name].max_dim(mdp, rlcore.REGISTRY[name].defaults()) + 1
    with pytest.raises(InputError):
        compute_features(mdp, FeatureSpec.of(name, too_big))
