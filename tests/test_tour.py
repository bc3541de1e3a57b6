"""The guided walkthroughs, headless: every step of every chapter on its page, the banner,
Back / Next, every figure a step names on screen, and each revealed answer against an
independent computation here (numpy eigenvectors, numpy least squares, the learners' frames)."""

from pathlib import Path

import numpy as np
import pytest
from sklearn.metrics import silhouette_score
from streamlit.runtime.pages_manager import PagesManager
from streamlit.testing.v1 import AppTest

import rlcore
from appkit import tour_banner as banner
from rlcore import FeatureSpec, walkthroughs as wt
from rlcore.maze import DOORWAY, room_labels
from charts import charts

APP = str(Path(__file__).resolve().parent.parent / "app.py")


@pytest.fixture(autouse=True)
def navigation_mode(monkeypatch):
    """Run app.py's st.navigation on every run, as the browser does.

    AppTest resets Streamlit's legacy ``pages/`` flag before each run, so a page switch would run
    the page file without app.py (no sidebar, a stale environment); in a real session
    ``appkit.ui`` clears that flag on the first run.  Do the same here."""
    original = PagesManager.__init__

    def init(self, *args, **kwargs):
        original(self, *args, **kwargs)
        PagesManager.uses_pages_directory = False

    monkeypatch.setattr(PagesManager, "__init__", init)


# --- independent answers ---------------------------------------------------------------------
def lstsq_mse(phi, v):
    w = np.linalg.lstsq(phi, v, rcond=None)[0]
    return float(np.mean((phi @ w - v) ** 2))


def random_v(preset):
    return rlcore.policy_evaluation(rlcore.load_env(preset), rlcore.load_env(preset).uniform_policy())


def band(x, edges):
    return sum(x >= e for e in edges)


def closer(a, b, tol):
    return 2 if abs(np.log(a / b)) < np.log(tol) else (0 if a < b else 1)


def rooms_ratio():
    mdp, maze = rlcore.load_env("two-room-small"), rlcore.PRESETS["two-room-small"].maze()
    v, labels = random_v("two-room-small"), room_labels(maze)
    goal = labels[np.flatnonzero(mdp.terminal)[0]]
    ratio = v[(labels != goal) & (labels != DOORWAY)].mean() / v[(labels == goal) & ~mdp.terminal].mean()
    return 2 - band(ratio, (0.1, 0.5))


def pvf_split():
    """The Laplacian's eigenvectors from numpy: the one of the first four with one sign per room."""
    mdp, maze = rlcore.load_env("two-room-small"), rlcore.PRESETS["two-room-small"].maze()
    L = rlcore.laplacian(rlcore.ground_truth_graph(mdp))
    L = L.toarray() if hasattr(L, "toarray") else np.asarray(L)
    _, vecs = np.linalg.eigh(L)
    labels = room_labels(maze)
    cells = labels != DOORWAY
    side = labels[cells] == sorted(set(labels) - {DOORWAY})[0]
    agree = [max(np.mean((vecs[cells, j] > 0) == side), np.mean((vecs[cells, j] > 0) != side)) if j else 0
             for j in range(4)]
    return int(np.argmax(agree))


def mse_drop():
    mdp = rlcore.load_env("four-room")
    phi, v = rlcore.compute_features(mdp, FeatureSpec.of("pvf", 40)), random_v("four-room")
    return band(lstsq_mse(phi[:, :10], v) / lstsq_mse(phi, v), (2.0, 10.0))


def two_fits(first, second, tol=1.1):
    mdp, v = rlcore.load_env("four-room"), random_v("four-room")
    return closer(lstsq_mse(rlcore.compute_features(mdp, first), v),
                  lstsq_mse(rlcore.compute_features(mdp, second), v), tol)


def pca_silhouette():
    mdp, maze = rlcore.load_env("four-room"), rlcore.PRESETS["four-room"].maze()
    phi = rlcore.compute_features(mdp, FeatureSpec.of("node2vec", 20))
    centred = phi - phi.mean(axis=0)
    points = centred @ np.linalg.svd(centred, full_matrices=False)[2][:2].T
    labels = room_labels(maze)
    keep = labels != DOORWAY
    return 2 - band(silhouette_score(points[keep], labels[keep]), (0.25, 0.5))


def open_world_frames(n=100, **view):
    return rlcore.animation_frames(rlcore.load_env("open-world"), n_episodes=n, seed=0, lam=0.9, eta=0.0, **view)


