"""Live stepping (issue 23): one sweep of the Bellman expectation / optimality operator at a time
(rlcore.bellman), and the Maze & values page's live map after k clicks."""

import json
from pathlib import Path

import numpy as np
import pytest

import rlcore
from rlcore import InputError
from rlcore.bellman import OPERATORS, BellmanArrays, expectation_sweep, greedy_actions, optimality_sweep, sweeps

ROOT = Path(__file__).resolve().parent.parent


def independent_sweeps(mdp, operator, k):
    """k applications, written out with the dense textbook arrays and loops over states and
    actions: V(s) <- sum/max_a [R(s,a) + gamma sum_s' P(s'|s,a) (1 - terminal(s')) V(s')], where
    R(s, a) = sum_s' P(s'|s,a) r(s,a,s')."""
    P = mdp.P_dense()
    r = np.stack([x.toarray() for x in mdp.R_sas])
    A, S, _ = P.shape
    pi = mdp.uniform_policy()
    V = np.zeros(S)
    for _ in range(k):
        new = np.zeros(S)
        for s in range(S):
            q = [sum(P[a, s, t] * (r[a, s, t] + mdp.gamma * (not mdp.terminal[t]) * V[t]) for t in range(S))
                 for a in range(A)]
            new[s] = max(q) if operator == "value iteration" else float(np.dot(pi[s], q))
        V = new
    return V


def cell_texts(fig) -> dict:
    """``(row, col) -> text`` of the numbers a live map writes in its cells."""
    traces = [t for t in json.loads(fig.to_json())["data"] if t.get("name") == "values"]
    return {(round(y + 0.3), round(x)): t for trace in traces
            for x, y, t in zip(decoded(trace["x"]), decoded(trace["y"]), trace["text"])}


def expected_texts(mdp, values) -> dict:
    from rlcore.plots_live import written

    return {tuple(int(v) for v in mdp.coords[s]): written(values)[s] for s in range(mdp.n_states)}


def chain():
    """s0 -> s1 -> goal, every move succeeds, +1 on entering the goal, gamma = 0.5: by hand,
    V_1 = (0, 1, 0), V_2 = V_3 = (0.5, 1, 0) under value iteration (action 0 = forward)."""
    P = np.zeros((2, 3, 3))
    P[0, 0, 1] = P[0, 1, 2] = P[0, 2, 2] = 1.0           # forward
    P[1, 0, 0] = P[1, 1, 1] = P[1, 2, 2] = 1.0           # stay
    R = np.zeros((2, 3, 3))
    R[0, 1, 2] = 1.0
    return rlcore.from_dense(P, R, [False, False, True], 0.5)


def test_a_sweep_by_hand_on_a_chain():
    arrays = BellmanArrays.of(chain())
    assert sweeps(arrays, "value iteration", 1).tolist() == [0.0, 1.0, 0.0]
    assert sweeps(arrays, "value iteration", 2).tolist() == [0.5, 1.0, 0.0]
    assert sweeps(arrays, "value iteration", 3).tolist() == [0.5, 1.0, 0.0]
    half = np.full((3, 2), 0.5)                           # T_pi: V(s1) = 0.5 (1 + 0) + 0.5 * 0.5 V(s1) ...
    assert expectation_sweep(arrays, half, np.zeros(3)).tolist() == [0.0, 0.5, 0.0]
    assert expectation_sweep(arrays, half, np.array([0.0, 0.5, 0.0])).tolist() == [0.125, 0.625, 0.0]


@pytest.mark.parametrize("operator", OPERATORS)
def test_k_sweeps_are_k_applications_of_the_operator(operator):
    mdp = rlcore.load_env("two-room-small")
    arrays = BellmanArrays.of(mdp)
    for k in (0, 1, 2, 7):
        np.testing.assert_allclose(sweeps(arrays, operator, k, mdp.uniform_policy()),
                                   independent_sweeps(mdp, operator, k), rtol=1e-13, atol=1e-12)


