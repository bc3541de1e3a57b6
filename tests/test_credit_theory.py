"""Proposition 4 and the closed forms of rlcore.credit.theory."""

import numpy as np
import pytest

from rlcore.credit import (
    TraceConfig, constant, et, expected_traces, expected_visits, run_prediction, sparse_from_dense,
    td_fixed_point,
)
from rlcore.environments import multichain_mdp
from rlcore.mdp import from_dense


def _aliased_chain():
    """Five states in a row, +1 on the last step, gamma 0.8; states 0-1 and 2-3 share features."""
    S = 6
    P = np.zeros((1, S, S))
    R = np.zeros((1, S, S))
    for s in range(5):
        P[0, s, s + 1] = 1.0
    P[0, 5, 5] = 1.0
    R[0, 4, 5] = 1.0
    terminal = np.zeros(S, bool)
    terminal[5] = True
    start = np.zeros(S)
    start[0] = 1.0
    X = np.array([[1, 0], [1, 0], [1, 1], [1, 1], [0, 1], [0, 0]], float)
    return from_dense(P, R, terminal, 0.8, start=start), X


@pytest.mark.parametrize("target", ["instantaneous", "mixture"])
def test_linear_et_lambda_eta_reaches_the_td_lambda_eta_fixed_point(target):
    """Proposition 4: linear ET(lambda, eta) has the fixed point of TD(lambda * eta)."""
    mdp, X = _aliased_chain()
    lam, etas = 0.9, (0.0, 0.5)
    configs = [et(lam, constant(0.01), eta=eta, beta=constant(0.01), target=target) for eta in etas]
    res = run_prediction(mdp, configs, [0], 3000, features=sparse_from_dense(X))
    for values, eta in zip(res.values, etas):
        goal = X @ td_fixed_point(mdp, X, lam * eta)
        others = [X @ td_fixed_point(mdp, X, other) for other in (0.0, 0.45, 0.9) if other != lam * eta]
        err = np.abs(values - goal).max()
        assert err < 0.015
        assert all(err < 0.3 * np.abs(goal - o).max() for o in others)


def test_td_fixed_point_with_tabular_features_is_v_pi():
    mdp = multichain_mdp(3, 2)
    from rlcore.solvers import random_policy_values
    V = random_policy_values(mdp)
    for lam in (0.0, 0.6, 1.0):
        np.testing.assert_allclose(td_fixed_point(mdp, np.eye(mdp.n_states), lam), V, atol=1e-10)


def test_expected_visits_and_traces_of_the_multichain_by_hand():
    m, n, lam = 3, 2, 0.5
    mdp = multichain_mdp(m, n)
    d = expected_visits(mdp)
    expected = np.r_[1.0, np.full(m * n, 1.0 / m), 1.0, 0.0]
    np.testing.assert_allclose(d, expected, atol=1e-12)
    Z = expected_traces(mdp, lam)
    # Chain 0, step 1: itself, its chain predecessor (lambda), the start (lambda^2).
    s = 1 + 1
    want = np.zeros(mdp.n_states)
    want[[s, s - 1, 0]] = [1.0, lam, lam ** 2]
    np.testing.assert_allclose(Z[s], want, atol=1e-12)
    # Bottleneck: every chain end w.p. 1/m, discounted once, and so on backwards.
    b = 1 + m * n
    assert np.isclose(Z[b, b], 1.0) and np.isclose(Z[b, 0], lam ** (n + 1))
    np.testing.assert_allclose(Z[b, [1 + i * n + n - 1 for i in range(m)]], lam / m)


def test_bad_parameters_are_input_errors():
    from rlcore.credit import Schedule, ControlConfig
    from rlcore.errors import InputError
    for kwargs in ({"lam": 1.5}, {"lam": -0.1}, {"eta": 2.0}, {"algo": "mc"}, {"trace": "dutch"},
                   {"target": "future"}):
        with pytest.raises(InputError):
            TraceConfig(**kwargs)
    for args in (("constant", 0.0), ("visits", -1.0), ("weekly", 1.0), ("visits", 1.0, -0.5)):
        with pytest.raises(InputError):
            Schedule(*args)
    for kwargs in ({"alpha": 0.0}, {"beta": -1.0}, {"epsilon": 1.5}, {"lam": 2.0}):
        with pytest.raises(InputError):
            ControlConfig(**kwargs)
