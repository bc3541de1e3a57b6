"""Ten browser sessions at once on one server, each on its own maze, method and dimension (issue 8):
none sees another's state and none sees an error; each shows the MSE that rlcore computes on its own."""

import time

import numpy as np
from playwright.sync_api import sync_playwright

import rlcore
from tests.test_browser import CHROMIUM, FLAGS, server  # noqa: F401  (the real app.py on a fresh server)

VIEWS = [(preset, method, dim) for k, (preset, method) in enumerate(
    [(p, m) for p in ("two-room-small", "two-room", "obstacle-room", "four-room", "difficult-rooms")
     for m in ("pvf", "random")]) for dim in [3 + k]]


def expected_mse(preset: str, method: str, dim: int) -> str:
    mdp = rlcore.load_env(preset)
    features = rlcore.compute_features(mdp, rlcore.FeatureSpec.of(method, dim))
    return f"{rlcore.least_squares_fit(features, rlcore.state_values(mdp, 'random')).mse:.4g}"


def test_ten_sessions_at_once_each_see_their_own_view(server):
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        pages = []
        start = time.time()
        for preset, method, dim in VIEWS:  # every session opens before any has settled
            page = browser.new_context(viewport={"width": 1280, "height": 720}).new_page()
            page.goto(f"{server}/representations?env={preset}&method={method}&dim={dim}", wait_until="commit",
                      timeout=120_000)
            pages.append(page)
        shown = []
        for page, (preset, method, dim) in zip(pages, VIEWS):
            page.get_by_text(f"Representations — {preset}", exact=True).wait_for(timeout=180_000)
            metric = page.locator("[data-testid=stMetricValue]").first
            metric.wait_for(timeout=180_000)
            label = page.locator("[data-testid=stMetricLabel]").first.inner_text()
            shown.append((label, metric.inner_text(), page.locator("[data-testid=stException]").count(),
                          page.locator("[data-testid=stAlertContentError]").count()))
        settled = time.time() - start
        browser.close()
    print(f"ten sessions settled in {settled:.1f} s")
    for (label, value, exceptions, errors), (preset, method, dim) in zip(shown, VIEWS):
        assert f"d = {dim})" in label and exceptions == 0 and errors == 0
        assert value == expected_mse(preset, method, dim), (preset, method, dim)
    assert len({value for _, value, _, _ in shown}) == len(VIEWS)  # ten different views, not one shared
    assert np.isfinite([float(v) for _, v, _, _ in shown]).all()
