"""Contract tests over every environment (as Gymnasium's env checker) and maze parsing."""

import networkx as nx
import numpy as np
import pytest

import rlcore
from rlcore import InputError, parse_maze

ALL = list(rlcore.PRESETS)


@pytest.mark.parametrize("name", ALL)
def test_environment_contract(name):
    mdp = rlcore.load_env(name)
    for p in mdp.P:
        np.testing.assert_allclose(np.asarray(p.sum(axis=1)).ravel(), 1.0)
        assert p.min() >= 0.0
    for s in np.flatnonzero(mdp.terminal):
        for p, r in zip(mdp.P, mdp.R_sas):
            assert p[s, s] == 1.0 and r[s, s] == 0.0
    pi = mdp.uniform_policy()
    np.testing.assert_allclose(pi.sum(axis=1), 1.0)
    np.testing.assert_allclose(mdp.start_distribution().sum(), 1.0)
    assert 0.0 < mdp.gamma <= 1.0


@pytest.mark.parametrize("name", ["two-room-small", "open-world", "multichain", "torus"])
def test_same_seed_same_rollout(name):
    mdp = rlcore.load_env(name)
    a = rlcore.random_walks(mdp, 5, 30, np.random.default_rng(7))
    b = rlcore.random_walks(mdp, 5, 30, np.random.default_rng(7))
    c = rlcore.random_walks(mdp, 5, 30, np.random.default_rng(8))
    for key in ("s", "a", "r", "s_next", "discount"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key))
    assert not all(np.array_equal(getattr(a, k), getattr(c, k)) for k in ("s", "a", "s_next"))


def test_sampled_transitions_follow_P_and_stochastic_rewards():
    mdp = rlcore.load_env("obstacle-room")
    rng = np.random.default_rng(0)
    table = rlcore.TransitionTable.of(mdp)
    s = int(np.flatnonzero([lab == "(1,3)" for lab in mdp.labels])[0])  # below it is a '~' cell
    down, n = 2, 20_000
    s_next, r, disc = table.step(np.full(n, s), np.full(n, down), rng.random(n), rng.random(n))
    freq = np.bincount(s_next, minlength=mdp.n_states) / n
    np.testing.assert_allclose(freq, mdp.P[down][s].toarray().ravel(), atol=0.01)
    assert np.all(disc == mdp.gamma) and np.all(r == 0.0)
    goal = int(np.flatnonzero(mdp.terminal)[0])
    left_of_goal = int(np.flatnonzero(mdp.P[1][:, goal].toarray().ravel() > 0.5)[0])
    s_next, r, disc = table.step(np.full(n, left_of_goal), np.full(n, 1), rng.random(n), rng.random(n))
    assert np.mean(s_next == goal) == pytest.approx(0.9, abs=0.01)
    np.testing.assert_array_equal(r, np.where(s_next == goal, 100.0, 0.0))
    np.testing.assert_array_equal(disc, np.where(s_next == goal, 0.0, mdp.gamma))
    mc = rlcore.multichain_mdp(2, 2)
    bottleneck = mc.n_states - 2
    table = rlcore.TransitionTable.of(mc)
    _, rewards, disc = table.step(np.full(n, bottleneck), np.zeros(n, int), rng.random(n), rng.random(n))
    assert set(rewards) == {1.0, -1.0} and np.all(disc == 0.0)
    assert np.mean(rewards) == pytest.approx(0.8, abs=0.02)


def test_walks_restart_on_termination_and_episodes_stop():
    mdp = rlcore.load_env("two-room-small")
    walks = rlcore.random_walks(mdp, 50, 200, np.random.default_rng(2))
    ended = mdp.terminal[walks.s_next]
    assert ended.any()
    # After a terminal transition the next one of the same walk starts afresh, never from G.
    assert not mdp.terminal[walks.s].any()
    same_walk = walks.episode[1:] == walks.episode[:-1]
    continues = same_walk & ~ended[:-1]
    np.testing.assert_array_equal(walks.s[1:][continues], walks.s_next[:-1][continues])
    eps = rlcore.episodes(mdp, 30, 500, np.random.default_rng(3))
    last = np.r_[eps.episode[1:] != eps.episode[:-1], True]
    assert np.all(mdp.terminal[eps.s_next][~last] == False)  # noqa: E712
    assert np.all(mdp.terminal[eps.s_next[last]] | (np.bincount(eps.episode) == 500))


