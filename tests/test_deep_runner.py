"""The deep runner and CLI: reproducibility, checkpoints, learning, messages without JAX."""

import json
import subprocess
import sys

import numpy as np
import pytest

from rlcore.cli import main
from rlcore.deep.config import DeepConfig, algo_config
from rlcore.errors import InputError

jax = pytest.importorskip("jax")
from rlcore.deep import runner  # noqa: E402


def test_same_key_same_curve_and_resume_from_checkpoint(tmp_path):
    cfg = algo_config("qet", "breakout")
    a = runner.train(cfg, [1e-3], [0, 1], 600, bin_frames=100, chunk_bins=3)
    b = runner.train(cfg, [1e-3], [0, 1], 600, bin_frames=100, chunk_bins=3)
    np.testing.assert_array_equal(a.returns, b.returns)
    assert a.episodes.sum() > 0 and a.returns.shape == (2, 1, 6)
    assert not np.array_equal(a.returns[0], a.returns[1])          # seeds differ
    # stop after 3 bins, resume from the checkpoint: the same curve, bit for bit
    path = tmp_path / "run.ckpt"
    runner.train(cfg, [1e-3], [0, 1], 300, bin_frames=100, chunk_bins=3, checkpoint=path)
    c = runner.train(cfg, [1e-3], [0, 1], 600, bin_frames=100, chunk_bins=3, checkpoint=path)
    np.testing.assert_array_equal(a.returns, c.returns)
    with pytest.raises(InputError, match="other settings"):
        runner.train(cfg, [3e-4], [0, 1], 600, bin_frames=100, checkpoint=path)


def test_bad_settings_are_input_errors():
    with pytest.raises(InputError):
        DeepConfig(game="pong")
    with pytest.raises(InputError):
        algo_config("sarsa")
    with pytest.raises(InputError):
        runner.train(algo_config("q"), [2.0], [0], 100, bin_frames=100)
    with pytest.raises(InputError):
        runner.train(algo_config("q"), [1e-3], [0], 150, bin_frames=100)


