"""Adaptation of the weights: optimality, feedback conditions, the paper's findings."""

import dataclasses

import numpy as np
import pytest

from pilot.adaptation import WEIGHT_BOUND, adapt_weights
from pilot.aircraft import AXES, TASKS, load_aircraft
from pilot.calibration import optimality_weights_qr
from pilot.loop import evaluate_loop
from pilot.paper_table import paper_row
from pilot.pilot_model import PilotParameterError, PilotWeights


@pytest.fixture(scope="module")
def flyer():
    return load_aircraft()


@pytest.fixture(scope="module")
def adapted(flyer):
    return {(axis, task, fb): adapt_weights(flyer, axis, task, fb)
            for axis in AXES for task in TASKS for fb in ("visual", "visual-motion")}


def test_pitch_disturbance_motion_lowers_error_and_raises_phase_margin(adapted):
    visual = adapted["pitch", "disturbance", "visual"].metrics
    motion = adapted["pitch", "disturbance", "visual-motion"].metrics
    assert motion.std_error_deg < visual.std_error_deg
    assert motion.phase_margin_deg > visual.phase_margin_deg


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("axis", AXES)
def test_adapted_weights_are_stable_bounded_local_minima(flyer, adapted, axis, task):
    for feedback in ("visual", "visual-motion"):
        result = adapted[axis, task, feedback]
        assert result.metrics.closed_loop_stable
        w = result.weights.array
        assert np.all((w >= 0.0) & (w <= WEIGHT_BOUND))
        if feedback == "visual":
            assert result.weights.W_SCC == 0.0
        free = 3 if feedback == "visual-motion" else 2
        # Every feasible step of 2 % (of the weight or 0.01) raises J or loses stability.
        for i in range(free):
            for sign in (-1.0, 1.0):
                trial = w.copy()
                trial[i] = max(0.0, trial[i] + sign * max(0.02 * trial[i], 0.01))
                metrics = evaluate_loop(flyer, axis, task, PilotWeights(*trial))
                assert metrics.cost >= result.metrics.cost * (1 - 1e-6)


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("axis", AXES)
def test_calibrated_rows_reproduce_the_papers_std_error(adapted, axis, task):
    # The rms was scaled on this row; the visual-only rows are predictions.
    row = paper_row(axis, task, "visual-motion")
    got = adapted[axis, task, "visual-motion"].metrics.std_error_deg
    assert abs(got - row.std_error_deg) / row.std_error_deg < 0.05


def test_roll_disturbance_calibration_makes_the_paper_weights_optimal(flyer, adapted):
    row = paper_row("roll", "disturbance", "visual-motion")
    settings = flyer.task_settings("roll", "disturbance")
    q, r, residual = optimality_weights_qr(flyer, "roll", "disturbance", row.weights,
                                           settings.signal)
    assert residual < 1e-12
    np.testing.assert_allclose([q, r], [settings.Q, settings.R], rtol=2e-3)
    np.testing.assert_allclose(adapted["roll", "disturbance", "visual-motion"].weights.array,
                               row.weights.array, atol=0.02)


def test_cueing_frees_all_three_weights(flyer):
    class Perfect:
        simulation_delay_s = 0.0

        def attitude_response(self, axis, omega_rad_s):
            return np.ones(len(omega_rad_s), dtype=complex)

    real = adapt_weights(flyer, "roll", "disturbance", "visual-motion")
    sim = adapt_weights(flyer, "roll", "disturbance", "visual", cueing=Perfect())
    # Perfect cueing without delay is real flight: the same optimum.
    np.testing.assert_allclose(sim.weights.array, real.weights.array, atol=0.02)


def test_unknown_feedback_is_named(flyer):
    with pytest.raises(PilotParameterError, match="feedback"):
        adapt_weights(flyer, "roll", "disturbance", "vestibular")


def test_changing_q_changes_the_optimum(flyer):
    settings = flyer.task_settings("roll", "disturbance")
    heavier = dataclasses.replace(flyer, roll_disturbance=dataclasses.replace(
        settings, Q=settings.Q * 4))
    light = adapt_weights(flyer, "roll", "disturbance", "visual-motion").metrics
    heavy = adapt_weights(heavier, "roll", "disturbance", "visual-motion").metrics
    assert heavy.std_control < light.std_control
