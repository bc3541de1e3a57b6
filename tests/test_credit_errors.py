"""The Credit page's error panel: paired runs (seed s gives the three learners the same episodes),
the band (± 2 s.e. of the paired difference) and the statement the page makes from it."""

import numpy as np
import pytest

import rlcore
from rlcore import InputError
from rlcore.credit import animation_views, per_visit, rmse, run_prediction, sample_streams, td, et
from rlcore.credit.engine import seed_generators
from rlcore.credit.error_curves import (ErrorCurves, paired_error_curves, paired_difference, seeds_that_fit, statement,
                                        verdict)
from rlcore.credit.figures import error_figure
from rlcore.views import credit as credit_view

from golden_views import TWELVE

LABELS = ["TD(0)", "TD(0.9)", "ET(0.9)"]


def stub(et_minus_td: float, noise: float, n_seeds: int = 10, k: int = 6, seed: int = 0) -> ErrorCurves:
    """Curves of known paired differences: TD(λ) at 5, TD(0) at 6, ET at TD(λ) + ``et_minus_td`` plus
    seed-to-seed noise of size ``noise`` (the same noise for every episode of a seed)."""
    rng = np.random.default_rng(seed)
    td_lam = np.full((n_seeds, k), 5.0) + rng.normal(0, 1, (n_seeds, 1))      # seeds differ a lot...
    wiggle = rng.normal(0, noise, (n_seeds, 1))                              # ...the pairing far less
    et_curve = td_lam + et_minus_td + wiggle - wiggle.mean()
    return ErrorCurves(LABELS, list(range(n_seeds)), np.stack([td_lam + 1.0, td_lam, et_curve]), n_seeds)


@pytest.mark.parametrize("gap, word", [(-0.5, "ahead"), (0.5, "behind"), (0.0, "no clear difference")])
def test_the_statement_follows_the_band_of_the_paired_difference(gap, word):
    curves = stub(gap, noise=0.1)
    mean, se = (x[-1] for x in curves.difference(2, 1))
    assert mean == pytest.approx(gap) and se > 0
    assert verdict(mean, se) == word
    text = statement(curves)
    phrase = {"ahead": "ahead of TD(0.9)", "behind": "behind TD(0.9)",
              "no clear difference": "no clear difference from TD(0.9)"}[word]
    assert phrase in text and "over 10 seeds (0–9)" in text
    assert "ahead of TD(0)" in text                # ET is at most 5.5, below TD(0)'s 6, on every seed
    # The figure's band is the one read: its last point's ends are mean ± 2 s.e.
    fig = error_figure(curves)
    band = next(t for t in fig.data if t.name == "ET(0.9) − TD(0.9) band")
    k = curves.n_episodes
    assert band.y[k - 1] == pytest.approx(mean + 2 * se) and band.y[k] == pytest.approx(mean - 2 * se)
    assert any(t.name == f"ET(0.9) − TD(0.9): {word}" for t in fig.data)


def test_a_band_that_holds_zero_is_no_clear_difference_even_with_a_mean_gap():
    # mean -0.2 but a seed-to-seed spread that puts 0 inside ± 2 s.e.
    curves = stub(-0.2, noise=2.0)
    mean, se = (x[-1] for x in curves.difference(2, 1))
    assert mean == pytest.approx(-0.2) and mean + 2 * se > 0
    assert "no clear difference from TD(0.9)" in statement(curves)


def test_the_paired_difference_is_the_mean_and_standard_error_of_the_seed_by_seed_gaps():
    a = np.array([[3.0], [5.0], [4.0]])
    b = np.array([[1.0], [4.0], [4.0]])          # gaps 2, 1, 0: mean 1, sd 1, se 1/sqrt(3)
    mean, se = paired_difference(a, b)
    assert mean[0] == pytest.approx(1.0) and se[0] == pytest.approx(1 / np.sqrt(3))
    with pytest.raises(InputError):
        paired_difference(a[:1], b[:1])


def environments():
    drawn = rlcore.maze_to_mdp(rlcore.parse_maze(TWELVE, "drawn"), rlcore.GridDynamics())
    grids = {n: rlcore.load_env(n) for n, p in rlcore.PRESETS.items() if p.maze is not None and n != "three-room"}
    return {"open-world": rlcore.load_env("open-world"), **grids, "drawn two-room": drawn}


@pytest.mark.parametrize("name", sorted(environments()))
def test_each_seeds_curves_are_the_three_learners_on_that_seeds_episodes(name):
    mdp = environments()[name]
    alpha = per_visit(0.8)
    curves = paired_error_curves(mdp, n_episodes=4, seed=5, lam=0.9, alpha=alpha, n_seeds=3)
    assert curves.seeds == [5, 6, 7] and curves.rmse.shape == (3, 3, 4)
    for i, s in enumerate(curves.seeds):           # one seed at a time, on that seed's own episodes
        streams = sample_streams(mdp, 4, seed_generators([s]), mdp.uniform_policy(), 1000)
        alone = run_prediction(mdp, [td(0.0, alpha), td(0.9, alpha), et(0.9, alpha)], [s], 4, streams=streams,
                               record_curves=True)
        np.testing.assert_allclose(curves.rmse[:, i], alone.by_config(alone.curves)[:, 0], rtol=1e-9, atol=1e-12)


def test_the_first_seed_is_the_animations_run():
    mdp = rlcore.load_env("two-room-small")
    run = dict(n_episodes=6, seed=3, lam=0.9, eta=0.0, alpha=per_visit(0.8), beta=None)
    curves = paired_error_curves(mdp, **run, n_seeds=2)
    summary = animation_views(mdp, **run)[0]
    final = rmse(summary.final_values.astype(float), summary.true_values, mdp.terminal)
    np.testing.assert_allclose(curves.rmse[:, 0, -1], final, rtol=1e-5)


def test_a_maze_too_large_for_two_seeds_is_refused_with_its_reason_and_the_rest_of_the_view_stands():
    assert seeds_that_fit(4514, np.full(20, 10_000), 20) == 0          # 163 MB of expected traces a run
    assert 2 <= seeds_that_fit(104, np.full(20, 20_000), 20) <= 20
    mdp = rlcore.load_env("three-room")
    with pytest.raises(InputError, match="error panel"):
        paired_error_curves(mdp, n_episodes=1, n_seeds=20)
    data = credit_view.compute((mdp, None), credit_view.inputs({"cr_env": "the sidebar's environment",
                                                               "cr_n_env": 1}, "errors"))
    assert isinstance(data["errors"], str) and "error panel" in data["errors"]
    assert "cr_errors" not in credit_view.figures((mdp, None), {"cr_env": "the sidebar's environment"}, data)