def test_dense_and_sparse_arrays_give_the_same_sweep():
    mdp = rlcore.load_env("two-room-small")
    sparse, dense = BellmanArrays.of(mdp), BellmanArrays(tuple(mdp.P_dense()), mdp.R, mdp.gamma, mdp.continuation)
    V = np.random.default_rng(0).normal(size=mdp.n_states)
    np.testing.assert_allclose(optimality_sweep(sparse, V), optimality_sweep(dense, V), rtol=1e-14)


@pytest.mark.parametrize("preset", ["two-room-small", "four-room"])
def test_value_iterations_arrows_converge_to_the_optimal_policy(preset):
    mdp = rlcore.load_env(preset)
    arrays = BellmanArrays.of(mdp)
    v_star, pi_star = rlcore.policy_iteration(mdp)
    V = sweeps(arrays, "value iteration", 300)
    np.testing.assert_allclose(V, v_star, atol=1e-8)
    arrows = greedy_actions(arrays, V).argmax(axis=1)
    # the greedy policy of V_k is optimal: its own exact values are V*
    np.testing.assert_allclose(rlcore.policy_evaluation(mdp, np.eye(mdp.n_actions)[arrows]), v_star, atol=1e-7)
    q = rlcore.q_from_v(mdp, v_star)
    unique = np.sort(q, axis=1)[:, -1] - np.sort(q, axis=1)[:, -2] > 1e-6   # one optimal action
    rows = np.arange(mdp.n_states)
    assert (q[rows, arrows] >= q.max(axis=1) - 1e-9).all()                   # an optimal action everywhere
    assert unique.sum() >= mdp.n_states // 3
    assert (arrows[unique] == pi_star.argmax(axis=1)[unique]).all()
    early = greedy_actions(arrays, sweeps(arrays, "value iteration", 3)).argmax(axis=1)
    assert (early[unique] != pi_star.argmax(axis=1)[unique]).any()           # not there after 3 sweeps


def test_bad_requests_are_refused():
    arrays = BellmanArrays.of(chain())
    with pytest.raises(InputError, match="operator"):
        sweeps(arrays, "q-learning", 1)
    with pytest.raises(InputError, match="whole number"):
        sweeps(arrays, "value iteration", -1)
    with pytest.raises(InputError, match="needs the policy"):
        sweeps(arrays, "policy evaluation", 1)
    with pytest.raises(InputError, match="matrices"):
        BellmanArrays(arrays.P[:1], arrays.R, 0.9, arrays.continuation)


