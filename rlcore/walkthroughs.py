"""Guided walkthroughs: one per thesis chapter, each step a page, its settings and a question.

A :class:`Step` names the app page it opens (``page``), the session settings that make
its point (``state``: the pages' widget keys), the figures it talks about (``figures``:
the pages' plotly chart keys), and a predict-then-reveal question whose answer is
*computed* here from rlcore on the step's own settings (``answer()``), never written
down.  Where the computed numbers contradict the thesis's story, the :class:`Answer`
carries a ``caveat`` that says so and why (also computed).

Pure data and rlcore: no Streamlit (the banner that shows a step is appkit/tour_banner.py).
Answers are cached per process (same settings, same numbers: every function is seeded).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .approximation import least_squares_fit, mse_by_dimension
from .credit import animation_frames, expected_traces, multichain_history, per_visit
from .credit.animation import sample_episodes
from .credit.engine import rmse
from .environments import PRESETS, load_env
from .graphs import ground_truth_graph
from .representations import REGISTRY, FeatureSpec, compute_features
from .representations.common import state_graph
from .maze import DOORWAY, room_labels
from .control.grpi import SET_BY_GRPI
from .views import CONTROL_TABS, CREDIT_ENVS, CREDIT_SCHEDULES, CREDIT_TABS, CREDIT_VIEWS, REPR_TABS
from .solvers import state_values


@dataclass(frozen=True)
class Answer:
    """The revealed answer: the right choice, its numbers, and where they disagree with the thesis."""

    correct: int
    text: str
    caveat: str | None = None


@dataclass(frozen=True, eq=False)
class Step:
    """One step: the page it opens with ``state``, the figures (chart keys) it names, a question."""

    title: str
    text: str
    page: str
    state: dict
    figures: tuple
    question: str
    choices: tuple
    answer: Callable[[], Answer] = field(repr=False)
    #: A page action the banner performs once on arrival (e.g. ``"ctl_learn"``: press Learn).
    press: str | None = None


@dataclass(frozen=True, eq=False)
class Chapter:
    key: str
    title: str
    steps: tuple


def _pick(value: float, edges: tuple) -> int:
    """Index of the first edge above ``value`` (the bin of a banded choice)."""
    return int(np.searchsorted(np.asarray(edges), value, side="right"))


def _maze_mdp(preset: str):
    return load_env(preset), PRESETS[preset].maze()


# --------------------------------------------------------------------- Chapter 4
@functools.lru_cache(maxsize=None)
def rooms_ratio(preset: str = "two-room-small") -> Answer:
    """Mean random-policy V of the rooms without the goal over that of the goal's room."""
    mdp, maze = _maze_mdp(preset)
    v = state_values(mdp, "random")
    labels = room_labels(maze)
    goal_room = labels[np.flatnonzero(mdp.terminal)[0]]
    inside = (labels == goal_room) & ~mdp.terminal
    other = (labels != goal_room) & (labels != DOORWAY)
    ratio = float(v[other].mean() / v[inside].mean())
    correct = 2 - _pick(ratio, (0.1, 0.5))
    text = (f"Mean V of the random policy: {v[inside].mean():.3g} in the goal's room, {v[other].mean():.3g} in the "
            f"other room — the other room keeps {100 * ratio:.1f} % of it. The reward diffuses through the graph "
            "and most of it is lost at the one doorway: a step at the wall, smooth inside each room.")
    caveat = None if ratio < 0.5 else ("Here the two rooms are close in value and the wall is not the sharp step "
                                       "the thesis describes, because the doorway lets most of the value through.")
    return Answer(correct, text, caveat)