def test_thesis_layout_counts():
    counts = {name: rlcore.load_maze(name) for name in rlcore.MAZE_PRESETS}
    small = counts["two-room-small"]
    assert small.shape == (7, 8) and len(small.cells()) == 26
    two = counts["two-room"]
    assert two.shape == (10, 10) and len(two.cells()) == 57 and two.count("#") == 43
    obstacle = counts["obstacle-room"]
    assert obstacle.shape == (10, 10) and obstacle.count("~") == 14
    four = counts["four-room"]
    assert four.shape == (13, 13)
    assert rlcore.three_room_maze().shape == (50, 100)


def test_four_room_has_four_doorways():
    maze = rlcore.load_maze("four-room")
    rows = maze.rows
    doors = [(r, c) for r, c in maze.cells()
             if (rows[r - 1][c] == "#" and rows[r + 1][c] == "#") or (rows[r][c - 1] == "#" and rows[r][c + 1] == "#")]
    assert len(doors) == 4


def test_graph_environments_match_the_thesis():
    tree = rlcore.low_stretch_tree(8)
    assert tree.number_of_nodes() == 64 and nx.is_tree(tree)
    assert {d for _, d in tree.degree()} <= {1, 2, 3}
    torus = rlcore.load_env("torus")
    assert torus.n_states == 80
    mdp = rlcore.load_env("tree")
    # The default policy is the uniform random walk over real neighbours.
    P = mdp.policy_matrix(mdp.uniform_policy()).toarray()
    A = nx.to_numpy_array(tree, nodelist=list(tree.nodes()))
    np.testing.assert_allclose(P, A / A.sum(axis=1, keepdims=True))


def test_grid_dynamics_of_section_4_3_1():
    maze = parse_maze("#####\n#.~G#\n#####")
    mdp = rlcore.maze_to_mdp(maze)
    right, left = 1, 3
    P = mdp.P_dense()
    assert P[right, 0, 1] == pytest.approx(0.2) and P[right, 0, 0] == pytest.approx(0.8)
    assert P[right, 1, 2] == pytest.approx(0.9) and P[right, 1, 1] == pytest.approx(0.1)
    assert P[left, 0, 0] == 1.0  # bump into a wall
    R = mdp.R
    assert R[1, right] == pytest.approx(90.0)  # 0.9 x 100, paid only on moving into G
    assert R[0, left] == 0.0
    assert mdp.terminal.tolist() == [False, False, True]


def test_danger_cells_cost_on_entry():
    mdp = rlcore.maze_to_mdp(parse_maze("#####\n#.XG#\n#####"))
    assert mdp.R[0, 1] == pytest.approx(-9.0)
    assert not mdp.terminal[1]


@pytest.mark.parametrize("text, message", [
    ("###\n#.G#\n###", "equal length"),
    ("####\n#.q#\n#G.#\n####", "unknown character"),
    ("####\n####", "no free cell"),
    ("####\n#..#\n####", "no goal"),
    ("#####\n#.#G#\n#####", "walled in"),
    ("", "empty"),
    ("#S.S#\n#..G#", "more than one start"),
])
def test_bad_mazes_get_clear_messages(text, message):
    with pytest.raises(InputError, match=message):
        parse_maze(text)


def test_size_limit():
    with pytest.raises(InputError, match="limit"):
        parse_maze("\n".join(["." * 101] * 100 + ["G" + "." * 100]))


def test_a_maze_file_is_read_no_further_than_the_longest_accepted_maze(tmp_path):
    from rlcore.environments import load_maze
    from rlcore.maze import MAX_TEXT_CHARS

    huge = tmp_path / "huge.txt"
    with huge.open("wb") as f:                     # 1 GB, sparse: reading it whole would take seconds
        f.seek(2**30)
        f.write(b".")
    with pytest.raises(InputError, match="longer than"):
        load_maze(str(huge))
    edge = tmp_path / "edge.txt"                   # a valid maze with a BOM, CRLF and trailing blanks
    edge.write_bytes("\ufeff#####\r\n#..G#\r\n#####   \r\n".encode() + b" " * (MAX_TEXT_CHARS - 40))
    assert load_maze(str(edge)).shape == (3, 5)
