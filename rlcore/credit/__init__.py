"""Credit assignment with eligibility and expected traces (thesis Ch. 6).

* :mod:`.schedules` - step sizes: constant, 1/sqrt(k) per episode, n_t(s)^-d per visit;
* :mod:`.features` - tabular and sparse linear features, the multi-chain features of §6.4.2;
* :mod:`.learners` - TD(lambda) and ET(lambda, eta) (Alg. 2, eq. 6.2-6.3, 6.8), batched;
* :mod:`.reference` - the same updates as pure functions of one transition (``path="reference"``);
* :mod:`.trajectories` - episode streams per seed (on :func:`rlcore.sampling.episodes`);
* :mod:`.engine` - vectorised sweeps over seeds and hyperparameters, RMSE;
* :mod:`.theory` - expected traces (eq. 6.6) and TD(lambda) fixed points in closed form;
* :mod:`.control` - Q(lambda) (Alg. 3) and QET(lambda) (Alg. 4), epsilon-greedy;
* :mod:`.animation` - precomputed frames for the app;
* :mod:`.error_curves` - the three learners' RMSE over paired seeds and the verdict from its band;
* :mod:`.figures`, :mod:`.movie` - the app's animation and error panel, the animation as GIF / MP4.
"""

from . import reference
from .animation import (Frames, animation_frames, animation_views, default_window, exact_expected_trace,
                        multichain_cost, multichain_history)
from .error_curves import ErrorCurves, paired_error_curves
from .q_lambda import ControlConfig, ControlResult, QLearner, run_control
from .engine import PredictionResult, rmse, run_prediction
from .features import SparseFeatures, multichain_features, sparse_from_dense, tabular_features
from .learners import TraceConfig, TraceLearner, et, td
from .schedules import Schedule, constant, per_episode, per_visit
from .theory import expected_traces, expected_visits, td_fixed_point
from .trajectories import EpisodeStreams, sample_streams

__all__ = [name for name in dir() if not name.startswith("_")]