def test_cli_prints_curves(capsys):
    assert main(["deep", "--algo", "qet", "--frames", "300", "--seeds", "2", "--bin", "100", "--lr", "1e-3"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["algo"] == "QET(0.95)" and out["frames"] == [100, 200, 300]
    assert len(out["mean"]) == 1 and len(out["per_seed"]) == 2
    assert main(["deep", "--algo", "q", "--frames", "0"]) == 2
    assert "at least 1" in capsys.readouterr().err


def test_cli_without_jax_gives_the_install_command(tmp_path):
    """A fake ``jax`` that fails to import stands in for a machine without the deep stack."""
    (tmp_path / "jax").mkdir()
    (tmp_path / "jax" / "__init__.py").write_text("raise ImportError('no jax here')\n")
    code = ("import sys; sys.path.insert(0, %r); import rlcore, rlcore.studies; from rlcore.cli import main; "
            "sys.exit(main(['deep', '--algo', 'q']))" % str(tmp_path))
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=".")
    assert proc.returncode == 2, proc.stderr
    assert "pip install -r requirements-deep.txt" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.slow
def test_short_run_beats_a_random_policy_on_breakout():
    """40k frames of QET(lambda) and Q(lambda) at lr 1e-3, 2 seeds: the last 10k frames'
    return per episode beats a random policy's (about 0.5 on MinAtar Breakout)."""
    random_returns = np.concatenate([runner.random_policy_returns("breakout", s, 20_000) for s in range(2)])
    for algo in ("q", "qet"):
        curves = runner.train(algo_config(algo, "breakout"), [1e-3], [0, 1], 40_000, bin_frames=10_000)
        late = curves.mean_return()[:, 0, -1]
        assert np.all(late > random_returns.mean() + 3 * random_returns.std() / np.sqrt(random_returns.size)), \
            (algo, late, random_returns.mean())


def test_binned_curve_by_hand():
    c = runner.Curves(np.array([[[3.0, 0.0, 4.0, 2.0]]]), np.array([[[2.0, 0.0, 1.0, 1.0]]]), bin_frames=10)
    np.testing.assert_allclose(c.mean_return(1)[0, 0], [1.5, np.nan, 4.0, 2.0])
    np.testing.assert_allclose(c.mean_return(2)[0, 0], [1.5, 3.0])
    np.testing.assert_array_equal(c.frames(2), [20, 40])


def test_paired_verdict_by_hand():
    from rlcore.studies.ch6_deep import _paired
    v = _paired(np.array([1.0, 2.0, 3.0]), np.array([2.0, 4.0, 3.0]))
    assert v["diff"] == pytest.approx(1.0) and v["stderr"] == pytest.approx(np.std([1, 2, 0], ddof=1) / np.sqrt(3))


def test_study_run_resumes_from_its_checkpoints(tmp_path, monkeypatch):
    from rlcore.studies.ch6_deep import run_curves
    args = (["breakout"], [1e-3], [0, 1], 300, 100, 1)
    fresh = run_curves(*args)
    saved = run_curves(*args, checkpoints=tmp_path / "fig")
    assert sorted(p.name for p in (tmp_path / "fig").iterdir()) == ["breakout-q-lr0.001-seeds0-1.npz",
                                                                    "breakout-qet-lr0.001-seeds0-1.npz"]
    assert saved == fresh
    # a finished checkpoint is the whole run: nothing is trained again
    monkeypatch.setattr(runner, "run_chunk", lambda *a, **k: pytest.fail("trained again"))
    assert run_curves(*args, checkpoints=tmp_path / "fig") == fresh


def test_heldout_seeds_rerun_each_game_at_its_chosen_step_size():
    from rlcore.studies.ch6_deep import heldout_verdicts, run_curves, summary
    data = run_curves(["breakout"], [1e-3], [0, 1], 300, 100, 1)         # the shapes the tests above compiled
    held = heldout_verdicts(data, [2, 3])
    chosen = data["games"]["breakout"]["best_lr"]
    again = run_curves(["breakout"], [chosen], [2, 3], 300, 100, 1)["games"]["breakout"]["verdict"][0]
    assert held["seeds"] == [2, 3] and held["games"]["breakout"]["lr"] == chosen
    assert {k: held["games"]["breakout"][k] for k in ("auc", "final")} == {k: again[k] for k in ("auc", "final")}
    assert "Held out, seeds 2-3" in summary({**data, "heldout": held})


def test_a_game_with_no_episode_ended_in_the_final_window_is_one_clear_error():
    """Freeway's episodes last 2,500 frames: 300 frames end none, so no step size can be chosen."""
    from rlcore.studies.ch6_deep import run_curves
    with pytest.raises(InputError, match="No episode of freeway ended in the last window of 100 frames"):
        run_curves(["freeway"], [1e-3], [0], 300, 100, 1)


def _nested_bins(cfg, bin_frames, n_bins, lr, carry):
    """The loop of bins the runner had before: an inner loop of frames inside a loop of bins."""
    from functools import partial

    def one_bin(c, _):
        c, (ret, ended) = jax.lax.scan(partial(runner.step, cfg, lr), c, None, length=bin_frames)
        return c, (ret.sum(), ended.sum())
    return jax.lax.scan(one_bin, carry, None, length=n_bins)


@pytest.mark.parametrize("algo", ["q", "qet"])
def test_one_loop_of_frames_updates_the_weights_in_place_with_the_nested_loops_numbers(algo):
    import re
    from functools import partial

    import jax.numpy as jnp

    cfg = algo_config(algo, "breakout")
    carry = runner.init_runs(cfg, 2, jnp.arange(2))
    lrs = jnp.asarray([1e-4, 1e-3], jnp.float32)
    tuned = runner.run_chunk.lower(cfg, 5, 3, lrs, carry).compile()

    @partial(jax.jit, static_argnums=(0, 1, 2))
    def nested(cfg, bin_frames, n_bins, lrs, carry):
        per_lr = jax.vmap(partial(_nested_bins, cfg, bin_frames, n_bins), in_axes=(0, 0))
        return jax.vmap(per_lr, in_axes=(None, 0))(lrs, carry)

    got, want = jax.tree.leaves(tuned(lrs, carry)), jax.tree.leaves(nested(cfg, 5, 3, lrs, carry))
    assert len(got) == len(want)
    for a, b in zip(got, want):                     # bit for bit: the same arithmetic
        assert a.dtype == b.dtype
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
    # No copy of the dense layer's weights (or its trace or moments) inside the compiled loop: outside
    # it (XLA's entry computation) the carry is copied once per chunk.
    dense = "{},{}]".format(*carry.learner.params["torso"]["dense_w"].shape[-2:])
    computation, copies = None, []
    for line in tuned.as_text().splitlines():
        head = re.match(r"^(?:ENTRY )?%([\w.\-]+) .*\{$", line)
        computation = head.group(1) if head else computation
        if f"{dense}{{" in line and " copy(" in line and not line.lstrip().startswith("ROOT"):
            copies.append((computation, line.strip()[:80]))
    entry = re.search(r"^ENTRY %([\w.\-]+) ", tuned.as_text(), re.M).group(1)
    assert [c for c in copies if c[0] != entry] == [], copies
