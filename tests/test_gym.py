"""rlcore.gym: the Gymnasium maze steps by the FiniteMDP's own P and R_sas."""

import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import chisquare

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import rlcore  # noqa: E402
import rlcore.gym as rg  # noqa: E402

# Start top-left, a difficult cell right of the start's neighbour, a danger cell
# below the corridor, the goal at the right end of the bottom row.
TEXT = """\
#######
#S..~.#
#.#X#.#
#...~G#
#######"""


def make(maze=TEXT, **kwargs):
    return gymnasium.make(rg.ENV_ID, maze=maze, **kwargs)


def state_of(env, cell):
    return int(np.flatnonzero((env.unwrapped.mdp.coords == cell).all(axis=1))[0])


@pytest.mark.parametrize("maze", ["four-room", TEXT])
@pytest.mark.parametrize("render_mode", ["rgb_array", "ansi"])
def test_check_env_passes_without_warnings(maze, render_mode):
    env = make(maze, render_mode=render_mode)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)


def test_spaces_match_the_mdp_and_the_maze_action_order():
    env = make("four-room")
    mdp = rlcore.load_env("four-room")
    assert env.observation_space == gymnasium.spaces.Discrete(mdp.n_states)
    assert env.action_space == gymnasium.spaces.Discrete(4)
    assert env.spec.max_episode_steps == rg.MAX_EPISODE_STEPS == 100
    # Action 1 is "right": from (1, 1) a successful move lands on (1, 2).
    s = state_of(env, (1, 1))
    seen = set()
    for seed in range(20):
        env.reset(seed=seed, options={"state": s})
        seen.add(env.step(1)[4]["cell"])
    assert seen == {(1, 1), (1, 2)}


def test_maze_from_preset_path_and_text_give_the_same_mdp(tmp_path):
    path = tmp_path / "mine.txt"
    path.write_text(TEXT)
    by_text, by_path = make(TEXT).unwrapped.mdp, make(str(path)).unwrapped.mdp
    assert (by_text.P_dense() == by_path.P_dense()).all()
    preset = make("obstacle-room").unwrapped.mdp
    assert (preset.P_dense() == rlcore.load_env("obstacle-room").P_dense()).all()
    one_line = make("S.~.G").unwrapped
    assert one_line.maze.rows == ("S.~.G",)


def empirical(env, s, a, n, seed):
    counts = np.zeros(env.observation_space.n, dtype=int)
    env.reset(seed=seed)
    for _ in range(n):
        env.reset(options={"state": s})
        counts[env.step(a)[0]] += 1
    return counts


@pytest.mark.parametrize("cell, action, expected", [
    ((1, 2), 1, {(1, 3): 0.9, (1, 2): 0.1}),   # free -> free
    ((1, 3), 1, {(1, 4): 0.2, (1, 3): 0.8}),   # free -> difficult
    ((1, 1), 0, {(1, 1): 1.0}),                # bump into a wall
    ((3, 4), 1, {(3, 5): 0.9, (3, 4): 0.1}),   # difficult -> goal
])
def test_transition_frequencies_match_P(cell, action, expected):
    env = make().unwrapped
    mdp = env.mdp
    s = state_of(env, cell)
    row = mdp.P[action].toarray()[s]
    assert {tuple(mdp.coords[t]): p for t, p in enumerate(row) if p > 0} == pytest.approx(expected)
    n = 4000
    counts = empirical(env, s, action, n, seed=11)
    support = row > 0
    assert counts[~support].sum() == 0
    if support.sum() > 1:
        assert chisquare(counts[support], n * row[support]).pvalue > 1e-3


def test_chi_square_detects_wrong_dynamics():
    """The frequency test has power: entering a difficult cell w.p. 0.9 instead of 0.2 is rejected."""
    env = make().unwrapped
    s, target = state_of(env, (1, 3)), state_of(env, (1, 4))
    counts = empirical(env, s, 1, 4000, seed=11)
    observed = counts[[target, s]]
    assert chisquare(observed, 4000 * np.array([0.2, 0.8])).pvalue > 1e-3
    assert chisquare(observed, 4000 * np.array([0.9, 0.1])).pvalue < 1e-12


def test_rewards_match_R_sas_along_a_random_rollout():
    env = make(max_episode_steps=10_000)
    mdp = env.unwrapped.mdp
    R = [r.toarray() for r in mdp.R_sas]
    P = [p.toarray() for p in mdp.P]
    rng = np.random.default_rng(5)
    s, _ = env.reset(seed=5)
    paid = set()
    for _ in range(3000):
        a = int(rng.integers(4))
        s_next, r, terminated, truncated, _ = env.step(a)
        assert P[a][s, s_next] > 0
        assert r == R[a][s, s_next]
        paid.add(r)
        s = env.reset()[0] if terminated else s_next
    assert paid == {0.0, -10.0, 100.0}