def et_first_reward():
    """At the first reward's frame of the step's window: ET's changed cells against the drawn path."""
    lo, hi = wt.CHAPTERS["ch6"].steps[0].state["cr_window"]
    f = open_world_frames(view="steps", window=(lo - 1, hi - 1))
    r = int(np.flatnonzero(f.marked)[0])
    assert f.episode[r] == f.reward_episodes[0] and r > 0 and f.t[r - 1] == f.t[r] - 1
    path = f.trajectory(r)
    assert path.size == f.step[r] + 2                           # the whole episode up to its next state
    changed = np.flatnonzero(f.values[r, 2] != f.values[r - 1, 2])
    off_path = set(changed) - set(path.tolist())
    return 2 if off_path else (1 if len(changed) > 1 else 0)


def final_rmse():
    mdp, f = rlcore.load_env("open-world"), open_world_frames()
    live = ~mdp.terminal
    err = np.sqrt(np.mean((f.values[-1][:, live] - f.true_values[live]) ** 2, axis=1))
    return closer(err[1], err[2], 1.05), err


def trace_error():
    mdp, f = rlcore.load_env("open-world"), open_world_frames()
    live = ~mdp.terminal
    exact = rlcore.expected_traces(mdp, 0.9)[live]
    learned = np.zeros((mdp.n_states, mdp.n_states))
    learned[np.ix_(f.trace_states, f.trace_states)] = f.expected_traces          # zero off the visited states
    return band(np.linalg.norm(learned[live] - exact) / np.linalg.norm(exact), (0.1, 0.3))


def multichain():
    h = rlcore.multichain_history(m=8, n=4, lam=0.9, eta=0.0, alpha=rlcore.per_visit(0.8), n_episodes=256,
                                  seeds=range(5))
    td, et = h["rmse"][0][-1], h["rmse"][1][-1]
    return 2 if abs(td - et) < 2 * np.hypot(h["stderr"][0][-1], h["stderr"][1][-1]) else (0 if td < et else 1)


def grpi_steps():
    """GRPI as the Control page's run_grpi does it, evaluated with steps_to_goal."""
    mdp = rlcore.load_env("two-room")
    config = rlcore.GRPIConfig.of("pvf", 20, {"laplacian": "combinatorial"}, num_walks=100, walk_length=100)
    rng = np.random.default_rng(0)
    result = rlcore.grpi(mdp, config, rng)
    report = rlcore.steps_to_goal(mdp, result.policy, rng)
    return band(report.exact_avg_steps - report.optimal_avg_steps, (5.0, 20.0))


EXPECTED = {
    ("ch4", 0): rooms_ratio, ("ch4", 1): pvf_split, ("ch4", 2): mse_drop,
    ("ch4", 3): lambda: two_fits(FeatureSpec.of("pvf", 20), FeatureSpec.of(
        "pvf", 20, 0, graph="estimated", sample_walks=20, sample_steps=100)),
    ("ch5", 0): lambda: two_fits(FeatureSpec.of("pvf", 20), FeatureSpec.of("node2vec", 20)),
    ("ch5", 1): pca_silhouette,
    ("ch5", 2): lambda: two_fits(FeatureSpec.of("state2vec", 20), FeatureSpec.of("node2vec", 20)),
    ("ch5", 3): lambda: two_fits(FeatureSpec.of("sr", 20), FeatureSpec.of("pvf", 20)),
    ("ch6", 0): et_first_reward, ("ch6", 1): lambda: final_rmse()[0], ("ch6", 2): trace_error,
    ("ch6", 3): multichain, ("ctl", 0): grpi_steps,
}


# --- the app --------------------------------------------------------------------------------
def chart_keys(at) -> set:
    """User keys of the plotly charts on screen (element ids end in ``-<key>``)."""
    return {c.key for c in charts(at)}


def start(chapter: str) -> AppTest:
    at = AppTest.from_file(APP, default_timeout=180)
    at.run()
    at.switch_page("pages/tour.py").run()
    assert not at.exception
    k = banner.order().index((chapter, 0))
    at.button(key=f"tour_{k}").click().run()
    return at


def check_step(at, chapter, k):
    step = wt.CHAPTERS[chapter].steps[k]
    assert not at.exception, (chapter, k, at.exception)
    assert not at.error, (chapter, k, [e.value for e in at.error])
    assert at.session_state[banner.ACTIVE] == (chapter, k)
    assert at.title[0].value.startswith(banner.PAGE_TITLES[step.page]), at.title[0].value
    if "env_preset" in step.state:
        assert at.session_state["env_choice"].preset == step.state["env_preset"]
    assert step.title in at.expander[0].label and step.text in [m.value for m in at.markdown]
    missing = set(step.figures) - chart_keys(at)
    assert not missing, (chapter, k, missing)
    at.button(key=f"tour_reveal_{chapter}_{k}").click().run()
    assert not at.exception
    shown = " ".join(s.value for s in at.success)
    assert f"**{step.choices[EXPECTED[chapter, k]()]}**" in shown, (chapter, k, shown)
    if step.page == wt.REPR and "MSE" in shown:
        # the errors the answer quotes are those the page's metrics show, left to right (the same
        # settings on both: a step's own setting overwritten by a default would differ here)
        pos = 0
        assert at.metric, (chapter, k)
        for metric in at.metric:
            found = shown.find(metric.value, pos)
            assert found >= 0, (chapter, k, metric.label, metric.value, shown)
            pos = found + len(metric.value)
    return step


