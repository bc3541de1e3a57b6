"""The Chapter 4-5 studies: each quick run's key numbers against independent computations.

Independent means: worked out from the maze text or networkx's graphs rather than from
rlcore's graph builders, a theorem (sum of R^2 over an orthonormal basis is the rank; a
subgraph with unit weights cannot be smoother-breaking), or a hand-written formula
(silhouette, Pearson r).
"""

import json

import networkx as nx
import numpy as np
import pytest

import rlcore
from rlcore.cli import main
from rlcore.environments import with_gamma
from rlcore.studies import STUDIES, get_study
from rlcore.studies._common import run_seeds, section51_env
from rlcore.maze import DOORWAY, doorway_cells, room_labels
from rlcore.studies.ch4_graphwave import automorphisms, corner_cells
from rlcore.studies.ch5_feature_maps import span_r2
from rlcore.studies.ch5_pca import linear_cka

CH4_5 = ("tab4.1", "fig4.4", "fig4.6", "fig4.9", "fig4.11", "fig5.1", "fig5.2", "fig5.5", "fig5.9",
         "fig5.3", "figA.1", "figA.2", "figA.3", "figA.4", "figA.5", "figA.6")


@pytest.fixture(scope="module")
def quick():
    cache = {}

    def get(study_id):
        if study_id not in cache:
            cache[study_id] = get_study(study_id).run(quick=True, seed=0)
        return cache[study_id]
    return get


def maze_edges(name):
    """Weighted 4-neighbour edges read off the maze text (§4.2: 0.2 into a difficult cell,
    the move's success probability 0.9 otherwise; a goal is entered but never left)."""
    maze = rlcore.load_maze(name)
    index = {cell: i for i, cell in enumerate(maze.cells())}
    edges = []
    for (r, c), i in index.items():
        for nxt in ((r + 1, c), (r, c + 1)):
            j = index.get(nxt)
            if j is not None:
                hard = "~" in (maze.rows[r][c], maze.rows[nxt[0]][nxt[1]])
                edges.append((i, j, 0.2 if hard else 0.9))
    return edges


def test_every_study_is_registered():
    assert set(CH4_5) <= set(STUDIES)


def test_table_4_1_smoothness_by_hand(quick):
    data = quick("tab4.1")
    mdp = rlcore.load_env("difficult-rooms")
    V = rlcore.optimal_values(mdp)
    by_hand = sum(w * (V[i] - V[j]) ** 2 for i, j, w in maze_edges("difficult-rooms"))
    assert data["true"] == pytest.approx(by_hand, rel=1e-9)
    seed = run_seeds(0, data["settings"]["n_runs"])[0]
    assert data["runs"][0]["seed"] == seed
    samples = rlcore.episodes(mdp, 100, 100, np.random.default_rng(seed))
    pairs = {tuple(sorted(p)) for p in zip(samples.s, samples.s_next) if p[0] != p[1]}
    assert data["runs"][0]["smoothness"] == pytest.approx(sum((V[i] - V[j]) ** 2 for i, j in pairs), rel=1e-9)
    unit = sum((V[i] - V[j]) ** 2 for i, j, _ in maze_edges("difficult-rooms"))
    assert data["complete_unit_graph"] == pytest.approx(unit, rel=1e-9)
    # an estimated graph is a unit-weight subgraph of the complete one: never rougher
    assert all(r["smoothness"] <= unit + 1e-6 for r in data["runs"])
    assert data["ratio"] == pytest.approx(data["estimated"]["mean"] / data["true"])


def test_fig_4_6_nested_pvf_curves(quick):
    data = quick("fig4.6")
    V = rlcore.optimal_values(rlcore.load_env("difficult-rooms"))
    assert data["dims"][0] == 1 and data["dims"][-1] == data["n_states"]
    curves = [data["true"][k] for k in data["true"]] + [data["estimated"][k]["mean"] for k in data["estimated"]]
    for curve in curves:
        assert np.all(np.diff(curve) <= 1e-9 * max(curve))  # nested bases: never worse with more PVFs
        assert curve[-1] <= 1e-9 * curve[0]  # a full basis fits exactly
    # PVF 1 of a connected graph is constant (combinatorial L): the fit is the mean
    assert data["true"]["combinatorial"][0] == pytest.approx(np.var(V), rel=1e-9)