def test_the_view_shows_k_sweeps():
    from rlcore.views import maze as maze_view

    mdp, maze = rlcore.load_env("two-room-small"), rlcore.PRESETS["two-room-small"].maze()
    settings = {"maze_live": True, "maze_operator": "value iteration", "maze_sweeps": 5}
    data = maze_view.compute((mdp, maze), settings)
    expected = independent_sweeps(mdp, "value iteration", 5)
    np.testing.assert_allclose(data["live"]["values"], expected, rtol=1e-13)
    np.testing.assert_allclose(data["live"]["last_change"],
                               np.abs(expected - independent_sweeps(mdp, "value iteration", 4)).max(), rtol=1e-12)
    fig = maze_view.figures((mdp, maze), settings, data)["maze_live_map"]
    assert cell_texts(fig) == expected_texts(mdp, expected)
    assert "maze_live_map" not in maze_view.figures((mdp, maze), {}, maze_view.compute((mdp, maze), {}))
    # the sweeps ahead, which the browser steps through: frame j writes j sweeps' values, arrows of V_j
    spec = json.loads(fig.to_json())                             # as the browser gets it
    frames = spec["frames"]
    assert [f["name"] for f in frames] == [str(f) for f in range(len(frames))]      # the player's frame names
    assert spec["layout"]["meta"]["player"]["labels"][:3] == ["5 sweeps", "6 sweeps", "7 sweeps"]
    for frame in (frames[1], frames[-1]):
        j = 5 + int(frame["name"])
        def written_in(traces, offset):
            return {(round(y - offset), round(x)): t for trace in traces
                    for x, y, t in zip(decoded(trace["x"]), decoded(trace["y"]), trace["text"])}

        v_j = independent_sweeps(mdp, "value iteration", j)
        assert written_in(frame["data"][3:5], -0.3) == expected_texts(mdp, v_j)
        q = rlcore.q_from_v(mdp, v_j)
        arrows, tied = q.argmax(axis=1), q.max(axis=1) - q.min(axis=1) <= 1e-9
        glyphs = {tuple(int(c) for c in mdp.coords[s]): "" if mdp.terminal[s] or tied[s] else "↑→↓←"[arrows[s]]
                  for s in range(mdp.n_states)}
        assert written_in(frame["data"][1:3], 0.08) == glyphs       # the greedy arrows of V_j
        assert frame["layout"]["title"]["text"].startswith(f"value iteration: V after {j} sweeps")
        z = np.array(decoded(frame["data"][0]["z"]), dtype=float)
        np.testing.assert_allclose(z, rlcore.plots.grid_of(mdp, v_j), rtol=1e-12)
    last, before = independent_sweeps(mdp, "value iteration", j), independent_sweeps(mdp, "value iteration", j - 1)
    assert np.abs(last - before).max() < maze_view.STILL <= np.abs(before - independent_sweeps(
        mdp, "value iteration", j - 2)).max()                     # the frames end where the values settle


def test_the_page_steps_one_sweep_per_click(app_py_runs_first):
    from streamlit.testing.v1 import AppTest

    from charts import charts

    at = AppTest.from_file(str(ROOT / "app.py"), default_timeout=120)
    at.query_params.update({"env": "two-room-small"})
    at.run()
    at.switch_page("pages/maze.py")
    at.run()
    at.toggle(key="maze_live").set_value(True).run()
    at.radio(key="maze_operator").set_value("policy evaluation").run()
    for _ in range(3):
        at.button(key="maze_sweep_go").click().run()
    assert not at.exception
    assert at.number_input(key="maze_sweeps").value == 3
    live = next(c for c in charts(at) if c.key == "maze_live_map").figure
    z = next(t for t in live["data"] if t.get("name") == "value")["z"]
    mdp = rlcore.load_env("two-room-small")
    grid = rlcore.plots.grid_of(mdp, independent_sweeps(mdp, "policy evaluation", 3))
    shown = np.array(decoded(z), dtype=float)
    np.testing.assert_allclose(shown, grid, rtol=1e-12)
    at.button(key="maze_reset_go").click().run()
    assert at.number_input(key="maze_sweeps").value == 0


def decoded(z):
    """A heatmap's z as plotly's JSON holds it (a list of rows or a typed array)."""
    if isinstance(z, dict):
        import base64

        flat = np.frombuffer(base64.b64decode(z["bdata"]), dtype=z["dtype"])
        shape = z.get("shape", [flat.size])
        return flat.reshape(shape if isinstance(shape, list) else [int(n) for n in str(shape).split(",")])
    return [[np.nan if v is None else v for v in row] if isinstance(row, list) else row for row in z]


def test_export_makes_the_live_map_of_a_settings_file():
    from rlcore.commands.export import view_figure, view_figures
    from rlcore.figure_files import ViewSettings

    doc = ViewSettings("maze", {"maze_live": True, "maze_sweeps": 4}, env="two-room-small")
    assert "maze_live_map" in view_figures(doc)
    key, fig = view_figure(doc, "maze_live_map")
    mdp = rlcore.load_env("two-room-small")
    assert cell_texts(fig) == expected_texts(mdp, independent_sweeps(mdp, "policy evaluation", 4))
    with pytest.raises(InputError, match="maze_live_map"):
        view_figure(ViewSettings("maze", {}, env="two-room-small"), "maze_live_map")