CHAPTER_KEYS = [c for c in wt.CHAPTERS if all(banner.available(s) for s in wt.CHAPTERS[c].steps)]


@pytest.mark.parametrize("chapter", CHAPTER_KEYS)
def test_every_step_runs_on_its_page_with_its_figures_and_a_computed_answer(chapter):
    at = start(chapter)
    steps = wt.CHAPTERS[chapter].steps
    for k in range(len(steps)):
        check_step(at, chapter, k)
        if k + 1 < len(steps):
            at.button(key="tour_next").click().run()


def test_back_returns_to_the_previous_step_and_its_settings():
    at = start("ch4")
    at.button(key="tour_next").click().run()
    at.button(key="tour_next").click().run()
    assert at.session_state["repr_0_pvf_dim"] == 10 and at.session_state["env_choice"].preset == "four-room"
    at.button(key="tour_back").click().run()
    assert at.session_state[banner.ACTIVE] == ("ch4", 1)
    assert at.session_state["repr_0_pvf_dim"] == 8 and at.session_state["env_choice"].preset == "two-room-small"
    assert not at.exception


def test_next_crosses_into_the_next_chapter_and_the_last_step_has_no_next():
    order = banner.order()
    at = start("ch4")
    for _ in range(len(wt.CHAPTERS["ch4"].steps)):
        at.button(key="tour_next").click().run()
    assert at.session_state[banner.ACTIVE] == ("ch5", 0)
    assert at.button(key="tour_back").disabled is False
    last = order[-1]
    at2 = start(last[0])
    for _ in range(last[1]):
        at2.button(key="tour_next").click().run()
    assert at2.button(key="tour_next").disabled


def test_the_banner_points_back_from_another_page_and_ends():
    at = start("ch4")
    at.switch_page("pages/studies.py").run()
    assert "Guided tour in progress" in at.caption[0].value
    at.button(key="tour_return").click().run()
    assert at.title[0].value.startswith("Maze & values") and at.expander[0].label.startswith("Guided tour")
    at.button(key="tour_end").click().run()
    assert banner.ACTIVE not in at.session_state and not any(e.label.startswith("Guided tour") for e in at.expander)


def test_the_td_et_step_says_when_the_thesis_does_not_reproduce():
    """The caveat is there exactly when ET(0.9) ends above TD(0.9) on the tour's default."""
    at = start("ch6")
    at.button(key="tour_next").click().run()
    at.button(key="tour_reveal_ch6_1").click().run()
    _, err = final_rmse()
    warned = " ".join(w.value for w in at.warning)
    assert f"{err[1]:.3g}" in " ".join(s.value for s in at.success) and f"{err[2]:.3g}" in at.success[0].value
    assert ("contradicts the thesis" in warned) == bool(err[2] >= err[1])


def test_the_estimated_graph_caveat_names_the_cause_the_numbers_show():
    """The estimate beats the true graph only through the edges its walks missed: the true graph
    with those edges cut fits exactly as well (dense eigenvectors here, not the app's solver)."""
    import scipy.sparse as sp

    answer = wt.graph_fit()
    mdp = rlcore.load_env("four-room")
    W = rlcore.ground_truth_graph(mdp).toarray()
    spec = FeatureSpec.of("pvf", 20, 0, graph="estimated", sample_walks=20, sample_steps=100)
    phi = rlcore.compute_features(mdp, spec)
    walked = rlcore.estimated_graph(mdp.n_states, rlcore.random_walks(mdp, 20, 100, np.random.default_rng(0)))
    cut = np.where(walked.toarray() > 0, W, 0.0)
    v = random_v("four-room")

    def fit(A):
        _, vecs = np.linalg.eigh(rlcore.laplacian(sp.csr_matrix(A)).toarray())
        return rlcore.least_squares_fit(vecs[:, :20], v).mse

    assert fit(cut) == pytest.approx(rlcore.least_squares_fit(phi, v).mse, rel=1e-6)
    assert fit(cut) < fit(W) / 1.1 and answer.caveat is not None
    missed = int(((W > 0) & (cut == 0)).sum()) // 2
    assert f"never crossed {missed} of the maze's {int((W > 0).sum()) // 2} edges" in answer.caveat