def _room_split(phi: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """Per feature: the fraction of room cells whose sign matches their room (best of both signs)."""
    rooms = sorted(set(labels) - {DOORWAY})
    cells = labels != DOORWAY
    side = labels[cells] == rooms[0]
    scores = []
    for j in range(phi.shape[1]):
        f = phi[cells, j]
        if np.ptp(f) < 1e-9 * max(1.0, np.abs(f).max()):
            scores.append(0.0)  # a constant feature splits nothing
            continue
        agree = np.mean((f > 0) == side)
        scores.append(max(agree, 1 - agree))
    return np.array(scores)


@functools.lru_cache(maxsize=None)
def pvf_room_split(preset: str = "two-room-small", dim: int = 8, candidates: int = 4) -> Answer:
    """Which of the first ``candidates`` PVFs has one sign per room."""
    mdp, maze = _maze_mdp(preset)
    phi = compute_features(mdp, FeatureSpec.of("pvf", dim))
    scores = _room_split(phi[:, :candidates], room_labels(maze))
    best = int(np.argmax(scores))
    text = (f"Feature {best + 1}: {100 * scores[best]:.0f} % of the room cells have the sign of their room "
            "(doorway excluded); " + ", ".join(f"feature {j + 1} {100 * s:.0f} %" for j, s in enumerate(scores)
                                              if j != best) +
            ". It is the Fiedler vector, the smoothest non-constant function on the graph: it changes sign "
            "where the graph is thinnest, at the doorway.")
    caveat = None if best == 1 else (f"The thesis's Fig 4.4 has feature 2 split the rooms, but here it is feature "
                                     f"{best + 1}, because on this maze {'another eigenvector is' if best > 1 else 'no eigenvector is'} "
                                     "smoother than the one that changes sign at the doorway.")
    return Answer(best, text, caveat)


@functools.lru_cache(maxsize=None)
def pvf_mse_drop(preset: str = "four-room", low: int = 10, high: int = 40) -> Answer:
    """How many times smaller the PVF fit's MSE is at ``high`` than at ``low`` dimensions."""
    mdp = load_env(preset)
    v = state_values(mdp, "random")
    phi = compute_features(mdp, FeatureSpec.of("pvf", high))
    m_low, m_high = mse_by_dimension(phi, v, [low, high])
    factor = float(m_low / max(m_high, 1e-300))
    text = (f"MSE {m_low:.4g} at d = {low} and {m_high:.4g} at d = {high}: {factor:.1f} times smaller. "
            "PVFs are nested (the d smoothest eigenvectors), so every added feature can only lower the error.")
    caveat = None if factor > 1 else ("The error did not fall, because on this maze the features added after "
                                      f"d = {low} carry no part of V that the first {low} miss.")
    return Answer(_pick(factor, (2.0, 10.0)), text, caveat)


@functools.lru_cache(maxsize=None)
def graph_fit(preset: str = "four-room", dim: int = 20, walks: int = 20, steps: int = 100) -> Answer:
    """PVFs of the true graph against PVFs of a graph estimated from ``walks`` random walks."""
    mdp = load_env(preset)
    v = state_values(mdp, "random")
    true = least_squares_fit(compute_features(mdp, FeatureSpec.of("pvf", dim)), v).mse
    spec = FeatureSpec.of("pvf", dim, 0, graph="estimated", sample_walks=walks, sample_steps=steps)
    est = least_squares_fit(compute_features(mdp, spec), v).mse
    ratio = est / true
    correct = 2 if abs(np.log(ratio)) < np.log(1.1) else (0 if true < est else 1)
    text = (f"MSE at d = {dim}: {true:.4g} with the true graph, {est:.4g} with the graph of {walks} walks of "
            f"{steps} steps (seed 0).")
    caveat = None
    if est < true / 1.1:
        # the graph the features were built on: state_graph with the features' generator (compute_features)
        drawn = state_graph(mdp, spec.kwargs, np.random.default_rng(spec.seed)).toarray() > 0
        W = ground_truth_graph(mdp)
        exact = W.toarray() > 0
        missed, edges = int((exact & ~drawn).sum()) // 2, int(exact.sum()) // 2
        weights = np.unique(W.data.round(6))
        scale = (f"; its edges weigh 1 against the true graph's {weights[0]:g}, which only scales the Laplacian"
                 if weights.size == 1 else "")
        caveat = (f"The estimated graph fits better here, though it knows less, because its {walks} walks never "
                  f"crossed {missed} of the maze's {edges} edges, and cutting them changed the smoothest eigenvectors "
                  f"in a way that happens to suit this maze's value function (one seed{scale}).")
    return Answer(correct, text, caveat)


# --------------------------------------------------------------------- Chapter 5
@functools.lru_cache(maxsize=None)
def lower_mse(preset: str, first: str, second: str, dim: int) -> Answer:
    """Which of two representations (registry defaults, seed 0) fits the random-policy V better at ``dim``."""
    mdp = load_env(preset)
    v = state_values(mdp, "random")
    mse = {m: least_squares_fit(compute_features(mdp, FeatureSpec.of(m, dim)), v).mse for m in (first, second)}
    a, b = mse[first], mse[second]
    correct = 2 if abs(np.log(a / b)) < np.log(1.1) else (0 if a < b else 1)
    text = (f"MSE at d = {dim}: {REGISTRY[first].label} {a:.4g}, {REGISTRY[second].label} {b:.4g} "
            f"(seed 0, default hyperparameters).")
    return Answer(correct, text)


def node2vec_vs_pvf() -> Answer:
    found = lower_mse("four-room", "pvf", "node2vec", 20)
    caveat = None
    if found.correct != 1:
        where = "it is behind" if found.correct == 0 else "it is not clearly ahead"
        caveat = (f"Chapters 4-5 find node2vec ahead of PVFs at low d (Fig 4.11, §4.4), but on this small maze at "
                  f"d = 20 with one seed {where}, because the four-room's value function is smooth enough for 20 "
                  "Laplacian eigenvectors and node2vec's skip-gram training adds its own noise.")
    return Answer(found.correct, found.text, caveat)


def state2vec_vs_node2vec() -> Answer:
    return lower_mse("four-room", "state2vec", "node2vec", 20)


def sr_vs_pvf() -> Answer:
    return lower_mse("four-room", "sr", "pvf", 20)


@functools.lru_cache(maxsize=None)
def pca_rooms(preset: str = "four-room", method: str = "node2vec", dim: int = 20) -> Answer:
    """How well the 2-D PCA of a representation separates the rooms: the silhouette score, beside the
    silhouette in all ``dim`` dimensions and the share of variance the two components keep, which
    say whether the projection or the embedding itself mixes the rooms."""
    from sklearn.decomposition import PCA
    from sklearn.metrics import silhouette_score

    mdp, maze = _maze_mdp(preset)
    phi = compute_features(mdp, FeatureSpec.of(method, dim))
    pca = PCA(n_components=2).fit(phi)
    points = pca.transform(phi)
    labels = room_labels(maze)
    rooms = labels != DOORWAY
    score = float(silhouette_score(points[rooms], labels[rooms]))
    full = float(silhouette_score(phi[rooms], labels[rooms]))
    kept = float(pca.explained_variance_ratio_.sum())
    correct = 2 - _pick(score, (0.25, 0.5))
    text = (f"Silhouette score of the rooms in the 2-D PCA: {score:.2f} (1: tight, separate clusters; 0: "
            f"overlapping); in all {dim} dimensions {full:.2f}, and the two components keep {100 * kept:.0f} % of "
            "the embedding's variance. ")
    text += ("Walks rarely cross a doorway, so states of one room share contexts and embed together." if score >= 0.25
             else "The rooms overlap in this picture: states of different rooms sit among each other.")
    caveat = None
    if score < 0.25:
        why = (f"the rooms are further apart in all {dim} dimensions (silhouette {full:.2f}) and two components keep "
               f"only {100 * kept:.0f} % of the variance, so the projection mixes them" if full >= score + 0.05 else
               f"even in all {dim} dimensions their silhouette is {full:.2f}, so at these settings the embedding "
               "itself, not the projection, mixes the rooms")
        caveat = f"The thesis's Fig 5.2 shows the rooms as clusters, but not here, because {why}."
    return Answer(correct, text, caveat)


# --------------------------------------------------------------------- Chapter 6
CREDIT = dict(n_episodes=100, seed=0, lam=0.9, eta=0.0)


#: Episodes (1-based, inclusive) the first step's animation shows step by step; the first reward is among them.
CREDIT_WINDOW = (1, 10)


@functools.lru_cache(maxsize=None)
def _frames(n_episodes: int, seed: int, lam: float, eta: float, view: str = "episodes",
            window: tuple[int, int] | None = None):
    """The credit page's frames on the open world (``window``: 0-based episodes, steps view)."""
    return animation_frames(load_env("open-world"), n_episodes=n_episodes, seed=seed, lam=lam, eta=eta, view=view,
                            window=window)


def first_reward_updates(n_episodes: int, seed: int, lam: float, eta: float,
                         window: tuple[int, int] = CREDIT_WINDOW) -> dict:
    """At the first reward's frame of the page's steps view on ``window`` (1-based episodes): per
    learner, the cells whose value changed, and how many of them are off the rewarded episode's path.

    Every value is 0 until the first reward (V starts at 0 and every TD error before it is 0), so
    the frame before it (or zeros, when the reward is the window's first transition) is the
    "before"; the path is the rewarded episode's states up to its next state, from the same
    sampled episodes the learners saw.
    """
    frames = _frames(n_episodes, seed, lam, eta, view="steps", window=(window[0] - 1, window[1] - 1))
    if frames.n_rewards == 0 or not frames.marked.any() or \
            frames.episode[np.argmax(frames.marked)] != frames.reward_episodes[0]:
        raise ValueError(f"The first reward is not in episodes {window[0]}..{window[1]}.")
    f = int(np.argmax(frames.marked))
    before = frames.values[f - 1] if f > 0 else np.zeros_like(frames.values[f])
    changed = frames.values[f] != before
    streams = sample_episodes(load_env("open-world"), n_episodes, seed)
    episode = frames.episode[f]
    steps = np.flatnonzero(streams.active[0] & (streams.episode[0] == episode))
    steps = steps[steps <= frames.t[f]]
    path = set(np.r_[streams.s[0, steps], streams.s_next[0, steps]].tolist())
    return {"episode": int(episode) + 1, "path": len(path), **{
        label: (int(changed[k].sum()), int(sum(1 for s in np.flatnonzero(changed[k]) if s not in path)))
        for k, label in enumerate(frames.labels)}}


def et_first_reward() -> Answer:
    found = first_reward_updates(**CREDIT)
    et_label = f"ET({CREDIT['lam']:g})"
    td_label = f"TD({CREDIT['lam']:g})"
    n, off = found[et_label]
    correct = 2 if off > 0 else (1 if n > 1 else 0)
    text = (f"The first reward came in episode {found['episode']}. TD(0) changed {found['TD(0)'][0]} cell, "
            f"{td_label} {found[td_label][0]} (all on the episode's path of {found['path']} cells), and {et_label} "
            f"{n}, {off} of them never on this episode's path: its expected trace z(s) remembers the "
            "states that led to s in earlier episodes.")
    caveat = None
    if found["episode"] != 7:
        earlier = found["episode"] - 1
        caveat = (f"In the thesis the first reward came in the 7th episode, but with seed {CREDIT['seed']} here it "
                  f"came in episode {found['episode']} because the reward is a coin flip (p = 0.2), so ET had "
                  f"{earlier} earlier episode{'' if earlier == 1 else 's'} to learn z from.")
    return Answer(correct, text, caveat)


@functools.lru_cache(maxsize=None)
def final_errors(n_episodes: int, seed: int, lam: float, eta: float) -> dict:
    """RMSE of TD(0), TD(lambda), ET(lambda) after ``n_episodes``, and of ET's learned z against the exact one."""
    mdp = load_env("open-world")
    frames = _frames(n_episodes, seed, lam, eta)
    err = rmse(frames.final_values.astype(float), frames.true_values, mdp.terminal)
    live = np.flatnonzero(~mdp.terminal)
    z_exact = expected_traces(mdp, lam)[live]
    z_learned = np.array([frames.expected_trace(s) for s in live], dtype=float)      # row s = learned z(s)
    z_err = float(np.linalg.norm(z_learned - z_exact) / np.linalg.norm(z_exact))
    return {"labels": frames.labels, "rmse": [float(e) for e in err], "z_error": z_err}


def td_vs_et_final() -> Answer:
    """Which of TD(lambda), ET(lambda) ends lower on the tour's default; why, when ET does not."""
    found = final_errors(**CREDIT)
    _, td_l, et_l = found["labels"]
    td_e, et_e = found["rmse"][1], found["rmse"][2]
    correct = 2 if abs(np.log(td_e / et_e)) < np.log(1.05) else (0 if td_e < et_e else 1)
    n = CREDIT["n_episodes"]
    text = (f"RMSE after {n} episodes (seed {CREDIT['seed']}): TD(0) {found['rmse'][0]:.3g}, {td_l} {td_e:.3g}, "
            f"{et_l} {et_e:.3g}.")
    caveat = None
    if et_e >= td_e:
        later = final_errors(2 * n, CREDIT["seed"], CREDIT["lam"], CREDIT["eta"])
        td4, et4 = later["rmse"][1], later["rmse"][2]
        caveat = (f"This contradicts the thesis's story (Fig 6.2: ET(λ) converges faster than TD(λ)), because ET "
                  f"learns its expected trace z from the same episodes (β = 1/√k) and after {n} episodes z is still "
                  f"{100 * found['z_error']:.0f} % off the exact E[e | S = s], so the credit it spreads adds error to V")
        if et4 < td4:
            caveat += (f"; with {2 * n} episodes z is {100 * later['z_error']:.0f} % off and ET is ahead "
                       f"({et_l} {et4:.3g} against {td_l} {td4:.3g}).")
        else:
            caveat += (f"; even with {2 * n} episodes ET is not ahead here ({et_l} {et4:.3g}, {td_l} {td4:.3g}; "
                       f"z {100 * later['z_error']:.0f} % off).")
    return Answer(correct, text, caveat)


def trace_error() -> Answer:
    found = final_errors(**CREDIT)
    err = found["z_error"]
    text = (f"Over all states, the learned z after {CREDIT['n_episodes']} episodes is {100 * err:.0f} % off the "
            "exact one (relative Frobenius error ‖z − E[e|S]‖ / ‖E[e|S]‖): it is an average over the few "
            "episodes that visited each state, learned with β = 1/√k.")
    return Answer(_pick(err, (0.1, 0.3)), text)


MULTICHAIN = dict(m=8, n=4, lam=0.9, eta=0.0, n_episodes=256, n_seeds=5)


@functools.lru_cache(maxsize=None)
def multichain_final(m: int, n: int, lam: float, eta: float, n_episodes: int, n_seeds: int) -> Answer:
    """Final RMSE of TD(lambda) and ET(lambda) on the multi-chain (the page's defaults: alpha = n(s)^-0.8)."""
    hist = multichain_history(m=m, n=n, lam=lam, eta=eta, alpha=per_visit(0.8), n_episodes=n_episodes,
                              seeds=range(n_seeds))
    (td_l, et_l), rm, se = hist["labels"], hist["rmse"], hist["stderr"]
    td_e, et_e = float(rm[0][-1]), float(rm[1][-1])
    spread = float(np.hypot(se[0][-1], se[1][-1]))
    correct = 2 if abs(td_e - et_e) < 2 * spread else (0 if td_e < et_e else 1)
    text = (f"RMSE after {n_episodes} episodes, mean of {n_seeds} seeds: {td_l} {td_e:.3g} ± {se[0][-1]:.2g}, "
            f"{et_l} {et_e:.3g} ± {se[1][-1]:.2g} (standard errors). A −1 at the bottleneck is credited by ET to "
            "every chain that leads there, by TD(λ) only to the chain of this episode.")
    caveat = None
    if correct != 1:
        why = (f"the gap, {td_e - et_e:+.2g}, is within two standard errors ({2 * spread:.2g}) of {n_seeds} seeds, "
               "too few to separate a difference this small" if correct == 2 else
               f"{et_l} ends {et_e - td_e:.2g} higher, with the per-visit step size α = n(s)^-0.8 that decays "
               "as each state is visited, one of the two step sizes the thesis's text allows")
        caveat = f"This does not show Fig 6.4's result (ET(λ) consistently lower) at these settings, because {why}."
    return Answer(correct, text, caveat)


def multichain_answer() -> Answer:
    return multichain_final(**MULTICHAIN)


# --------------------------------------------------------------------- Control (§4.3)
CONTROL = dict(preset="two-room", method="pvf", dim=20, walks=100, length=100, seed=0)



def control_config(method: str, dim: int, walks: int, length: int):
    """The GRPIConfig of the tour's Control step: the registry's hyperparameters and walks that reset at
    the goal (the readings GRPI defaulted to before Alg. 1's text, :data:`rlcore.control.grpi.TODAYS_READINGS`),
    which the step sets on the page's widgets, so that its answer is the page's run."""
    from .control import GRPIConfig

    params = {p.name: p.default for p in REGISTRY[method].params if p.name not in SET_BY_GRPI}
    return GRPIConfig.of(method, dim, params, graph="estimated", num_walks=walks, walk_length=length,
                         on_goal="reset")


@functools.lru_cache(maxsize=None)
def grpi_steps(preset: str, method: str, dim: int, walks: int, length: int, seed: int) -> dict:
    """GRPI on ``preset`` as the Control page runs it: ``rng = default_rng(seed)``, ``grpi``,
    then the exact expected steps to the goal of the learned and the optimal policy."""
    from .control import accessible_states, expected_steps, grpi, optimal_actions

    mdp = load_env(preset)
    result = grpi(mdp, control_config(method, dim, walks, length), np.random.default_rng(seed))
    starts = accessible_states(mdp)
    learned = float(np.mean(expected_steps(mdp, result.policy)[starts]))
    optimal = float(np.mean(expected_steps(mdp, optimal_actions(mdp))[starts]))
    return {"learned": learned, "optimal": optimal}


def grpi_answer() -> Answer:
    found = grpi_steps(**CONTROL)
    extra = found["learned"] - found["optimal"]
    text = (f"Exact expected steps to the goal, averaged over the start cells: GRPI's policy {found['learned']:.1f}, "
            f"the optimal policy {found['optimal']:.1f} ({extra:+.1f}).")
    caveat = None
    if CONTROL["method"] == "pvf" and CONTROL["dim"] < 70 and extra < 5:
        caveat = ("The thesis's Fig 4.8 has PVFs needing d = 70 on the two-room to get close to optimal, but here "
                  f"d = {CONTROL['dim']} is already within 5 steps, because this is one run (seed "
                  f"{CONTROL['seed']}, {CONTROL['walks']} walks) where the figure averages many, and one lucky "
                  "sample can be enough.")
    return Answer(_pick(extra, (5.0, 20.0)), text, caveat)


# --------------------------------------------------------------------- the walkthroughs
MAZE, REPR, CREDIT_PAGE, STUDIES, CONTROL_PAGE = ("pages/maze.py", "pages/representations.py", "pages/credit.py",
                                                  "pages/studies.py", "pages/control.py")
_REPR_BASE = {"repr_compare": False, "repr_policy": "random"}


def method_state(prefix: str, method: str, dim: int, skip: tuple = (), seed: bool = True) -> dict:
    """Widget settings of ``method`` at ``dim`` with every hyperparameter at its default and seed 0, so
    a setting left over from an earlier step (or the user) cannot change what the answer computes."""
    state = {f"{prefix}_method": method, f"{prefix}_{method}_dim": dim}
    if seed:
        state[f"{prefix}_{method}_seed"] = 0
    state.update({f"{prefix}_{method}_{p.name}": p.default for p in REGISTRY[method].params if p.name not in skip})
    return state


def _repr(first: tuple, second: tuple | None = None, tab: str = "curve", **extra) -> dict:
    """The Representations page on ``first = (method, dim)`` (and ``second``, compared), its ``tab`` open;
    ``extra`` settings last, over the methods' defaults (e.g. the second PVF's estimated graph)."""
    state = {**_REPR_BASE, "repr_compare": second is not None, "repr_tab": REPR_TABS[tab],
             **method_state("repr_0", *first)}
    if second is not None:
        state.update(method_state("repr_1", *second))
    return {**state, **extra}
_CREDIT_STATE = {"cr_env": CREDIT_ENVS[0], "cr_n": CREDIT["n_episodes"], "cr_seed": CREDIT["seed"],
                 "cr_lam": CREDIT["lam"], "cr_eta": CREDIT["eta"], "cr_alpha_kind": CREDIT_SCHEDULES[0],
                 "cr_beta_same": True, "cr_view": CREDIT_VIEWS[0], "cr_window": CREDIT_WINDOW,
                 "cr_stride": "auto", "cr_tab": CREDIT_TABS["maps"]}
BANDS = ("less than 2×", "2× to 10×", "more than 10×")

CHAPTERS = {c.key: c for c in (
    Chapter("ch4", "Chapter 4: graphs, proto-value functions, the estimated graph", (
        Step("Values diffuse from the reward",
             "On the small two-room of Fig 4.2 (Fig 4.3 draws its true values) the random policy's value is "
             "the reward diffused through the graph of states: smooth inside a room, with a step at the wall. "
             "This geometry is what a good representation should capture (§4.1). Look at the left map, "
             "*Random policy V*, against *Optimal V\\**.",
             MAZE, {"env_preset": "two-room-small", "maze_value_scale": "log"}, ("maze_random", "maze_optimal"),
             "How much of the goal room's mean value V does the other room keep, under the random policy?",
             ("more than 50 %", "10 % to 50 %", "less than 10 %"), rooms_ratio),
        Step("The Laplacian's eigenvectors",
             "Proto-value functions are the smoothest eigenvectors of the graph Laplacian (§4.1.2, Fig 4.4). "
             "The *Basis functions* tab below: feature 1 is constant, the next ones split the maze "
             "into ever smaller smooth pieces.",
             REPR, _repr(("pvf", 8), env_preset="two-room-small", tab="gallery"),
             ("repr_chart_gallery_0",),
             "Which of the first four PVFs has one sign in one room and the other sign in the other?",
             ("feature 1", "feature 2", "feature 3", "feature 4"), pvf_room_split),
        Step("How many features does a value function need?",
             "The least-squares fit (eq. 4.10) of V with d PVFs, on the four-room. The metric gives its MSE, the "
             "error map where a few smooth features cannot follow V; the *MSE vs dimension* tab draws the whole "
             "curve. Move the dimension slider from 10 to 40.",
             REPR, _repr(("pvf", 10), env_preset="four-room"),
             ("repr_chart_fit_0_1", "repr_chart_fit_0_2", "repr_chart_curve"),
             "Going from d = 10 to d = 40 PVFs, how many times smaller does the MSE get?", BANDS, pvf_mse_drop),
        Step("The estimated graph",
             "An agent does not know the maze: GRPI (Alg. 1, §4.3) estimates the graph from the samples it "
             "collected, joining consecutive states. Left: PVFs of the true graph; right: PVFs of a graph "
             "estimated from 20 random walks of 100 steps (Hyperparameters: graph = estimated).",
             REPR, _repr(("pvf", 20), ("pvf", 20), env_preset="four-room", repr_1_pvf_graph="estimated",
                         repr_1_pvf_sample_walks=20, repr_1_pvf_sample_steps=100, tab="gallery"),
             ("repr_chart_true", "repr_chart_fit_0_0", "repr_chart_fit_1_0", "repr_chart_gallery_1"),
             "Which PVFs fit the random policy's V better at d = 20?",
             ("the true graph's", "the estimated graph's", "about the same (within 10 %)"), graph_fit),
    )),
    Chapter("ch5", "Chapter 5: node2vec, state2vec and the successor representation", (
        Step("node2vec against PVFs",
             "node2vec learns features from biased random walks (§4.1.3.1, p = 1, q = 4) with a skip-gram; "
             "Chapters 4-5 find it ahead of PVFs at low dimension. Left PVFs, right node2vec, both d = 20.",
             REPR, _repr(("pvf", 20), ("node2vec", 20), env_preset="four-room"),
             ("repr_chart_true", "repr_chart_fit_0_0", "repr_chart_fit_1_0"),
             "Which fits the random policy's V better at d = 20?",
             ("PVFs", "node2vec", "about the same (within 10 %)"), node2vec_vs_pvf),
        Step("What node2vec learned: rooms",
             "The *2-D PCA of the features* tab, coloured by room (Fig 5.2): each point is a state's "
             "node2vec embedding projected on its two main axes.",
             REPR, _repr(("pvf", 20), ("node2vec", 20), env_preset="four-room", tab="pca", repr_pca_colour="room"),
             ("repr_pca_pick_1",),
             "Do the four rooms form separate clusters in node2vec's 2-D PCA?",
             ("yes, clearly (silhouette above 0.5)", "partly (0.25 to 0.5)", "no (below 0.25)"),
             functools.partial(pca_rooms, "four-room", "node2vec", 20)),
        Step("state2vec: embeddings of what follows",
             "state2vec (§5.3, eq. 5.9-5.11) embeds states so that a state predicts its discounted successors "
             "along exploratory trajectories, not just its walk neighbours. Left state2vec, right node2vec, d = 20.",
             REPR, _repr(("state2vec", 20), ("node2vec", 20), env_preset="four-room"),
             ("repr_chart_fit_0_0", "repr_chart_fit_1_0"),
             "Which fits the random policy's V better at d = 20?",
             ("state2vec", "node2vec", "about the same (within 10 %)"), state2vec_vs_node2vec),
        Step("The successor representation",
             "The SR Ψ = (I − γP)⁻¹ (eq. 5.13) counts discounted future visits. Theorem 1 (§3.4.3) ties its "
             "eigenvectors to PVFs: here a move into a wall stays put, so the random policy's P is symmetric, "
             "I − P is the graph's Laplacian and Ψ's leading eigenvectors are its smoothest ones, the PVFs "
             "(except near the absorbing goal). Left SR features, right PVFs, d = 20: compare their galleries.",
             REPR, _repr(("sr", 20), ("pvf", 20), env_preset="four-room", tab="gallery"),
             ("repr_chart_fit_0_0", "repr_chart_fit_1_0", "repr_chart_gallery_0"),
             "Which fits the random policy's V better at d = 20?",
             ("the SR", "PVFs", "about the same (within 10 %)"), sr_vs_pvf),
    )),
    Chapter("ch6", "Chapter 6: TD(λ) against expected traces", (
        Step("The first reward",
             "On the open world (Fig 6.1) TD(0), TD(λ) and ET(λ) learn from the same episodes. The animation "
             "shows every step of the first episodes and opens on the first reward's frame (★); drag its slider "
             "a step back to see the values just before it.",
             CREDIT_PAGE, dict(_CREDIT_STATE), ("cr_anim",),
             "At the first reward, which cells does ET(λ) update?",
             ("only the cell the reward came from", "the cells of the rewarded episode's path",
              "also cells that were only on earlier episodes' paths"), et_first_reward),
        Step("Who ends closer to the true values?",
             "The same run after its 100 episodes: the line under the animation gives each learner's RMSE "
             "against the true values; *one frame per episode* shows the whole run.",
             CREDIT_PAGE, {**_CREDIT_STATE, "cr_view": CREDIT_VIEWS[1]}, ("cr_anim",),
             f"After {CREDIT['n_episodes']} episodes, which has the lower RMSE?",
             (f"TD({CREDIT['lam']:g})", f"ET({CREDIT['lam']:g})", "about the same (within 5 %)"), td_vs_et_final),
        Step("The expected trace itself",
             "ET(λ) credits the states in z(s), its learned estimate of E[e_t | S_t = s] (eq. 6.6). Below the "
             "animation: the learned z of a state (click a cell) beside the exact one.",
             CREDIT_PAGE, dict(_CREDIT_STATE), ("cr_trace", "cr_trace_exact"),
             "After 100 episodes, how far is the learned z from the exact expected trace (over all states)?",
             ("within 10 %", "10 % to 30 %", "more than 30 %"), trace_error),
        Step("The multi-chain",
             "The *Multi-chain* tab (Fig 6.3): m = 8 parallel chains meet in one bottleneck whose reward "
             "is +1 or −1. The curve compares the two learners' RMSE over episodes (5 seeds).",
             CREDIT_PAGE, {"cr_tab": CREDIT_TABS["chain"], "mc_m": MULTICHAIN["m"], "mc_n": MULTICHAIN["n"],
                           "mc_lam": MULTICHAIN["lam"],
                           "mc_eta": MULTICHAIN["eta"], "mc_alpha_kind": CREDIT_SCHEDULES[2],
                           "mc_alpha_d": 0.8, "mc_k": MULTICHAIN["n_episodes"], "mc_seeds": MULTICHAIN["n_seeds"]},
             ("mc_rmse",),
             f"After {MULTICHAIN['n_episodes']} episodes, which has the lower RMSE on the multi-chain?",
             ("TD(λ)", "ET(λ)", "too close to tell (within two standard errors)"), multichain_answer),
    )),
    Chapter("ctl", "Control: GRPI learns a policy from random walks", (
        Step("A policy from 100 random walks",
             "GRPI (Alg. 1, §4.3) collects 100 random walks of 100 steps on the two-room, estimates the graph, "
             "takes d = 20 PVFs of it and runs LSPI. The metrics compare the learned policy's expected steps "
             "to the goal with the optimal policy's; the maps show both policies.",
             CONTROL_PAGE, {"env_preset": CONTROL["preset"], **method_state("ctl", CONTROL["method"], CONTROL["dim"], SET_BY_GRPI, seed=False),
                            "ctl_walks": CONTROL["walks"],
                            "ctl_length": CONTROL["length"], "ctl_seed": CONTROL["seed"], "ctl_graph": "estimated",
                            "ctl_on_goal": "reset", "ctl_tab": CONTROL_TABS["learn"]},
             ("ctl_policy_map", "control_optimal_map", "control_steps_bars"),
             "How many more steps than the optimal policy does GRPI's policy take, on average?",
             ("fewer than 5", "5 to 20", "more than 20"), grpi_answer, press="ctl_learn"),
    )),
)}


def steps() -> list[tuple[Chapter, int, Step]]:
    """Every step of every chapter in order, with its chapter and its index there."""
    return [(c, k, s) for c in CHAPTERS.values() for k, s in enumerate(c.steps)]
