"""Issue 25: GRPI's readings of Alg. 1 (normalised PVFs, episodes that stop, node2vec on the
samples), LSPI's cycles, tied eigenvalues at the PVFs' cut, and same seed same JSON.

References are independent of the code under test: a dense normalised Laplacian written out
here, eigenvalues grouped by hand, trajectories cut by a plain loop over the samples, and a
policy-iteration loop on LSTDQ's normal equations built here from the sample list.
"""

import importlib
import json

import numpy as np
import pytest

import rlcore
from rlcore import FeatureSpec, InputError, compute_features
from rlcore.cli import main
from rlcore.control import GRPIConfig, collect, grpi, lspi
from rlcore.control.grpi import TEXT_READINGS, grpi_method
from rlcore.control.lstd import initial_policy_of
from rlcore.representations import node2vec as n2v
from rlcore.representations.pvf import cut_tie, pvf_basis, pvf_basis_of
from rlcore.sampling import Transitions, episodes, random_walks

#: Two 3 x 3 rooms joined by one door in the middle: mirror-symmetric, so its spectrum has ties.
TWO_ROOMS = "#########\n#...#...#\n#.......#\n#...#...#\n#########"
#: A corridor: a path graph, whose Laplacian eigenvalues are all distinct.
CORRIDOR = "#########\n#.......#\n#########"


def mdp_of(text: str):
    return rlcore.maze_to_mdp(rlcore.parse_maze(text, require_goal=False))


def projector(vectors: np.ndarray) -> np.ndarray:
    q, _ = np.linalg.qr(vectors)
    return q @ q.T


def dense_normalised_laplacian(W: np.ndarray) -> np.ndarray:
    deg = W.sum(axis=1)
    inv = np.where(deg > 0, 1.0 / np.sqrt(np.where(deg > 0, deg, 1.0)), 0.0)
    return np.diag(deg > 0).astype(float) - inv[:, None] * W * inv[None, :]   # D^-1/2 (D - W) D^-1/2


def hand_groups(values: np.ndarray, tol: float = 1e-8) -> list[tuple[int, int]]:
    """(first, last), 1-based, of each run of equal eigenvalues."""
    groups, first = [], 1
    for k in range(1, values.size):
        if values[k] - values[k - 1] > tol:
            groups.append((first, k))
            first = k + 1
    return groups + [(first, values.size)]


# ---- the normalised PVFs against a dense reference --------------------------------------

@pytest.mark.parametrize("graph", ["true", "estimated"])
def test_normalised_pvfs_span_the_dense_reference_eigenvectors(graph):
    mdp = rlcore.load_env("two-room-small")
    data = random_walks(mdp, 20, 50, np.random.default_rng(4))
    W = (rlcore.ground_truth_graph(mdp) if graph == "true" else rlcore.estimated_graph(mdp.n_states, data)).toarray()
    vals, vecs = np.linalg.eigh(dense_normalised_laplacian(W))
    ends = [last for _, last in hand_groups(vals)]
    for d in [e for e in ends if 2 <= e <= 12][:4]:            # cuts without a tie: the span is unique
        phi = compute_features(mdp, FeatureSpec.of("pvf", d, graph=graph, laplacian="normalized"), data)
        np.testing.assert_allclose(phi.T @ phi, np.eye(d), atol=1e-10)
        np.testing.assert_allclose(projector(phi), projector(vecs[:, :d]), atol=1e-8)


def test_grpi_pvfs_are_the_normalised_ones_of_the_samples_graph():
    mdp = rlcore.load_env("two-room-small")
    result = grpi(mdp, GRPIConfig.of("pvf", 6, num_walks=30, walk_length=40), np.random.default_rng(2))
    W = rlcore.estimated_graph(mdp.n_states, result.data).toarray()
    vals, vecs = np.linalg.eigh(dense_normalised_laplacian(W))
    phi = result.features.reshape(mdp.n_states, mdp.n_actions, -1)[:, 0, :6]  # block of action 0
    assert vals[6] - vals[5] > 1e-8 and result.tie is None                    # no tie at this cut
    np.testing.assert_allclose(projector(phi), projector(vecs[:, :6]), atol=1e-8)


# ---- ties at the cut ----------------------------------------------------------------------

@pytest.mark.parametrize("normalized", [False, True])
def test_the_tie_detector_finds_the_symmetric_rooms_ties_and_none_on_a_corridor(normalized):
    rooms = mdp_of(TWO_ROOMS)
    W = rlcore.ground_truth_graph(rooms)
    L = rlcore.laplacian(W, normalized).toarray()
    vals = np.linalg.eigvalsh(L)
    groups = hand_groups(vals)
    assert any(last > first for first, last in groups)               # the maze does have a tie
    for d in range(1, rooms.n_states):
        tie = pvf_basis(W, d, normalized).tie
        group = next(g for g in groups if g[0] <= d <= g[1])
        if group[1] > d:
            assert tie is not None and (tie.first, tie.last) == group and tie.extra == group[1] - d
            assert tie.value == pytest.approx(vals[d - 1], abs=1e-9)
        else:
            assert tie is None
    corridor = rlcore.ground_truth_graph(mdp_of(CORRIDOR))
    assert all(pvf_basis(corridor, d, normalized).tie is None for d in range(1, 7))


