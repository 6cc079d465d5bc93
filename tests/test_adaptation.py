"""Adaptation of the weights: optimality, feedback conditions, the paper's findings."""

import dataclasses

import numpy as np
import pytest
from cuebench.pilot.adaptation import adapt_weights
from cuebench.pilot.aircraft import load_aircraft
from cuebench.pilot.calibration import optimality_weights_qr
from cuebench.pilot.loop import LoopResponse, evaluate_loop
from cuebench.pilot.paper_table import paper_row
from cuebench.pilot.pilot_model import WEIGHT_BOUND, PilotParameterError, PilotWeights
from cuebench.pilot.tasks import AXES, TASKS
from cuebench.washout.washout_parameters import load_washout_parameters
from cuebench.washout.washout_tuning import washout_cueing


@pytest.fixture(scope="module")
def flyer():
    return load_aircraft()


@pytest.fixture(scope="module")
def adapted(flyer):
    return {(axis, task, fb): adapt_weights(flyer, axis, task, fb)
            for axis in AXES for task in TASKS for fb in ("visual", "visual-motion")}


#: Adapted real-flight weights (W_C_att, W_C_rate, W_SCC) recorded before the
#: sensitivity-peak bound was added (commit a035ea5): the bound must not move them.
UNBOUNDED_REAL_FLIGHT_WEIGHTS = {
    ("pitch", "disturbance", "visual"): (0.699736, 0.459491, 0.0),
    ("pitch", "disturbance", "visual-motion"): (1.101940, 0.0, 0.526919),
    ("pitch", "maneuver", "visual"): (0.699736, 0.496891, 0.0),
    ("pitch", "maneuver", "visual-motion"): (1.655454, 0.158733, 0.722605),
    ("roll", "disturbance", "visual"): (1.420586, 0.726719, 0.0),
    ("roll", "disturbance", "visual-motion"): (1.832060, 0.0, 0.751951),
    ("roll", "maneuver", "visual"): (2.009896, 0.745164, 0.0),
    ("roll", "maneuver", "visual-motion"): (4.254074, 0.423580, 1.976515),
}


@pytest.mark.parametrize(("condition", "golden"), UNBOUNDED_REAL_FLIGHT_WEIGHTS.items(),
                         ids=lambda v: "-".join(v) if isinstance(v[0], str) else "")
def test_sensitivity_bound_is_inactive_in_real_flight(flyer, adapted, condition, golden):
    """The bound (default 10) leaves the real-flight optima where they were.

    Tolerance 2e-3: twice Nelder–Mead's ``xatol``.
    """
    result = adapted[condition]
    np.testing.assert_allclose(result.weights.array, golden, atol=2e-3)
    assert result.metrics.sensitivity_peak < 0.8 * flyer.pilot.sensitivity_peak_bound


@pytest.fixture(scope="module")
def pitch_maneuver_cw2():
    from cuebench.washout.washout_tuning import simulator_conditions

    return simulator_conditions("maneuver")["cw2"]


def test_sensitivity_bound_holds_on_the_pitch_maneuver_cw2_simulator(flyer, pitch_maneuver_cw2):
    """Without the bound the re-adapted pilot hides a near-unstable resonance between
    two multisine lines (|S| ≈ 1000 at 7.55 rad/s); with it the peak is at the bound.

    Checked on the metric's grid and with an independent 200 001-point evaluation of
    max|1/(1 + L)| (1 % for the grid).
    """
    bound = flyer.pilot.sensitivity_peak_bound
    unbounded = dataclasses.replace(flyer.pilot, sensitivity_peak_bound=1e6)
    omega = np.logspace(np.log10(0.05), np.log10(50.0), 200_001)
    dense = LoopResponse(flyer, "pitch", None, pitch_maneuver_cw2, omega)
    peaks = {}
    for name, pilot in (("bounded", None), ("unbounded", unbounded)):
        result = adapt_weights(flyer, "pitch", "maneuver", "visual-motion", pilot=pilot,
                               cueing=pitch_maneuver_cw2)
        assert result.metrics.closed_loop_stable
        open_loop = dense.pilot(result.weights.array, "maneuver") * dense.plant
        peaks[name] = (result.metrics.sensitivity_peak,
                       float(np.max(np.abs(1.0 / (1.0 + open_loop)))), result.metrics.cost)
    assert peaks["unbounded"][1] > 10 * bound
    assert peaks["bounded"][0] <= bound
    assert peaks["bounded"][1] <= 1.01 * bound
    assert peaks["bounded"][0] > 0.99 * bound  # active: J pulls the loop onto the bound
    assert peaks["unbounded"][2] < peaks["bounded"][2]


def test_sensitivity_bound_is_validated():
    with pytest.raises(PilotParameterError, match="sensitivity_peak_bound"):
        dataclasses.replace(load_aircraft().pilot, sensitivity_peak_bound=0.5)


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


def test_an_unhashable_cueing_is_adapted_as_a_hashable_one(flyer):
    """adapt_weights memoises hashable arguments; a cueing that cannot be hashed (an
    unfrozen dataclass) is adapted each time, to the same result."""
    cw2 = washout_cueing(load_washout_parameters(), "maneuver")

    @dataclasses.dataclass
    class Unhashable:
        inner: object
        simulation_delay_s: float

        def attitude_response(self, axis, omega_rad_s):
            return self.inner.attitude_response(axis, omega_rad_s)

    unhashable = Unhashable(cw2, cw2.simulation_delay_s)
    with pytest.raises(TypeError):
        hash(unhashable)
    memoised = adapt_weights(flyer, "pitch", "maneuver", "visual-motion", cueing=cw2)
    assert adapt_weights(flyer, "pitch", "maneuver", "visual-motion", cueing=cw2) is memoised
    direct = adapt_weights(flyer, "pitch", "maneuver", "visual-motion", cueing=unhashable)
    assert direct == memoised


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
