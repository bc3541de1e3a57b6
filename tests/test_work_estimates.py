"""Work estimates before work (issue 11 item 6): each estimate against a measured run at small
size, and the refusal, with the estimate in the message, at large size.

Memory is measured with tracemalloc (numpy reports every array it allocates, so the peak is the
allocation the estimate predicts, whether or not the pages are touched); an estimate must be an
upper bound within a factor :data:`MEMORY_FACTOR` of the peak.  Time on this shared 2-core machine
varies several-fold with the neighbours' load, so a time estimate is checked within a factor
:data:`TIME_FACTOR` either way; bench/bench_estimates.py prints the measured ratios.
"""

from __future__ import annotations

import contextlib
import io
import re
import time
import tracemalloc

import numpy as np
import pytest

from rlcore.cli import main
from rlcore.commands._shared import BUDGET_BYTES
from rlcore.commands.credit import credit_cost
from rlcore.commands.walks import walks_cost
from rlcore.credit import et, run_prediction, td
from rlcore.credit.engine import seed_generators
from rlcore.credit.schedules import Schedule
from rlcore.credit.trajectories import expected_episode_length, sample_streams, sample_streams_cost
from rlcore.environments import load_env, multichain_mdp, multichain_mdp_cost
from rlcore.errors import InputError
from rlcore.representations import FeatureSpec, compute_features
from rlcore.representations.state2vec import corpus_from_walks, state2vec_cost, train_state2vec

from machine_speed import speed  # noqa: E402

MEMORY_FACTOR = 2.0
TIME_FACTOR = 10.0


def peak_bytes(fn, *args, **kwargs):
    """``(result, tracemalloc peak in bytes, seconds)`` of ``fn(*args, **kwargs)``."""
    tracemalloc.start()
    start = time.perf_counter()
    try:
        result = fn(*args, **kwargs)
        seconds = time.perf_counter() - start
        return result, tracemalloc.get_traced_memory()[1], seconds
    finally:
        tracemalloc.stop()


def seconds_of(fn, *args, **kwargs) -> float:
    start = time.perf_counter()
    fn(*args, **kwargs)
    return time.perf_counter() - start


def assert_memory_estimate(estimate: float, measured: float) -> None:
    assert measured <= estimate <= MEMORY_FACTOR * measured, (estimate, measured)


def assert_time_estimate(estimate: float, measured: float) -> None:
    """Wall seconds against the estimate at this machine's speed (tests/machine_speed.py)."""
    scaled = estimate * speed("wall")
    assert measured / TIME_FACTOR <= scaled <= TIME_FACTOR * measured, (estimate, scaled, measured)