def test_the_eigenspace_reading_is_the_unique_span_of_every_eigenvector_up_to_the_cut():
    rooms = mdp_of(TWO_ROOMS)
    W = rlcore.ground_truth_graph(rooms)
    vals, vecs = np.linalg.eigh(rlcore.laplacian(W).toarray())
    d = next(first for first, last in hand_groups(vals) if last > first)   # the first tie's first vector
    keep, whole = pvf_basis(W, d, False, "keep"), pvf_basis(W, d, False, "eigenspace")
    assert keep.vectors.shape[1] == d and whole.vectors.shape[1] == whole.tie.last > d
    np.testing.assert_allclose(projector(whole.vectors), projector(vecs[:, :whole.tie.last]), atol=1e-8)
    np.testing.assert_allclose(keep.vectors, compute_features(rooms, FeatureSpec.of("pvf", d)))
    # The solver's pick is one d-space inside the unique whole one.
    np.testing.assert_allclose(projector(whole.vectors) @ keep.vectors, keep.vectors, atol=1e-8)
    spec = FeatureSpec.of("pvf", d)
    np.testing.assert_allclose(pvf_basis_of(rooms, spec).vectors, compute_features(rooms, spec))


def test_cut_tie_chains_close_eigenvalues_and_ignores_gaps():
    vals = np.array([0.0, 0.5, 0.5, 0.5 + 5e-9, 0.9, 1.0])
    tie = cut_tie(vals, 2)
    assert (tie.first, tie.last, tie.extra) == (2, 4, 2)
    assert cut_tie(vals, 4) is None and cut_tie(vals, 1) is None
    assert cut_tie(vals, 6) is None                                    # no lambda_(d+1): nothing to tie


def test_grpi_reports_a_tie_and_the_eigenspace_reading_widens_the_basis():
    mdp = mdp_of(TWO_ROOMS.replace("#...#...#\n#########", "#...#..G#\n#########"))
    vals = np.linalg.eigvalsh(rlcore.laplacian(rlcore.ground_truth_graph(mdp), True).toarray())
    d = next(k for k in range(1, mdp.n_states) if vals[k] - vals[k - 1] <= 1e-8)   # lambda_d = lambda_(d+1)
    settings = dict(graph="true", num_walks=40, walk_length=40)
    kept = grpi(mdp, GRPIConfig.of("pvf", d, **settings), np.random.default_rng(0))
    whole = grpi(mdp, GRPIConfig.of("pvf", d, ties="eigenspace", **settings), np.random.default_rng(0))
    assert kept.tie is not None and kept.tie.dim == d and kept.tie.value == pytest.approx(vals[d - 1])
    assert kept.features.shape[1] == d * mdp.n_actions
    assert whole.features.shape[1] == kept.tie.last * mdp.n_actions
    assert grpi(mdp, GRPIConfig.of("pvf", d - 1, **settings), np.random.default_rng(0)).tie is None
    with pytest.raises(InputError, match="PVFs"):
        GRPIConfig.of("random", 2, ties="eigenspace")


# ---- node2vec's sample-walk reading ---------------------------------------------------------

def hand_trajectories(data: Transitions) -> list[list[int]]:
    walks, current = [], None
    for k in range(len(data)):
        if current is None or data.episode[k] != data.episode[k - 1] or data.s[k] != data.s_next[k - 1]:
            if current is not None:
                walks.append(current)
            current = [int(data.s[k])]
        current.append(int(data.s_next[k]))
    return walks + [current]


@pytest.mark.parametrize("on_goal", ["stop", "reset"])
def test_node2vec_on_the_samples_trains_on_exactly_the_samples_trajectories(monkeypatch, on_goal):
    mdp = rlcore.load_env("two-room-small")
    data = collect(mdp, 6, 40, np.random.default_rng(5), "random", on_goal)
    seen = {}
    real = n2v.cooccurrence_counts

    def spy(walks, n_nodes, window, *args):
        seen["walks"] = [list(row[row >= 0]) for row in np.asarray(walks)]
        return real(walks, n_nodes, window, *args)

    monkeypatch.setattr(n2v, "cooccurrence_counts", spy)
    spec = FeatureSpec.of("node2vec", 4, 0, corpus="samples", graph="estimated")
    compute_features(mdp, spec, data)
    assert seen["walks"] == hand_trajectories(data)
    if on_goal == "stop":      # one trajectory per episode: its states in order, the last s' included
        assert seen["walks"] == [list(data.s[data.episode == e]) + [int(data.s_next[data.episode == e][-1])]
                                 for e in np.unique(data.episode)]
    # p, q and the walk counts play no part in the samples reading.
    other = FeatureSpec.of("node2vec", 4, 0, corpus="samples", graph="estimated", q=0.25, num_walks=3)
    np.testing.assert_array_equal(compute_features(mdp, spec, data), compute_features(mdp, other, data))


