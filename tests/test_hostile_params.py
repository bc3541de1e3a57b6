"""Every numeric hyperparameter of every registered method under hostile values.

On a 3 x 3 maze (9 states, the size where state2vec used to return NaN), each value is
either refused by the registry's one check (a clear InputError, before any work) or gives
finite features; never NaN, never another exception.  The values: NaN, +-inf, 0, -1, a
huge number, each bound and just past it.  Cases over a few seconds are marked slow.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from rlcore import InputError
from rlcore.maze import maze_to_mdp, parse_maze
from rlcore.representations import REGISTRY, FeatureSpec, compute_features, get_method

TINY = maze_to_mdp(parse_maze("#####\n#...#\n#...#\n#..G#\n#####\n", "tiny"))
#: (method, parameter) pairs whose top-bound case takes more than a few seconds.
SLOW = {("state2vec", "num_walks"), ("state2vec", "walk_length"), ("state2vec", "epochs"), ("state2vec", "samples")}


#: Quick settings for the parameters not under test (state2vec's 300 x 100 walks take seconds).
QUICK = {"state2vec": {"num_walks": 30, "walk_length": 30}}


def _dim(method) -> int:
    return max(method.min_dim, 2 if method.dim_step == 2 else 1)


def _values(param) -> list:
    values = [math.nan, math.inf, -math.inf, 0, -1, 10 ** 12, 1e300]
    for bound in (param.low, param.high):
        if bound is not None:
            values.append(bound)
            step = 1 if param.kind is int else max(abs(bound) * 1e-3, 1e-6)
            values += [bound - step, bound + step]
    if param.kind is int:
        values += ["12abc", 2.5]
    return values


def _valid(param, value) -> bool:
    """Worked out independently of Param.check: a finite number of the right kind within the bounds."""
    if isinstance(value, str) or not math.isfinite(value):
        return False
    if param.kind is int and not float(value).is_integer():
        return False
    above_low = param.low is None or (value > param.low if param.low_open else value >= param.low)
    return above_low and (param.high is None or value <= param.high)


CASES = [
    pytest.param(name, p.name, value, id=f"{name}-{p.name}-{value!r}",
                 marks=[pytest.mark.slow] if (name, p.name) in SLOW and p.high is not None and value == p.high
                 else [])
    for name, method in sorted(REGISTRY.items())
    for p in method.params if p.choices is None and p.kind in (int, float)
    for value in _values(p)
]


def test_every_numeric_parameter_has_finite_bounds_against_huge_work():
    """The parameters that scale the work have an upper bound (huge values are refused)."""
    scaling = {"epochs", "num_walks", "walk_length", "hidden", "samples", "sample_walks", "sample_steps",
               "negative", "window", "horizon", "layers"}
    for name, method in REGISTRY.items():
        for p in method.params:
            if p.name in scaling:
                assert p.high is not None, (name, p.name)


@pytest.mark.parametrize("method_name, param_name, value", CASES)
def test_hostile_value_is_refused_or_gives_finite_features(method_name, param_name, value):
    method = get_method(method_name)
    param = next(p for p in method.params if p.name == param_name)
    start = time.perf_counter()
    try:
        spec = FeatureSpec.of(method_name, _dim(method), 0, **{**QUICK.get(method_name, {}), param_name: value})
    except InputError as err:
        assert param_name in str(err)
        assert not _valid(param, value)
        return
    assert _valid(param, value)
    try:
        features = compute_features(TINY, spec)
    except InputError as err:  # e.g. a learning rate at which the embedding diverges
        assert str(err)
        return
    assert features.shape == (TINY.n_states, spec.dim)
    assert np.all(np.isfinite(features))
    if (method_name, param_name) not in SLOW:
        assert time.perf_counter() - start < 10.0


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, "nan", "inf"])
def test_non_finite_float_is_refused_with_a_clear_message(value):
    with pytest.raises(InputError, match="finite"):
        FeatureSpec.of("state2vec", 2, discount=value)
    with pytest.raises(InputError, match="finite"):
        FeatureSpec.of("struc2vec", 2, stay=value)


def test_state2vec_default_settings_are_finite_on_the_tiny_maze():
    """9 states, 36 tokens: a batch of 2048 summed pairs used to move each token ~57 SGD steps at
    once and 8 of the 9 rows came out NaN."""
    features = compute_features(TINY, FeatureSpec.of("state2vec", 2))
    assert np.all(np.isfinite(features)) and np.abs(features).max() > 0


def test_state2vec_diverging_learning_rate_is_a_clear_error():
    with pytest.raises(InputError, match="diverged at lr 1.0"):
        compute_features(TINY, FeatureSpec.of("state2vec", 2, lr=1.0, num_walks=30, walk_length=30))