def cli(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


# --- episode lengths and the sampler ------------------------------------------------------

def test_expected_episode_length_is_exact_on_the_multichain_and_capped():
    mdp = multichain_mdp(3, 5)
    assert expected_episode_length(mdp, None, 1000) == pytest.approx(5 + 2)
    assert expected_episode_length(mdp, None, 4) == pytest.approx(4.0)
    streams = sample_streams(mdp, 10, seed_generators([0]), None, 1000)
    assert streams.n_steps == 10 * 7                  # every episode is n + 2 transitions


def test_expected_episode_length_agrees_with_sampled_episodes():
    mdp = load_env("two-room-small")
    mean = expected_episode_length(mdp, None, 300)      # E[min(T, 300)]: capped episodes too
    streams = sample_streams(mdp, 2000, seed_generators([1]), None, 300)
    lengths = np.bincount(streams.episode[0][streams.active[0]])
    stderr = lengths.std(ddof=1) / np.sqrt(lengths.size)
    assert abs(lengths.mean() - mean) < 4 * stderr, (lengths.mean(), mean, stderr)


def test_expected_episode_length_without_a_reachable_terminal_is_the_cap():
    assert expected_episode_length(load_env("torus"), None, 321) == pytest.approx(321.0)
    assert expected_episode_length(load_env("torus"), None, 10**9, exact_steps=50) == pytest.approx(1e9)


@pytest.mark.parametrize("env, episodes, seeds, max_steps", [
    ("multichain", 400, 3, 200), ("two-room-small", 100, 2, 300), ("open-world", 100, 2, 500)])
def test_sampler_memory_estimate_against_tracemalloc(env, episodes, seeds, max_steps):
    mdp = load_env(env)
    _, peak, seconds = peak_bytes(sample_streams, mdp, episodes, seed_generators(range(seeds)), None, max_steps)
    est_seconds, est_bytes = sample_streams_cost(episodes, seeds, max_steps,
                                                 expected_episode_length(mdp, None, max_steps))
    assert_memory_estimate(est_bytes, peak)
    assert_time_estimate(est_seconds,
                         seconds_of(sample_streams, mdp, episodes, seed_generators(range(seeds)), None, max_steps))


# --- the credit command's run ---------------------------------------------------------------

@pytest.mark.parametrize("env, algo, episodes, seeds", [
    ("multichain", "td", 300, 4), ("multichain", "et", 300, 4), ("two-room-small", "et", 20, 2),
    ("open-world", "td", 20, 3)])
def test_credit_run_estimate_against_a_measured_run(env, algo, episodes, seeds):
    mdp = load_env(env)
    alpha = Schedule("visits", 1.0, 0.5)
    config = td(0.9, alpha) if algo == "td" else et(0.9, alpha, 0.0)
    run = lambda: run_prediction(mdp, [config], list(range(seeds)), episodes, max_steps=1000)
    _, peak, _ = peak_bytes(run)
    seconds = seconds_of(run)
    est_seconds, est_bytes = credit_cost(algo, mdp.n_states, mdp.n_states, seeds, episodes, 1000,
                                         expected_episode_length(mdp, None, 1000))
    assert_memory_estimate(est_bytes, peak)
    assert_time_estimate(est_seconds, seconds)


@pytest.mark.parametrize("flags, at_least_gb", [
    (["--episodes", "1000000", "--seeds", "1"], 37.3),          # the 37.3 GiB: 41 B x 1000 x 10^6
    (["--episodes", "1024", "--seeds", "1", "--max-steps", "1000000000"], 37.3 * 1024),
    (["--m", "1024", "--n", "1024"], 1.0),                      # 10 seeds x 2^20 states of learners
    (["--m", "1024", "--n", "1024", "--features", "linear"], 8.0),   # the 8 GiB: dense S x d features
])
def test_credit_over_budget_is_refused_before_allocating(flags, at_least_gb):
    (code, out, err), peak, _ = peak_bytes(cli, ["credit", "--env", "multichain", "--algo", "td", *flags])
    assert code == 2 and out == ""
    assert "over the CLI's budget" in err, err
    estimate = float(re.search(r"about [\d,]+ (?:s|hours) and ([\d,.]+) GB", err).group(1).replace(",", ""))
    assert estimate >= at_least_gb, err
    assert peak < 64 * 2**20                  # refused from the inputs: nothing of that size was allocated


def test_credit_within_budget_still_runs():
    code, out, err = cli(["credit", "--env", "multichain", "--algo", "et", "--episodes", "50", "--seeds", "2"])
    assert code == 0, err


def test_the_old_product_check_let_these_through():
    """The refused runs above pass episodes x seeds <= 10^6; the estimate, not the product, refuses them."""
    seconds, memory = credit_cost("td", 19, 19, 1, 1_000_000, 1000, 6.0)
    assert memory > 30 * BUDGET_BYTES


# --- the multi-chain ------------------------------------------------------------------------

def test_multichain_size_estimate_against_tracemalloc():
    mdp, peak, _ = peak_bytes(multichain_mdp, 40, 30)
    n_states, _, est_bytes = multichain_mdp_cost(40, 30)
    assert n_states == mdp.n_states == 40 * 30 + 3
    assert_memory_estimate(est_bytes, peak)


# --- state2vec ------------------------------------------------------------------------------

@pytest.mark.parametrize("walks, length, dim, samples, epochs, negative", [
    (100, 50, 16, 5, 2, 5), (40, 100, 40, 10, 1, 10), (200, 20, 8, 2, 3, 2)])
def test_state2vec_estimate_against_a_measured_training(walks, length, dim, samples, epochs, negative):
    mdp = load_env("four-room")
    corpus = corpus_from_walks(mdp, walks, length, np.random.default_rng(0))
    train = lambda: train_state2vec(corpus, dim, np.random.default_rng(1), samples=samples, epochs=epochs,
                                    negative=negative)
    _, peak, _ = peak_bytes(train)
    seconds = seconds_of(train)
    est_seconds, est_bytes = state2vec_cost(corpus.tokens.size, corpus.vocabulary, dim, negative, samples, epochs)
    assert_memory_estimate(est_bytes, peak)
    assert_time_estimate(est_seconds, seconds)


def test_state2vec_over_budget_is_refused_before_any_walk():
    spec = FeatureSpec.of("state2vec", 8, 0, num_walks=3000, walk_length=1000, epochs=100, samples=50)
    start = time.perf_counter()
    with pytest.raises(InputError, match=r"state2vec on 3,000,000 trajectory steps .* would take about"):
        compute_features(load_env("two-room-small"), spec)
    assert time.perf_counter() - start < 5.0          # refused from the settings; no walk was drawn


def test_state2vec_budget_admits_the_thesis_settings_at_the_largest_dimension():
    """§5.4: 300 walks of 100 steps, 5 samples, 5 epochs, 5 negatives; d = 200 (the app's largest)."""
    seconds, memory = state2vec_cost(300 * 100, 4514 * 4, 200)
    from rlcore.representations.state2vec import BUDGET_BYTES as S2V_BYTES, TRAINING_BUDGET_SECONDS as S2V_SECONDS
    assert seconds <= S2V_SECONDS and memory <= S2V_BYTES


def test_state2vec_refusal_reaches_the_cli_as_one_line():
    code, out, err = cli(["features", "--maze", "two-room-small", "--method", "state2vec", "--dim", "4",
                          "--num-walks", "3000", "--walk-length", "1000", "--epochs", "50"])
    assert code == 2 and out == "" and "would take about" in err and len(err.strip().splitlines()) == 1


# --- walks ----------------------------------------------------------------------------------

def test_walks_estimate_against_the_command():
    argv = ["walks", "--maze", "four-room", "--num-walks", "20", "--walk-length", "100"]
    (code, out, _), peak, _ = peak_bytes(cli, argv)
    seconds = seconds_of(cli, argv)
    assert code == 0
    n_states = load_env("four-room").n_states
    est_seconds, est_bytes = walks_cost(n_states, 20, 100)
    assert_memory_estimate(est_bytes, peak)
    assert_time_estimate(est_seconds, seconds)


def test_walks_over_budget_is_refused():
    code, out, err = cli(["walks", "--maze", "three-room", "--num-walks", "100", "--walk-length", "1000"])
    assert code == 2 and out == "" and "over the CLI's budget" in err, err


# --- node2vec, per skip-gram engine -----------------------------------------------------------

@pytest.mark.parametrize("engine, maze, dim, settings", [
    ("counts", "four-room", 20, {}), ("counts", "two-room", 32, {"window": 10}),
    ("counts", "four-room", 10, {"num_walks": 30, "walk_length": 30, "steps": 100}),
    ("gensim", "four-room", 20, {}), ("gensim", "two-room-small", 8, {"epochs": 20})])
def test_node2vec_estimate_follows_its_engine(engine, maze, dim, settings):
    """CPU seconds of one build (one BLAS thread, after a warm-up), against budgets.feature_seconds."""
    from threadpoolctl import threadpool_limits

    from rlcore.budgets import feature_seconds

    mdp = load_env(maze)
    spec = FeatureSpec.of("node2vec", dim, 0, engine=engine, **settings)
    with threadpool_limits(limits=1, user_api="blas"):
        compute_features(load_env("two-room-small"), FeatureSpec.of("node2vec", 4, engine=engine))
        start = time.process_time()
        compute_features(mdp, spec)
        seconds = time.process_time() - start
    assert_time_estimate(feature_seconds("node2vec", mdp.n_states, dim, spec.kwargs), seconds)


def test_node2vec_estimate_tells_the_engines_apart():
    """Three-room at bench_walks.py's end-to-end settings (1 epoch): measured 12.7 CPU s with the
    count engine and 22.6 s with gensim (bench/bench_estimates.py --large, REPRODUCTION.md); each
    engine's estimate follows its own work: gensim's epochs, the count engine's steps."""
    from rlcore.budgets import feature_seconds

    settings = dict(num_walks=10, walk_length=80, window=10, epochs=1)
    est = lambda **kw: feature_seconds("node2vec", 4514, 64, dict(settings, **kw))  # noqa: E731
    assert 12.7 <= est(engine="counts") < est(engine="gensim") <= 3 * 22.6
    assert est(engine="counts", epochs=10) == est(engine="counts")
    assert est(engine="gensim", epochs=10) > 9 * est(engine="gensim")
    assert est(engine="counts", steps=400) > 1.9 * est(engine="counts")
    assert est(engine="gensim", steps=400) == est(engine="gensim")