def test_fig_4_4_eigenvectors_by_hand(quick):
    data = quick("fig4.4")
    edges = maze_edges("two-room-small")
    n = data["n_states"]
    L = np.zeros((n, n))
    for i, j, w in edges:
        L[i, j] -= w; L[j, i] -= w; L[i, i] += w; L[j, j] += w
    np.testing.assert_allclose(data["eigenvalues"], np.linalg.eigvalsh(L)[:7], atol=1e-9)
    for k, v in data["eigenvectors"].items():
        np.testing.assert_allclose(L @ np.array(v), data["eigenvalues"][int(k) - 1] * np.array(v), atol=1e-9)
    assert data["first_eigenvector_spread"] < 1e-9
    v2, labels = np.array(data["eigenvectors"]["2"]), data["labels"]
    rooms = {lab: np.sign(v2[[i for i, x in enumerate(labels) if x == lab]]) for lab in set(labels) - {DOORWAY}}
    assert data["v2_room_sign_agreement"] == np.mean(np.concatenate(
        [s == (1 if (s > 0).sum() >= (s < 0).sum() else -1) for s in rooms.values()]))
    maze = rlcore.load_maze("two-room-small")
    for s, (r, c) in enumerate(maze.cells()):
        assert data["grid_maps"]["3"][r][c] == pytest.approx(data["eigenvectors"]["3"][s])
    assert data["grid_maps"]["3"][0][0] is None  # a wall


def test_rooms_and_doorways_of_the_four_room():
    maze = rlcore.load_maze("four-room")
    assert sorted(doorway_cells(maze)) == [(3, 6), (6, 2), (7, 9), (10, 6)]
    labels = room_labels(maze).tolist()
    assert sorted(labels.count(f"room {k}") for k in range(1, 5)) == [20, 25, 25, 30]
    assert labels.count(DOORWAY) == 4 and len(labels) == 104


def test_fig_4_9_graphwave_symmetry(quick):
    data = quick("fig4.9")
    assert len(corner_cells(rlcore.load_maze("two-room"))) == 8 == len(data["corners"])
    small = rlcore.load_env("two-room-small")
    cells = rlcore.load_maze("two-room-small").cells()
    mirror = {s: cells.index((6 - r, c)) for s, (r, c) in enumerate(cells)}
    assert mirror in automorphisms(small)
    sym = {s["env"]: s for s in data["symmetry"]}
    assert sym["two-room-small"]["n_automorphisms"] >= 2
    assert sym["two-room-small"]["max_automorphic_distance"] < 1e-9 * sym["two-room-small"]["mean_pairwise_distance"]
    assert sym["two-room"]["n_automorphisms"] == 1  # its door is off-centre: no symmetry
    V = np.array(data["values"])
    assert data["mse"] == pytest.approx(np.mean((np.array(data["fitted"]) - V) ** 2))
    assert data["dim"] == min(70, rlcore.REGISTRY["graphwave"].max_dim(rlcore.load_env("two-room"), {}))