def test_same_seed_same_rollout_and_another_seed_differs():
    def rollout(seed):
        env = make("four-room")
        actions = np.random.default_rng(0).integers(4, size=60)
        out = [env.reset(seed=seed)[0]]
        for a in actions:
            s, r, terminated, truncated, _ = env.step(int(a))
            out.append((s, r, terminated, truncated))
            if terminated or truncated:
                out.append(env.reset()[0])
        return out

    assert rollout(3) == rollout(3)
    assert rollout(3) != rollout(4)


def test_reset_draws_from_the_start_distribution():
    env = make()
    start = state_of(env, (1, 1))
    assert {env.reset(seed=k)[0] for k in range(20)} == {start}
    open_env = make("four-room")
    mdp = open_env.unwrapped.mdp
    starts = {open_env.reset(seed=k)[0] for k in range(2000)}
    assert starts == set(np.flatnonzero(~mdp.terminal))


def test_entering_the_goal_terminates_and_the_time_limit_truncates():
    env = make()
    before, goal = state_of(env, (2, 5)), state_of(env, (3, 5))
    env.reset(seed=0, options={"state": before})
    for _ in range(50):
        s, r, terminated, truncated, info = env.step(2)  # down, into the goal
        if s == goal:
            break
        assert (r, terminated) == (0.0, False)
    assert (s, r, terminated, truncated, info["cell"]) == (goal, 100.0, True, False, (3, 5))

    short = make(max_episode_steps=5)
    short.reset(seed=0)  # the start (1, 1): "up" bumps into the wall every time
    flags = [short.step(0)[2:4] for _ in range(5)]
    assert flags == [(False, False)] * 4 + [(False, True)]


def test_rgb_array_colours_the_cells_and_the_agent():
    env = make(render_mode="rgb_array", cell_pixels=8)
    env.reset(seed=0)  # agent on the start (1, 1)
    image = env.render()
    assert image.shape == (5 * 8, 7 * 8, 3) and image.dtype == np.uint8

    def centre(r, c):
        return tuple(image[r * 8 + 4, c * 8 + 4])

    assert centre(0, 0) == rg.COLOURS["#"]
    assert centre(1, 2) == rg.COLOURS["."]
    assert centre(1, 4) == rg.COLOURS["~"]
    assert centre(2, 3) == rg.COLOURS["X"]
    assert centre(3, 5) == rg.COLOURS["G"]
    assert centre(1, 1) == rg.COLOURS["agent"]
    assert tuple(image[8, 8]) == rg.COLOURS["S"]  # the agent's cell keeps a border of its own colour
    assert len({rg.COLOURS[k] for k in "#.~XG"} | {rg.COLOURS["agent"]}) == 6


def test_ansi_shows_the_agent_in_the_maze_text():
    env = make(render_mode="ansi")
    env.reset(seed=0)
    assert env.render() == TEXT.replace("S", "A", 1) + "\n"


@pytest.mark.parametrize("kwargs, message", [
    ({"maze": "no-such-maze"}, "Unknown maze"),
    ({"maze": "torus"}, "graph environment"),
    ({"maze": "###\n#?G\n###"}, "unknown character"),
    ({"maze": "#####\n#..#\n#####"}, "equal length"),
    ({"maze": "...\n..."}, "no goal"),
    ({"maze": TEXT, "render_mode": "svg"}, "render_mode"),
    ({"maze": 3}, "maze must be"),
])
@pytest.mark.filterwarnings("ignore:.*render_mode.*:UserWarning")
def test_bad_input_raises_input_error(kwargs, message):
    with pytest.raises(rlcore.InputError, match=message):
        gymnasium.make(rg.ENV_ID, **kwargs)


def test_bad_action_and_start_state_raise_input_error():
    env = make().unwrapped
    with pytest.raises(rlcore.InputError, match="reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(rlcore.InputError, match="Unknown action"):
        env.step(4)
    with pytest.raises(rlcore.InputError, match="state index"):
        env.reset(options={"state": 10_000})


def test_rlcore_imports_without_gymnasium():
    code = ("import sys; sys.modules['gymnasium'] = None; import rlcore; "
            "assert 'gymnasium' not in [m for m in sys.modules if sys.modules[m] is not None]; "
            "print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         cwd=Path(rlcore.__file__).resolve().parent.parent)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"
