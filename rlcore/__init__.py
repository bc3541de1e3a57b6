"""rlcore: the computations behind the app, headless and tested.

Everything public is re-exported here; see each module's docstring for the equations
and thesis references.  Names load on first use (module ``__getattr__``, PEP 562, in
the style of scientific-python's SPEC 1): ``import rlcore`` imports no submodule, so
``python -m rlcore --help`` and a page that needs one function pay only for what they
use.  :data:`_EXPORTS` declares which submodule defines each public name;
``tests/test_lazy_imports.py`` checks it against the modules.
"""

from __future__ import annotations

import importlib

#: submodule (relative to rlcore) -> the public names it defines and rlcore re-exports.
_EXPORTS: dict[str, tuple[str, ...]] = {
    "approximation": ("Fit", "least_squares_fit", "mse_by_dimension",),
    "bellman": ("BellmanArrays", "dense_arrays", "expectation_sweep", "optimality_sweep", "sweeps",),
    "credit": (
        "ControlConfig", "ControlResult", "EpisodeStreams", "Frames", "PredictionResult", "QLearner",
        "Schedule", "SparseFeatures", "TraceConfig", "TraceLearner", "animation_frames",
        "animation_views", "constant", "et", "expected_traces", "expected_visits",
        "multichain_features", "multichain_history", "per_episode", "per_visit", "run_control",
        "run_prediction", "sample_streams", "sparse_from_dense", "tabular_features", "td",
        "td_fixed_point",
    ),
    "control": (
        "GRPIConfig", "GRPIResult", "LSPIResult", "SampleTable", "StepsReport", "accessible_states",
        "as_policy_matrix", "average_return", "block_features", "collect", "expected_return",
        "expected_steps", "greedy_actions", "grpi", "intended_moves", "linear_q_learning", "lspi",
        "lstd", "lstdq", "node2vec_samples", "optimal_actions", "q_values", "rollout_returns",
        "rollout_steps", "state_action_features", "states_seen", "steps_to_goal",
        "tabular_q_learning",
    ),
    "control.grpi": ("TEXT_READINGS", "TODAYS_READINGS", "grpi_method",),
    "control.reach": ("goal_entries", "smallest_reaching",),
    "credit.error_curves": ("ErrorCurves", "paired_error_curves",),
    "credit.movie": ("animation_movie",),
    "control.lstd": ("initial_policy_of",),
    "control.multitask": (
        "FOUR_ROOM_TASKS", "MultiTaskResult", "Task", "TaskOutcome", "exploration_mdp", "four_room",
        "optimal_return", "run_tasks", "section54_config", "shared_features", "task_maze",
        "task_mdp", "task_mdps",
    ),
    "environments": (
        "MAZE_PRESETS", "PRESETS", "graph_mdp", "load_env", "load_maze", "low_stretch_tree",
        "multichain_mdp", "open_grid_maze", "open_world_mdp", "three_room_maze", "torus_mdp",
        "tree_mdp",
    ),
    "errors": ("InputError",),
    "files": ("atomic_file", "cache_dir", "write_atomic",),
    "graphs": ("estimated_graph", "ground_truth_graph", "laplacian", "smoothness",),
    "maze": (
        "DOORWAY", "MAX_CELLS", "MAX_TEXT_CHARS", "GridDynamics", "Maze", "cell_kinds", "doorway_cells",
        "maze_rows", "maze_to_mdp", "parse_maze", "room_labels",
    ),
    "maze_edit": (
        "changed_cells", "grid_rows", "pack_maze", "paint", "resize", "unpack_maze", "value_change",
    ),
    "mdp": ("FiniteMDP", "from_dense",),
    "representations": ("REGISTRY", "FeatureSpec", "Method", "Param", "compute_features", "get_method",),
    "representations.state2vec": (
        "state2vec_cost", "corpus_from_transitions", "corpus_from_walks", "expected_loss",
        "state_action_embeddings", "train_state2vec",
    ),
    "representations.graphwave": ("characteristic_function", "graphwave_embedding",),
    "representations.krylov": ("bellman_error_basis", "krylov_basis",),
    "representations.pvf": (
        "CutTie", "PVFBasis", "cut_tie", "fix_signs", "pvf_basis", "pvf_basis_of", "smallest_eigenpairs",
    ),
    "representations.node2vec": ("sample_walks",),
    "representations.successor": ("successor_matrix",),
    "representations.vgae": ("loss_and_gradients", "train_vgae",),
    "skipgram": ("cooccurrence_counts", "sgns_from_counts", "skipgram_embedding",),
    "sweep": ("grid", "run_sweep",),
    "text": ("html_literal", "markdown_literal",),
    "views": ("VIEWS", "Setting", "View",),
    "walks": ("WalkGraph", "check_walk_params", "node2vec_walks",),
    "sampling": ("TransitionTable", "Transitions", "episodes", "random_walks", "sample_actions",),
    "solvers": (
        "greedy_policy", "iterative_policy_evaluation", "optimal_values", "policy_evaluation",
        "policy_iteration", "q_from_v", "random_policy_values", "state_values",
        "successor_representation", "value_iteration",
    ),
}

_MODULE_OF = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted(_MODULE_OF)


def __getattr__(name: str):
    """A public name from its submodule, or a submodule itself (``rlcore.control``), on first use."""
    module = _MODULE_OF.get(name)
    if module is not None:
        value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    else:
        try:
            value = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as err:
            if err.name != f"{__name__}.{name}":
                raise
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
