"""``credit``: prediction with TD(lambda) or ET(lambda, eta) (thesis Ch. 6), RMSE against exact values.

Runs ``--seeds`` independent runs of ``--episodes`` episodes under the environment's
random policy and prints the RMSE over the non-terminal states (mean over seeds and
its standard error) and the mean final values.  Step sizes:
``alpha = --alpha * count^-(--step-exponent)``, ``count`` = the visit count
``n_t(S_t)`` (``--schedule visits``, the default, as in Fig 6.4), the episode number
(``episode``) or 1 (``constant``); beta follows alpha unless ``--beta`` sets its scale.
``--step-size per-step`` (default: one ``alpha_t = n_t(S_t)^-d`` for the whole update,
the Fig 6.6 caption) or ``per-weight`` (``alpha_i = n_t(i)^-d`` for each weight).
Values that blow up (non-finite or beyond 1e6) stop the command with an error
instead of printing NaN.

The work is estimated before it is done (:func:`credit_cost`: the sampler's buffer and
streams, :func:`rlcore.credit.trajectories.sample_streams_cost`, and the learners,
:func:`prediction_cost`) and refused over the CLI's budget with the estimate in the message.
"""

import numpy as np

from ..credit import et, multichain_features, run_prediction, sparse_from_dense, td
from ..credit.engine import THETA_BUDGET
from ..credit.learners import STEP_SIZES
from ..credit.schedules import KINDS, Schedule
from ..credit.trajectories import expected_episode_length, sample_streams_cost
from ..environments import load_env, multichain_mdp, multichain_mdp_cost, open_world_mdp
from ..errors import InputError
from ._shared import check_budget, states_json

NAME = "credit"
HELP = "TD(lambda) or ET(lambda, eta) prediction: RMSE over seeds against the exact values"


def add_arguments(p):
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--env", choices=("multichain", "open-world"), help="a Chapter 6 environment")
    where.add_argument("--maze", help="a maze preset or file (random policy)")
    p.add_argument("--m", type=int, default=4, help="multi-chain: number of chains (default 4)")
    p.add_argument("--n", type=int, default=4, help="multi-chain: chain length (default 4)")
    p.add_argument("--size", type=int, default=10, help="open world: side of the grid (default 10)")
    p.add_argument("--gamma", type=float, default=None, help="discount in (0, 1] (default: the environment's)")
    p.add_argument("--algo", choices=("td", "et"), required=True, help="TD(lambda) or ET(lambda, eta)")
    p.add_argument("--lam", type=float, default=0.9, help="trace parameter lambda in [0, 1] (default 0.9)")
    p.add_argument("--eta", type=float, default=None, help="ET only: mixture parameter eta in [0, 1] (default 0)")
    p.add_argument("--schedule", choices=KINDS, default="visits", help="step-size schedule (default visits)")
    p.add_argument("--step-exponent", type=float, default=0.5, help="exponent d of the schedule (default 0.5)")
    p.add_argument("--step-size", choices=STEP_SIZES, default="per-step",
                   help="reading of a visit-count step size: one alpha_t = n_t(S_t)^-d per step (default, "
                        "the Fig 6.6 caption) or alpha_i = n_t(i)^-d per weight")
    p.add_argument("--alpha", type=float, default=1.0, help="scale of the value step size (default 1)")
    p.add_argument("--beta", type=float, default=None, help="scale of the expected-trace step size (default: alpha's)")
    p.add_argument("--trace", choices=("accumulating", "replacing"), default="accumulating")
    p.add_argument("--target", choices=("instantaneous", "mixture"), default="instantaneous",
                   help="expected-trace target: the trace e_t (Alg. 2) or eq. 6.8's x_t + gamma lambda y_{t-1}")
    p.add_argument("--features", choices=("tabular", "linear"), default="tabular",
                   help="linear: the multi-chain features of §6.4.2")
    p.add_argument("--episodes", type=int, default=1024, help="episodes per run (default 1024)")
    p.add_argument("--seeds", type=int, default=10, help="number of runs (default 10)")
    p.add_argument("--seed", type=int, default=0, help="first seed (default 0)")
    p.add_argument("--max-steps", type=int, default=1000, help="episode length cap (default 1000)")


