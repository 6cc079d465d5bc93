"""Stages 2 and 3: the classical washout, its tuning, trajectories and the envelope."""

from washout.classical_washout import ClassicalWashout, WashoutInputError
from washout.envelope import (
    EnvelopeError,
    MotionEnvelope,
    fit_envelope,
    load_envelope,
    trajectories_from_flights,
)
from washout.omct import OMCT_FREQUENCIES_RAD_S, OMCT_TESTS, fundamental, omct_signals, run_omct
from washout.simulator_trajectory import SimulatorTrajectory, TrajectoryError, read_trajectory_csv
from washout.washout_cueing import WashoutCueing
from washout.washout_parameters import (
    WashoutParameterError,
    WashoutParameters,
    load_washout_parameters,
    save_washout_parameters,
)
from washout.washout_tuning import WashoutTuning, cost_map, pilot_distance, tune_washout

__all__ = [
    "OMCT_FREQUENCIES_RAD_S",
    "OMCT_TESTS",
    "ClassicalWashout",
    "EnvelopeError",
    "MotionEnvelope",
    "SimulatorTrajectory",
    "TrajectoryError",
    "WashoutCueing",
    "WashoutInputError",
    "WashoutParameterError",
    "WashoutParameters",
    "WashoutTuning",
    "cost_map",
    "fit_envelope",
    "fundamental",
    "load_envelope",
    "load_washout_parameters",
    "omct_signals",
    "pilot_distance",
    "read_trajectory_csv",
    "run_omct",
    "save_washout_parameters",
    "trajectories_from_flights",
    "tune_washout",
]
