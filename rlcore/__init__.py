"""rlcore: the computations behind the app, headless and tested.

Everything public is re-exported here; see each module's docstring for the equations
and thesis references.
"""

from .approximation import Fit, least_squares_fit, mse_by_dimension
from .credit import (
    ControlConfig, ControlResult, EpisodeStreams, Frames, PredictionResult, QLearner, Schedule,
    SparseFeatures, TraceConfig, TraceLearner, animation_frames, animation_views, constant, et,
    expected_traces, expected_visits, multichain_features, multichain_history, per_episode, per_visit, run_control,
    run_prediction, sample_streams, sparse_from_dense, tabular_features, td, td_fixed_point,
)
from .control import (
    GRPIConfig, GRPIResult, LSPIResult, SampleTable, StepsReport, accessible_states, as_policy_matrix,
    average_return, block_features, collect, expected_return, expected_steps, greedy_actions, grpi,
    intended_moves, linear_q_learning, lspi, lstd, lstdq, node2vec_samples, optimal_actions, q_values,
    rollout_returns, rollout_steps, state_action_features, states_seen, steps_to_goal, tabular_q_learning,
)
from .control.grpi import TEXT_READINGS, TODAYS_READINGS, grpi_method
from .control.lstd import initial_policy_of
from .control.multitask import (
    FOUR_ROOM_TASKS, MultiTaskResult, Task, TaskOutcome, exploration_mdp, four_room, optimal_return, run_tasks,
    section54_config, shared_features, task_maze, task_mdp, task_mdps,
)
from .environments import (
    MAZE_PRESETS, PRESETS, graph_mdp, load_env, load_maze, low_stretch_tree, multichain_mdp,
    open_grid_maze, open_world_mdp, three_room_maze, torus_mdp, tree_mdp,
)
from .errors import InputError
from .files import atomic_file, cache_dir, write_atomic
from .graphs import estimated_graph, ground_truth_graph, laplacian, smoothness
from .maze import (DOORWAY, MAX_CELLS, MAX_TEXT_CHARS, GridDynamics, Maze, cell_kinds, doorway_cells, maze_rows,
                   maze_to_mdp, parse_maze, room_labels)
from .maze_edit import changed_cells, grid_rows, pack_maze, paint, resize, unpack_maze, value_change
from .mdp import FiniteMDP, from_dense
from .representations import REGISTRY, FeatureSpec, Method, Param, compute_features, get_method
from .representations.state2vec import state2vec_cost
from .representations.graphwave import characteristic_function, graphwave_embedding
from .representations.krylov import bellman_error_basis, krylov_basis
from .representations.pvf import CutTie, PVFBasis, cut_tie, fix_signs, pvf_basis, pvf_basis_of, smallest_eigenpairs
from .representations.node2vec import sample_walks
from .representations.state2vec import corpus_from_transitions, corpus_from_walks, expected_loss, state_action_embeddings, train_state2vec
from .representations.successor import successor_matrix
from .representations.vgae import loss_and_gradients, train_vgae
from .skipgram import cooccurrence_counts, sgns_from_counts, skipgram_embedding
from .sweep import grid, run_sweep
from .text import html_literal, markdown_literal
from .views import VIEWS, Setting, View
from .walks import WalkGraph, check_walk_params, node2vec_walks
from .sampling import TransitionTable, Transitions, episodes, random_walks, sample_actions
from .solvers import (
    greedy_policy, iterative_policy_evaluation, optimal_values, policy_evaluation, policy_iteration,
    q_from_v, random_policy_values, state_values, successor_representation, value_iteration,
)

__all__ = [name for name in dir() if not name.startswith("_")]
