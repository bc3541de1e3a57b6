"""Control with learned representations: GRPI (thesis Alg. 1 in §4.3, §4.3.1, §5.4).

One concept per module: :mod:`.collection` (the sample set ``D``), :mod:`.features`
(state-action features), :mod:`.lstd` (LSTD, LSTDQ, LSPI), :mod:`.qlearning` (the
model-free baseline), :mod:`.evaluation` (steps to goal, cumulative reward) and
:mod:`.grpi` (the whole pipeline and its config), :mod:`.multitask` (tasks sharing one
representation, §5.4).
"""

from .collection import collect, intended_moves, node2vec_samples, states_seen
from .evaluation import (
    HORIZON, StepsReport, accessible_states, average_return, expected_return, expected_steps,
    optimal_actions, rollout_returns, rollout_steps, steps_to_goal,
)
from .features import block_features, state_action_features
from .grpi import GRPIConfig, GRPIResult, grpi
from .multitask import (
    FOUR_ROOM_TASKS, MultiTaskResult, Task, TaskOutcome, exploration_mdp, four_room, optimal_return, run_tasks,
    section54_config, shared_features, task_maze, task_mdp, task_mdps,
)
from .lstd import (
    LSPIResult, SampleTable, as_policy_matrix, greedy_actions, initial_policy_of, lspi, lstd, lstdq, q_values,
)
from .qlearning import linear_q_learning, tabular_q_learning

__all__ = [
    "FOUR_ROOM_TASKS", "HORIZON", "GRPIConfig", "GRPIResult", "LSPIResult", "SampleTable", "StepsReport", "accessible_states",
    "as_policy_matrix", "average_return", "block_features", "collect", "expected_return", "expected_steps",
    "greedy_actions", "grpi", "initial_policy_of", "intended_moves", "linear_q_learning", "lspi", "lstd", "lstdq", "MultiTaskResult", "Task", "TaskOutcome",
    "exploration_mdp", "four_room", "optimal_return", "run_tasks", "section54_config", "shared_features", "task_maze",
    "task_mdp", "task_mdps",
    "node2vec_samples", "optimal_actions", "q_values", "rollout_returns", "rollout_steps",
    "state_action_features", "states_seen", "steps_to_goal", "tabular_q_learning",
]