def test_padded_walks_count_the_same_pairs_as_the_walks_one_by_one():
    from rlcore.skipgram import PAD, cooccurrence_counts
    walks = [[0, 1, 2, 3, 2], [3, 3, 1], [4, 0]]
    padded = np.full((3, 5), PAD)
    for i, w in enumerate(walks):
        padded[i, :len(w)] = w
    C, tokens = cooccurrence_counts(padded, 5, 2, sample=0)
    expected = np.zeros((5, 5))
    for w in walks:
        for i in range(len(w)):
            for r, weight in ((1, 1.0), (2, 0.5)):
                if i + r < len(w):
                    expected[w[i], w[i + r]] += weight
                    expected[w[i + r], w[i]] += weight
    np.testing.assert_allclose(C.toarray(), expected)
    np.testing.assert_array_equal(tokens, np.bincount(sum(walks, []), minlength=5))


# ---- LSPI's endings -------------------------------------------------------------------------

def chain_samples(n_states: int = 5) -> Transitions:
    """Every (s, a) of a deterministic chain once: left (0) / right (1), entering the last state pays 1 and ends."""
    rows = [(s, a, float(t == n_states - 1), t, 0.0 if t == n_states - 1 else 0.9)
            for s in range(n_states - 1) for a in (0, 1) for t in [max(s - 1, 0) if a == 0 else s + 1]]
    s, a, r, t, g = map(np.array, zip(*rows))
    return Transitions(s, a, r, t, g, np.zeros(len(rows), dtype=int))


#: One feature per pair (rows s * 2 + a), a poor basis: Q = theta phi, so the greedy policy flips with theta's sign.
CYCLING_PHI = np.array([1, 2, 1, 2, 2, 0, 1, 1, 0, 0], dtype=float)[:, None]


def hand_policy_iteration(phi, data, n_actions, policy, iterations, epsilon=1e-2):
    """theta_k = LSTDQ(pi_(k-1)) from the sample list (normal equations written out), pi_k greedy."""
    S = phi.shape[0] // n_actions
    out = []
    for _ in range(iterations):
        pi = np.zeros((S, n_actions))
        if policy.ndim == 1:
            pi[np.arange(S), policy] = 1.0
        else:
            pi = policy
        M, b = epsilon * np.eye(phi.shape[1]), np.zeros(phi.shape[1])
        for s, a, r, t, g in zip(data.s, data.a, data.r, data.s_next, data.discount):
            x = phi[s * n_actions + a]
            nxt = sum(pi[t, b_] * phi[t * n_actions + b_] for b_ in range(n_actions))
            M += np.outer(x, x - g * nxt)
            b += r * x
        theta = np.linalg.solve(M, b)
        policy = np.argmax((phi @ theta).reshape(S, n_actions), axis=1)
        out.append((theta, policy))
    return out


def test_lspi_detects_the_cycle_of_a_poor_basis_and_ends_where_the_cap_would(monkeypatch):
    data = chain_samples()
    hand = hand_policy_iteration(CYCLING_PHI, data, 2, np.full((5, 2), 0.5), 20)
    policies = [p for _, p in hand]
    # The hand loop cycles with period 2 between two distinct policies from its second iterate on.
    assert not np.array_equal(policies[1], policies[2])
    assert all(np.array_equal(policies[k], policies[k + 2]) for k in range(1, 18))
    lstd_module = importlib.import_module("rlcore.control.lstd")   # rlcore.control.lstd is also a function
    solves = []
    real = lstd_module.lstdq
    monkeypatch.setattr(lstd_module, "lstdq", lambda *a, **k: solves.append(1) or real(*a, **k))
    result = lspi(CYCLING_PHI, data, 2, max_iterations=20)
    assert (result.ending, result.cycle_length, result.iterations) == ("cycle", 2, 20)
    assert not result.converged
    np.testing.assert_array_equal(result.policy, policies[-1])
    np.testing.assert_allclose(result.theta, hand[-1][0])
    assert len(solves) < 20                                          # the cycle is replayed, not re-solved