def test_fig_4_11_through_the_command_line(tmp_path, capsys):
    assert main(["reproduce", "fig4.11", "--quick", "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "fig4.11.json").read_text())
    assert (tmp_path / "fig4.11.html").stat().st_size > 10_000
    mdp = rlcore.load_env("three-room")
    samples = rlcore.random_walks(mdp, 500, 100, np.random.default_rng(0))
    seen = set(samples.s[samples.s != samples.s_next]) | set(samples.s_next[samples.s != samples.s_next])
    assert data["estimated_graph"]["unvisited_states"] == mdp.n_states - len(seen)
    V = rlcore.value_iteration(mdp)
    for mse in data["mse"]["pvf"] + data["mse"]["node2vec"]:
        assert 0.0 <= mse <= np.mean(V ** 2)  # theta = 0 is a candidate fit
    assert np.all(np.diff(data["mse"]["pvf"]) <= 1e-9)
    assert "summary" in json.loads(capsys.readouterr().out)


def test_fig_5_1_q_sweep(quick):
    data = quick("fig5.1")
    from rlcore.studies.ch5_node2vec_q import node2vec_mse
    seed = run_seeds(0, data["settings"]["n_runs"])[0]
    for env, d in data["envs"].items():
        mdp = section51_env(env)
        V = rlcore.random_policy_values(mdp)
        assert d["dim"] == mdp.n_states // 2
        assert all(0 <= m <= np.mean(V ** 2) for runs in d["mse"] for m in runs)
        assert d["mean"] == pytest.approx([np.mean(m) for m in d["mse"]])
    four = data["envs"]["four-room"]
    assert four["mse"][-1][0] == node2vec_mse("four-room", data["q_values"][-1], seed)  # same seed, same number


def hand_silhouette(X, labels):
    X, labels = np.asarray(X), np.asarray(labels)
    D = np.linalg.norm(X[:, None] - X[None], axis=-1)
    scores = []
    for i in range(len(X)):
        same = (labels == labels[i]) & (np.arange(len(X)) != i)
        a = D[i, same].mean()
        b = min(D[i, labels == other].mean() for other in set(labels) - {labels[i]})
        scores.append((b - a) / max(a, b))
    return np.mean(scores)


@pytest.mark.parametrize("study_id", ["fig5.2", "fig5.5"])
def test_pca_room_scores(quick, study_id):
    data = quick(study_id)
    entry = data["embeddings"][0]
    pts, labels = np.array(entry["points"]), np.array(data["labels"])
    rooms = labels != DOORWAY
    assert entry["scores"]["silhouette_2d"] == pytest.approx(hand_silhouette(pts[rooms], labels[rooms]))
    D = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    inner = D[np.ix_(rooms, rooms)] + np.diag(np.full(rooms.sum(), np.inf))
    isolation = D[np.ix_(~rooms, rooms)].min(axis=1) / np.median(inner.min(axis=1))
    np.testing.assert_allclose(entry["scores"]["doorway_isolation"], isolation)
    assert sum(entry["explained_variance"]) <= 1.0 + 1e-12
    assert len(data["values"]) == len(pts) == 104


def test_fig_5_9_sr_and_similarity(quick):
    data = quick("fig5.9")
    mdp = with_gamma(section51_env("four-room"), data["settings"]["sr_gamma"])
    sr = rlcore.successor_representation(mdp)
    pi = mdp.uniform_policy()
    np.testing.assert_allclose(sr @ mdp.policy_reward(pi), rlcore.policy_evaluation(mdp, pi), atol=1e-10)
    centred = sr - sr.mean(axis=0)
    top2 = np.linalg.svd(centred, full_matrices=False)[2][:2].T
    np.testing.assert_allclose(np.abs(centred @ top2), np.abs(data["embeddings"][0]["points"]), atol=1e-8)
    rot = np.linalg.qr(np.random.default_rng(1).standard_normal((104, 104)))[0]
    assert linear_cka(sr, 3.0 * sr @ rot) == pytest.approx(1.0)
    assert 0.0 <= data["similarity"]["cka_state2vec_sr"] <= 1.0


def test_pvf_maps_are_networkx_laplacian_eigenvectors(quick):
    data = quick("figA.3")
    tree = rlcore.low_stretch_tree(8)
    L = nx.laplacian_matrix(tree, nodelist=list(tree.nodes())).toarray().astype(float)
    np.testing.assert_allclose(data["eigenvalues"], np.linalg.eigvalsh(L)[:18], atol=1e-9)
    U = np.array(data["features"])
    np.testing.assert_allclose(L @ U, U * np.array(data["eigenvalues"]), atol=1e-9)
    np.testing.assert_allclose(U.T @ U, np.eye(18), atol=1e-9)


@pytest.mark.parametrize("study_id", ["figA.2", "figA.6"])
def test_node2vec_span_holds_rank_many_pvfs(quick, study_id):
    data = quick(study_id)
    r2 = np.array(data["pvf_r2_in_node2vec_span"])
    assert np.all((r2 >= -1e-12) & (r2 <= 1 + 1e-12))
    F = rlcore.compute_features(section51_env(data["env"]), rlcore.FeatureSpec.of(
        "node2vec", data["settings"]["dim"], 0, p=1.0, q=data["settings"]["q"], walk_length=10, window=3,
        engine=data["settings"]["engine"]))          # the recorded studies pin gensim
    np.testing.assert_array_equal(F[:, :18], np.array(data["features"]))
    # an orthonormal basis splits the span: the R^2 of all PVFs add up to its rank
    assert r2.sum() == pytest.approx(np.linalg.matrix_rank(F), rel=1e-8)
    assert span_r2(F, F[:, :3]) == pytest.approx(np.ones(3))


def test_fig_5_3_best_matches(quick):
    data = quick("fig5.3")
    for pair in data["pairs"]:
        r = np.corrcoef(pair["pvf_values"], pair["node2vec_values"])[0, 1]
        assert pair["abs_correlation"] == pytest.approx(abs(r))


@pytest.mark.parametrize("study_id", [s for s in CH4_5 if s != "fig4.11"])
def test_figures_and_summaries_build(quick, study_id):
    study = get_study(study_id)
    data = quick(study_id)
    json.dumps(data)
    assert len(study.figure(data).data) > 0
    assert study.summary(data)


def test_fig_4_6_curve_is_the_least_squares_fit():
    from rlcore.studies.ch4_smoothness import pvf_mse_run, sampled_graph
    dims = [1, 5, 20, 60]
    seed = run_seeds(0, 1)[0]
    mdp = rlcore.load_env("difficult-rooms")
    V = rlcore.optimal_values(mdp)
    W = sampled_graph("difficult-rooms", seed, 100, 100)
    U = rlcore.smallest_eigenpairs(rlcore.laplacian(W, normalized=True), 60)[1]
    curves = pvf_mse_run("difficult-rooms", seed, 100, 100, dims)
    np.testing.assert_allclose(curves["normalized"], rlcore.mse_by_dimension(U, V, dims), rtol=1e-8, atol=1e-9)


def test_pca_scores_over_seeds_start_with_the_drawn_embedding(quick):
    entry = quick("fig5.2")["embeddings"][0]
    spread = entry["over_seeds"]
    assert spread["silhouette_2d"]["n"] == 2
    assert spread["silhouette_2d"]["min"] <= entry["scores"]["silhouette_2d"] <= spread["silhouette_2d"]["max"]
    assert entry["scores"]["doorways_isolated"] == sum(x > 1 for x in entry["scores"]["doorway_isolation"])


def test_table_4_1_thesis_weights_by_hand(quick):
    data = quick("tab4.1")
    V = rlcore.optimal_values(rlcore.load_env("difficult-rooms"))
    by_hand = sum((0.2 if w == 0.2 else 1.0) * (V[i] - V[j]) ** 2 for i, j, w in maze_edges("difficult-rooms"))
    assert data["true_with_thesis_weights"] == pytest.approx(by_hand, rel=1e-9)


def test_fig_5_1_readings_run_the_stated_settings_on_the_same_seeds(quick):
    from rlcore.studies.ch5_node2vec_q import node2vec_mse
    data = quick("fig5.1")
    seed = run_seeds(0, data["settings"]["n_runs"])[0]
    one = data["readings"]["1 epoch, four-room d = 84"]["envs"]["four-room"]
    assert one["dim"] == 84
    assert one["mse"][0][0] == node2vec_mse("four-room", data["q_values"][0], seed, {"epochs": 1}, dim=84)
    # Tree and torus keep d = |S|/2 under every reading.
    assert data["readings"]["1 epoch, four-room d = 84"]["envs"]["tree"]["dim"] == 32


def test_table_4_1_chained_episodes_by_hand(quick):
    """The chained reading adds the edges from each episode's last state to the next one's first."""
    data = quick("tab4.1")
    mdp = rlcore.load_env("difficult-rooms")
    V = rlcore.optimal_values(mdp)
    seed = data["runs"][0]["seed"]
    samples = rlcore.episodes(mdp, 100, 100, np.random.default_rng(seed))
    pairs = {tuple(sorted(p)) for p in zip(samples.s, samples.s_next) if p[0] != p[1]}
    ends = np.flatnonzero(np.diff(samples.episode))
    pairs |= {tuple(sorted(p)) for p in zip(samples.s_next[ends], samples.s[ends + 1]) if p[0] != p[1]}
    assert data["runs"][0]["chained"] == pytest.approx(sum((V[i] - V[j]) ** 2 for i, j in pairs), rel=1e-9)
    ratio = data["ratio_by_reading"]["V*, episodes apart"]["mean"]
    assert ratio == pytest.approx(np.mean([r["smoothness"] for r in data["runs"]]) / data["true"])