#: Seconds of one step of :func:`rlcore.credit.run_prediction`'s batched learner, ``a + b * B * d``
#: for ``B`` runs on ``d`` weights, measured on the quiet 2-core machine (load < 1, bench/bench_estimates.py) and doubled, so a busy machine's
#: slower runs stay near the estimate: TD(lambda) and ET(lambda, eta),
#: whose expected-trace row is ``d`` wide per run.
ENGINE_STEP_SECONDS = {"td": (75e-6, 2.5e-9), "et": (140e-6, 25e-9)}
#: Bytes per transition and seed in the engine: visit counts, episode numbers and the alpha and
#: beta tables (float64), and the visit-count sort's temporaries.
ENGINE_TRANSITION_BYTES = 56
#: Float64 rows of width ``S + d`` a batched learner keeps per run (weights, traces, counts, ...).
LEARNER_ROWS = 8


def prediction_cost(algo: str, n_states: int, dim: int, n_runs: int, n_steps: float) -> tuple[float, int]:
    """Estimated ``(seconds, bytes)`` of :func:`rlcore.credit.run_prediction` for ``n_runs`` runs
    (one configuration per seed) of ``n_steps`` transitions on ``dim`` weights, its streams
    excepted (:func:`rlcore.credit.trajectories.sample_streams_cost`).

    ET keeps a ``dim x dim`` float64 expected-trace matrix per run and runs in chunks of
    :data:`rlcore.credit.engine.THETA_BUDGET` bytes, each chunk one pass over the steps;
    TD runs as one batch.  Seconds: ``chunks * n_steps * (a + b * chunk * dim)``
    (:data:`ENGINE_STEP_SECONDS`)."""
    a, b = ENGINE_STEP_SECONDS[algo]
    per_run = float(dim) * dim * 8 if algo == "et" else 0.0
    chunk = n_runs if algo == "td" else max(1, min(n_runs, int(THETA_BUDGET // per_run)))
    n_chunks = -(-n_runs // chunk)
    seconds = n_chunks * n_steps * (a + b * chunk * dim)
    memory = (ENGINE_TRANSITION_BYTES * n_runs * n_steps + LEARNER_ROWS * 8.0 * n_runs * (n_states + dim)
              + chunk * per_run)
    return float(seconds), int(min(memory, 2.0**62))


def credit_cost(algo: str, n_states: int, dim: int, n_seeds: int, n_episodes: int, max_steps: int,
                mean_length: float | None = None) -> tuple[float, int]:
    """Estimated ``(seconds, bytes)`` of the command's run: sampling the episodes of every seed
    and learning from them, ``mean_length`` steps per episode (the worst case ``max_steps`` when
    not given).  Memory is the sum of the two phases' peaks, an upper bound of the run's."""
    length = float(max_steps if mean_length is None else min(mean_length, max_steps))
    s_seconds, s_bytes = sample_streams_cost(n_episodes, n_seeds, max_steps, length)
    l_seconds, l_bytes = prediction_cost(algo, n_states, dim, n_seeds, float(n_episodes) * length)
    return s_seconds + l_seconds, s_bytes + l_bytes


def _check_cost(args, n_states: int, dim: int, mean_length: float, build: tuple[float, int] = (0.0, 0)) -> None:
    seconds, memory = credit_cost(args.algo, n_states, dim, args.seeds, args.episodes, args.max_steps, mean_length)
    check_budget(f"{args.seeds} seed(s) of {args.episodes:,} episodes (at most {args.max_steps:,} steps each) "
                 f"on {n_states:,} states", seconds + build[0], memory + build[1],
                 "use fewer episodes or seeds, a smaller --max-steps or a smaller environment")


def _environment(args):
    if args.gamma is not None and not 0.0 < args.gamma <= 1.0:
        raise InputError(f"gamma must be in (0, 1], got {args.gamma}.")
    gamma = 1.0 if args.gamma is None else args.gamma
    if args.maze is not None:
        return load_env(args.maze, args.gamma)
    if args.env == "multichain":
        if args.m > 1024 or args.n > 1024:
            raise InputError("The multi-chain is limited to m, n <= 1024 here.")
        if args.m < 1 or args.n < 1:
            raise InputError("The multi-chain needs m >= 1 chains of length n >= 1.")
        n_states, seconds, memory = multichain_mdp_cost(args.m, args.n)
        dim = n_states
        if args.features == "linear":       # §6.4.2's features, built dense (S x d float64) first
            dim = args.m + args.n + 3
            memory += n_states * dim * 8
        # Before the chain is built: every episode is n + 2 steps long (start, chain, bottleneck, end).
        _check_cost(args, n_states, dim, args.n + 2.0, (seconds, memory))
        return multichain_mdp(args.m, args.n, gamma)
    if not 2 <= args.size <= 100:
        raise InputError(f"The open world's size must be between 2 and 100, got {args.size}.")
    return open_world_mdp(args.size, gamma=gamma)


def run(args):
    for name, low in (("episodes", 1), ("seeds", 1), ("max_steps", 1)):
        if getattr(args, name) < low:
            raise InputError(f"--{name.replace('_', '-')} must be at least {low}, got {getattr(args, name)}.")
    if args.seed < 0:
        raise InputError("The seed must be non-negative.")
    if args.episodes * args.seeds > 1_000_000:
        raise InputError("episodes x seeds is limited to 1,000,000.")
    if args.algo == "td" and args.eta is not None:
        raise InputError("--eta applies to --algo et only (TD(lambda) is ET(lambda, 1)).")
    mdp = _environment(args)
    alpha = Schedule(args.schedule, args.alpha, args.step_exponent)
    beta = None if args.beta is None else Schedule(args.schedule, args.beta, args.step_exponent)
    kwargs = dict(trace=args.trace, step_size=args.step_size)
    if args.algo == "td":
        config = td(args.lam, alpha, **kwargs)
    else:
        config = et(args.lam, alpha, 0.0 if args.eta is None else args.eta, beta=beta, target=args.target, **kwargs)
    if args.features == "linear" and args.env != "multichain":
        raise InputError("--features linear is defined for --env multichain (§6.4.2).")
    features = sparse_from_dense(multichain_features(args.m, args.n)) if args.features == "linear" else None
    dim = mdp.n_states if features is None else features.dim
    if args.algo == "et" and dim * dim * 8 > THETA_BUDGET:
        raise InputError(f"ET keeps a {dim} x {dim} expected-trace matrix per run, over "
                         f"{THETA_BUDGET // 2**20} MB: use a smaller environment or linear features.")
    # The multi-chain's episodes are n + 2 steps (exactly); elsewhere the mean of a capped episode.
    mean_length = args.n + 2.0 if args.env == "multichain" else expected_episode_length(mdp, None, args.max_steps)
    _check_cost(args, mdp.n_states, dim, mean_length)
    seeds = list(range(args.seed, args.seed + args.seeds))
    res = run_prediction(mdp, [config], seeds, args.episodes, features=features, max_steps=args.max_steps)
    if res.diverged.any():
        bad = [s for s, d in zip(seeds, res.diverged) if d]
        raise InputError(
            f"The values diverged (non-finite or beyond 1e6 in magnitude) for seed(s) {bad[:5]}: "
            "use a smaller --alpha or a decaying --schedule.")
    n = len(seeds)
    return {
        "algo": config.label, "rmse": float(res.rmse.mean()),
        "stderr": float(res.rmse.std(ddof=1) / np.sqrt(n)) if n > 1 else 0.0,
        "rmse_per_seed": res.rmse, "values": res.values.mean(axis=0),
        "true_values": res.true_values, "states": states_json(mdp),
    }