def test_lspi_endings_converged_and_cap_and_the_zero_weight_start():
    data = chain_samples()
    onehot = np.eye(10)
    done = lspi(onehot, data, 2)
    assert (done.ending, done.cycle_length) == ("converged", 0) and done.converged
    capped = lspi(CYCLING_PHI, data, 2, max_iterations=2)
    assert capped.ending in ("cap", "cycle") and not capped.converged
    zero = initial_policy_of("zero", 5, 2)
    np.testing.assert_array_equal(zero, np.zeros(5, dtype=int))      # argmax of Q = 0: ties to action 0
    hand = hand_policy_iteration(onehot, data, 2, zero, 1)
    start = lspi(onehot, data, 2, initial_policy=zero, max_iterations=1)
    np.testing.assert_allclose(start.theta, hand[0][0])
    with pytest.raises(InputError, match="start"):
        initial_policy_of("ones", 5, 2)


def test_a_cycle_back_to_a_deterministic_start_is_a_cycle():
    data = chain_samples()
    hand = hand_policy_iteration(CYCLING_PHI, data, 2, np.full((5, 2), 0.5), 3)
    start = hand[1][1]                                   # a policy on the 2-cycle
    result = lspi(CYCLING_PHI, data, 2, initial_policy=start, max_iterations=20)
    assert (result.ending, result.cycle_length) == ("cycle", 2)


# ---- the defaults, the page's widgets and the JSON -------------------------------------------

def test_grpi_defaults_follow_the_text_and_the_widgets_show_them():
    assert GRPIConfig().on_goal == "stop"
    assert TEXT_READINGS == {"pvf": {"laplacian": "normalized"}, "node2vec": {"corpus": "samples"}}
    for name, readings in TEXT_READINGS.items():
        method = grpi_method(name)
        assert {p.name: p.default for p in method.params if p.name in readings} == readings
        assert not {"graph", "sample_walks", "sample_steps"} & {p.name for p in method.params}
    # The registry keeps §3.3.1's combinatorial Laplacian and §5.1's graph walks for the value fits.
    assert rlcore.REGISTRY["pvf"].defaults()["laplacian"] == "combinatorial"
    assert rlcore.REGISTRY["node2vec"].defaults()["corpus"] == "graph"
    # Default stop: the samples are episodes that end at the goal (the stop collection, same seed).
    mdp = rlcore.load_env("two-room-small")
    result = grpi(mdp, GRPIConfig.of("pvf", 5, num_walks=10, walk_length=60), np.random.default_rng(1))
    walk_rng = np.random.default_rng(1).spawn(3)[0]
    expected = episodes(mdp, 10, 60, walk_rng)
    np.testing.assert_array_equal(result.data.s, expected.s)


READINGS = [
    (),
    ("--laplacian", "combinatorial", "--on-goal", "reset"),
    ("--ties", "eigenspace"),
    ("--lspi-start", "zero"),
]


@pytest.mark.parametrize("method,extra", [("pvf", r) for r in READINGS] + [
    ("node2vec", ("--corpus", "samples")), ("node2vec", ("--corpus", "graph", "--on-goal", "reset"))])
def test_same_seed_same_json_for_every_reading(capsys, method, extra):
    args = ["grpi", "--maze", "two-room-small", "--method", method, "--dim", "6", "--num-walks", "40",
            "--walk-length", "60", "--seed", "2", *extra]
    assert main(args) == 0
    first = capsys.readouterr()
    assert main(args) == 0
    again = capsys.readouterr()
    assert first.out == again.out and first.err == again.err
    data = json.loads(first.out)
    assert data["lspi_ending"] in ("converged", "cycle", "cap")
    assert data["converged"] == (data["lspi_ending"] == "converged")
    assert (data["cycle_length"] > 0) == (data["lspi_ending"] == "cycle")
    assert data["tie"] is None or data["tie"]["last"] > data["tie"]["dim"] == 6
    assert ("tied eigenvalues" in first.err) == (data["tie"] is not None)


def test_the_cli_reports_a_tie_on_the_symmetric_rooms(capsys, tmp_path):
    maze = tmp_path / "rooms.txt"
    maze.write_text(TWO_ROOMS.replace("#...#...#\n#########", "#...#..G#\n#########") + "\n")
    mdp = rlcore.maze_to_mdp(rlcore.parse_maze(maze.read_text()))
    vals = np.linalg.eigvalsh(rlcore.laplacian(rlcore.ground_truth_graph(mdp), True).toarray())
    d = next(k for k in range(1, mdp.n_states) if vals[k] - vals[k - 1] <= 1e-8)
    code = main(["grpi", "--maze", str(maze), "--method", "pvf", "--dim", str(d), "--graph", "true",
                 "--num-walks", "50", "--walk-length", "50"])
    out = capsys.readouterr()
    assert code == 0, out.err
    data = json.loads(out.out)
    assert data["tie"]["dim"] == d and data["tie"]["last"] > d and "tied eigenvalues" in out.err
