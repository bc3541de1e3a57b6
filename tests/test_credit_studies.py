"""The Chapter 6 studies are registered and their sweep tasks return the documented shapes."""

import numpy as np

from rlcore.studies import STUDIES
from rlcore.studies.credit import linear_multichain_sweep, multichain_sweep


def test_chapter6_studies_are_registered():
    assert {"fig6.1", "fig6.2", "fig6.4", "fig6.5", "fig6.6", "control-qet"} <= set(STUDIES)


def test_sweep_tasks_shapes_and_tabular_lambda_zero_identity():
    out = multichain_sweep(3, 2, [0, 1], 40, lambdas=(0.0, 0.9), exponents=(0.5, 1.0))
    r = np.array(out["rmse"])
    assert r.shape == (2, 2, 2, 2) and np.all(np.isfinite(r))
    # Tabular ET(0) is TD(0): the expected trace of x_t is x_t from the first visit on.
    np.testing.assert_allclose(r[1, 0], r[0, 0], atol=1e-6)
    lin = linear_multichain_sweep(2, 3, [0], 20, lambdas=(0.9,), alphas=(0.01,), etas=(0.0, 1.0))
    assert np.array(lin["rmse"]).shape == (2, 1, 1)
