"""Performance figures of every cuebench capability, printed as one JSON object.

This is not a test: nothing here asserts a time. Each capability adds one
function decorated with ``@benchmark`` that returns a dict of named figures
(units in the names). A figure that has a limit or a baseline is given with it
(:func:`against`): ``{"value", "limit", "relation", "compared_with", "met"}``, and the
figures with limits are listed again on stderr at the end, each beside its limit.
``--only NAME [NAME ...]`` runs the functions whose name contains one of the NAMEs.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from collections.abc import Callable, Iterator

BENCHMARKS: list[Callable[[], dict[str, float]]] = []


#: The benchmarks that run on one core (:func:`one_core`), as a real-time loop would.
ONE_CORE: set[str] = set()


def benchmark(func=None, *, single_core: bool = False):
    """Register a benchmark function (``@benchmark`` or ``@benchmark(single_core=True)``)."""
    def register(func: Callable[[], dict[str, float]]) -> Callable[[], dict[str, float]]:
        BENCHMARKS.append(func)
        if single_core:
            ONE_CORE.add(func.__name__)
        return func
    return register if func is None else register(func)


def against(value: float, limit: float, relation: str, compared_with: str) -> dict:
    """A figure beside the limit or baseline it is compared with (``relation`` "<=" or
    ">="; ``compared_with`` says what the limit is)."""
    met = value <= limit if relation == "<=" else value >= limit
    return {"value": float(value), "limit": float(limit), "relation": relation,
            "compared_with": compared_with, "met": bool(met)}


@contextlib.contextmanager
def one_core() -> Iterator[None]:
    """Run on one core (where the OS allows); the other cores again afterwards."""
    if not hasattr(os, "sched_setaffinity"):
        yield
        return
    cores = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(cores)})
    try:
        yield
    finally:
        os.sched_setaffinity(0, cores)


def timed(func: Callable[[], object], repeat: int = 1) -> float:
    """Best wall time of ``repeat`` calls of ``func``, in seconds."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - start)
    return best


@benchmark
def pilot_table() -> dict[str, float]:
    """The eight real-flight adaptations of ``cuebench pilot table`` (target < 2 s)."""
    from cuebench.pilot.aircraft import load_aircraft
    from cuebench.pilot.loop import evaluate_loop
    from cuebench.pilot.pilot_model import PilotWeights
    from cuebench.pilot.table import real_flight_table

    aircraft = load_aircraft()
    weights = PilotWeights(1.049, 0.023, 0.493)
    return {
        "pilot_table_eight_adaptations_s": timed(lambda: real_flight_table(aircraft), repeat=3),
        "pilot_evaluate_loop_ms": 1e3 * timed(
            lambda: evaluate_loop(aircraft, "pitch", "disturbance", weights), repeat=20),
    }


@benchmark
def hexapod_kinematics_workspace_optimisation() -> dict[str, float]:
    """IK throughput, one objective evaluation, and a short optimisation."""
    import numpy as np
    from cuebench.models.geometry import load_geometry
    from cuebench.models.kinematics import inverse_kinematics
    from cuebench.models.optimisation import optimise_geometry
    from cuebench.models.workspace import default_envelope_path, workspace_objective
    from cuebench.washout.envelope import load_envelope

    geometry = load_geometry()
    envelope = load_envelope(default_envelope_path())
    poses = np.random.default_rng(0).uniform(-0.05, 0.05, (1_000_000, 6))
    ik_s = timed(lambda: inverse_kinematics(geometry, poses), repeat=5)
    workspace_objective(geometry, envelope)  # compile the numba kernels
    objective_s = timed(lambda: workspace_objective(geometry, envelope), repeat=10)
    cpu_start = time.process_time()
    for _ in range(10):
        workspace_objective(geometry, envelope)
    objective_cpu_s = (time.process_time() - cpu_start) / 10
    search_s = timed(lambda: workspace_objective(geometry, envelope, directions=768,
                                                 refine_iterations=1), repeat=10)
    result = optimise_geometry(geometry, envelope, max_iterations=10, population_size=10)
    return {
        "hexapod_ik_poses_per_s": len(poses) / ik_s,
        "hexapod_objective_eval_ms": 1e3 * objective_s,
        "hexapod_objective_eval_cpu_ms": 1e3 * objective_cpu_s,
        "hexapod_objective_search_eval_ms": 1e3 * search_s,
        "hexapod_optimise_10_generations_s": result.time_s,
        "hexapod_optimise_evaluations_per_s": result.evaluations / result.time_s,
    }


@benchmark
def flight_generation() -> dict[str, float]:
    """JSBSim Wright Flyer flown by the pilot model: the five shipped maneuvers."""
    import tempfile

    from cuebench.pilot.flight_generation import generate_flights
    from cuebench.pilot.maneuvers import load_maneuvers

    simulated_s = sum(m.duration_s for m in load_maneuvers().maneuvers)
    with tempfile.TemporaryDirectory() as folder:
        cold_s = timed(lambda: generate_flights(folder, seed=0, progress=False))
        warm_s = timed(lambda: generate_flights(folder, seed=1, progress=False), repeat=2)
    return {
        "flights_simulated_s": simulated_s,
        "flights_five_files_first_call_s": cold_s,
        "flights_five_files_s": warm_s,
        "flights_generation_s_per_simulated_s": warm_s / simulated_s,
    }


@benchmark
def washout_envelope() -> dict[str, float]:
    """The five flight files through the washout, then the envelope fit."""
    import tempfile
    from pathlib import Path

    from cuebench.pilot.flight_generation import generate_flights
    from cuebench.washout.envelope import fit_envelope, trajectories_from_flights

    with tempfile.TemporaryDirectory() as folder:
        files = generate_flights(Path(folder), seed=0, progress=False)
        trajectories_from_flights(files[:1])  # compile the washout kernel
        washout_s = timed(lambda: trajectories_from_flights(files), repeat=3)
        trajectories = trajectories_from_flights(files)
        fit_s = timed(lambda: fit_envelope(trajectories), repeat=3)
    return {
        "envelope_samples": float(sum(len(t) for t in trajectories)),
        "washout_five_files_s": washout_s,
        "envelope_fit_s": fit_s,
        "washout_plus_envelope_five_files_s": washout_s + fit_s,
    }


@benchmark
def cue_fidelity() -> dict[str, float]:
    """The base's measured response and the cue correlation predicted from it, side by
    side with the bench's verification of the same trajectories (the peer it stands in
    for during the tuning): CW2 fitted to the shipped base (kinematically feasible, as
    every trajectory the tuning judges is), without and with a command smoothing."""
    import dataclasses
    import tempfile
    from pathlib import Path

    from cuebench.bench.motion_response import measure_motion_response
    from cuebench.bench.physics import BenchPhysics
    from cuebench.bench.verify import verify_trajectory
    from cuebench.models.geometry import OPTIMISED_PATH, load_geometry
    from cuebench.models.trajectory_feasibility import feasibility_margin
    from cuebench.pilot.flight_file import read_flight_file
    from cuebench.pilot.flight_generation import generate_flights
    from cuebench.washout.base_fit import fit_to_base
    from cuebench.washout.cue_fidelity import cue_correlation
    from cuebench.washout.envelope import trajectories_from_records
    from cuebench.washout.washout_parameters import CommandSmoothing, load_washout_parameters

    geometry = load_geometry(OPTIMISED_PATH)
    physics = BenchPhysics(geometry)
    measure_s = timed(lambda: measure_motion_response(geometry, physics))
    response = measure_motion_response(geometry, physics)
    figures: dict[str, float] = {"cue_motion_response_measure_s": measure_s}
    with tempfile.TemporaryDirectory() as folder:
        records = [read_flight_file(f) for f in generate_flights(Path(folder), seed=0,
                                                                  progress=False)]
    fitted = fit_to_base(load_washout_parameters(), records, feasibility_margin(geometry))
    smoothed = dataclasses.replace(fitted.params,
                                   command_smoothing=CommandSmoothing(12.0, 100.0, 100.0))
    for label, params in (("cw2_fitted", fitted.params), ("cw2_fitted_smoothed", smoothed)):
        trajectories = trajectories_from_records(records, params)

        def predict(trajectories=trajectories):
            return [cue_correlation(response, t, geometry.pilot_head_m) for t in trajectories]

        predicted = predict()
        predict_s = timed(predict, repeat=3)
        start = time.perf_counter()
        measured = [verify_trajectory(geometry, t, physics=physics).summary[
            "specific_force"]["correlation"] for t in trajectories]
        figures |= {
            f"cue_{label}_prediction_five_flights_s": predict_s,
            f"cue_{label}_bench_five_flights_s": time.perf_counter() - start,
            f"cue_{label}_prediction_max_abs_error": float(
                max(abs(p - m) for p, m in zip(predicted, measured, strict=True))),
            f"cue_{label}_bench_min_correlation": float(min(measured)),
            f"cue_{label}_predicted_min_correlation": float(min(predicted)),
        }
    return figures


@benchmark
def bench_verify() -> dict[str, float]:
    """``cuebench verify`` on a Wright Flyer flight: real-time factor and overhead.

    The bare loops replay the bench's own leg commands on the same model: the
    native one with one ``mj_step(model, data, nstep)`` per control period (the
    physics cost alone; the overhead is measured against it), the Python one
    with one ``mj_step`` call per physics step.
    """
    import tempfile
    from pathlib import Path

    import mujoco
    import numpy as np
    from cuebench.bench.physics import BenchPhysics
    from cuebench.bench.verify import verify_trajectory
    from cuebench.models.geometry import load_geometry
    from cuebench.pilot.flight_file import read_flight_file
    from cuebench.pilot.flight_generation import generate_flights
    from cuebench.washout.flight_trajectory import trajectory_from_flight
    from cuebench.washout.washout_parameters import load_washout_parameters

    with tempfile.TemporaryDirectory() as folder:
        (path,) = generate_flights(Path(folder), maneuvers=["pitch_doublet_descent"],
                                   progress=False)
        trajectory = trajectory_from_flight(read_flight_file(path), load_washout_parameters())
        physics = BenchPhysics(load_geometry())
        result = verify_trajectory(physics.geometry, trajectory, physics=physics)
        simulated_s = result.summary["duration_s"]
        verify_s = timed(lambda: verify_trajectory(physics.geometry, trajectory,
                                                   physics=physics), repeat=3)
        rrd_s = timed(lambda: verify_trajectory(physics.geometry, trajectory, physics=physics,
                                                rrd_path=Path(folder) / "run.rrd"), repeat=2)
    commands = result.log.leg_velocity_commands_m_s
    nstep = round(result.summary["control_period_s"] / physics.timestep_s)
    model, data = physics.model, physics.data

    def bare_native() -> None:
        physics.reset(trajectory.pose[0])
        for command in commands:
            data.ctrl[:] = command
            mujoco.mj_step(model, data, nstep)

    def bare_python() -> None:
        physics.reset(trajectory.pose[0])
        for command in commands:
            data.ctrl[:] = command
            for _ in range(nstep):
                mujoco.mj_step(model, data)

    bare_s = timed(bare_native, repeat=3)
    python_s = timed(bare_python, repeat=2)

    def cpu_s(func) -> float:
        start = time.process_time()
        func()
        return time.process_time() - start

    # CPU time, best of interleaved calls: robust when other jobs load the cores.
    verify_cpu_s = bare_cpu_s = float("inf")
    for _ in range(4):
        verify_cpu_s = min(verify_cpu_s, cpu_s(lambda: verify_trajectory(
            physics.geometry, trajectory, physics=physics)))
        bare_cpu_s = min(bare_cpu_s, cpu_s(bare_native))
    return {
        "bench_timestep_s": physics.timestep_s,
        "bench_simulated_s": simulated_s,
        "bench_bare_mj_step_real_time_factor": simulated_s / bare_s,
        "bench_bare_python_mj_step_loop_real_time_factor": simulated_s / python_s,
        "bench_verify_real_time_factor": simulated_s / verify_s,
        "bench_verify_overhead_ratio": against(
            verify_s / bare_s - 1.0, 0.20, "<=",
            f"the bare mj_step loop on the same commands ({bare_s:.3g} s wall)"),
        "bench_verify_with_rrd_real_time_factor": simulated_s / rrd_s,
        "bench_verify_cpu_real_time_factor": simulated_s / verify_cpu_s,
        "bench_bare_mj_step_cpu_real_time_factor": simulated_s / bare_cpu_s,
        "bench_verify_cpu_overhead_ratio": against(
            verify_cpu_s / bare_cpu_s - 1.0, 0.20, "<=",
            f"the bare mj_step loop on the same commands ({bare_cpu_s:.3g} s CPU)"),
        "bench_closure_violation_max_mm": 1e3 * result.summary["peaks"][
            "constraint_violation_m"],
        "bench_specific_force_correlation": float(result.summary["specific_force"][
            "correlation"]),
        "bench_physics_steps_per_s": simulated_s / physics.timestep_s / bare_s,
        "bench_physics_steps": float(np.size(commands, 0) * nstep),
    }


@benchmark
def integrated_design() -> dict[str, float]:
    """``cuebench design --quick``: cold, then fully cached; per-stage wall times."""
    import tempfile

    from cuebench.bench.design.config import load_design_config, quick_config
    from cuebench.bench.design.pipeline import run_design

    config = quick_config(load_design_config())
    with tempfile.TemporaryDirectory() as out:
        runs = []
        cold_s = timed(lambda: runs.append(run_design(config, out, progress=False)))
        cached_s = timed(lambda: run_design(config, out, progress=False))
    figures = {"design_quick_cold_s": cold_s, "design_quick_cached_s": cached_s}
    for stage in runs[0].stages:
        figures[f"design_quick_{stage.name}_s"] = stage.seconds or 0.0
    return figures


@benchmark
def perception() -> dict[str, float]:
    """Perception error of the five flight files' washout trajectories (< 20 ms)."""
    import tempfile
    from pathlib import Path

    from cuebench.pilot.flight_file import read_flight_file
    from cuebench.pilot.flight_generation import generate_flights
    from cuebench.washout.envelope import trajectories_from_flights
    from cuebench.washout.perception import PerceptionModel

    with tempfile.TemporaryDirectory() as folder:
        files = generate_flights(Path(folder), seed=0, progress=False)
        flights = [read_flight_file(path) for path in files]
        trajectories = trajectories_from_flights(files)
    model = PerceptionModel()
    aircraft = [model.perceive_flight(flight) for flight in flights]
    model.perception_error(aircraft, trajectories)  # discretise once
    return {
        "perception_samples": float(sum(len(t) for t in trajectories)),
        "perception_error_eval_ms": 1e3 * timed(
            lambda: model.perception_error(aircraft, trajectories), repeat=20),
        "perception_error_eval_with_aircraft_ms": 1e3 * timed(
            lambda: model.perception_error(flights, trajectories), repeat=20),
    }


@benchmark
def washout_classical() -> dict[str, float]:
    """Classical washout throughput, batch and streaming; ``washout tune`` time.

    Streaming: one :meth:`ClassicalWashout.step` per sample on (3,) arrays, as a
    simulator's loop calls it, with CW2 and with CW2 plus a command smoothing; its goal
    is 1.4 µs a call, about 30 times the peer's Python washout.
    """
    import dataclasses

    import numpy as np
    from cuebench.pilot import load_aircraft
    from cuebench.washout.classical_washout import ClassicalWashout
    from cuebench.washout.washout_parameters import CommandSmoothing, load_washout_parameters
    from cuebench.washout.washout_tuning import tune_washout

    params = load_washout_parameters()
    n = 1_000_000
    t = np.arange(n) * 0.01
    f = np.column_stack([np.sin(0.5 * t), 0.5 * np.sin(0.3 * t), -9.80665 + np.cos(0.7 * t)])
    w = 0.1 * np.column_stack([np.sin(1.3 * t), np.sin(0.7 * t), np.sin(0.2 * t)])
    filt = ClassicalWashout(params, 0.01)
    filt.run(f[:10], w[:10])  # compile / load the cached kernel
    batch_s = timed(lambda: (filt.reset(), filt.run(f, w)), repeat=3)
    m = 100_000
    rows_f, rows_w = list(f[:m]), list(w[:m])  # the samples as a loop receives them
    figures: dict = {"washout_batch_samples_per_s": n / batch_s}
    smoothing = CommandSmoothing(12.0, 20.0, 30.0)
    for label, washout_params in (("cw2", params), ("cw2_smoothing", dataclasses.replace(
            params, command_smoothing=smoothing))):
        stream = ClassicalWashout(washout_params, 0.01)
        step = stream.step

        def loop(step=step, stream=stream) -> None:
            stream.reset()
            for fk, wk in zip(rows_f, rows_w, strict=True):
                step(fk, wk)

        loop()
        per_call_us = 1e6 * timed(loop, repeat=5) / m
        suffix = "" if label == "cw2" else "_smoothing"
        figures[f"washout_streaming{suffix}_us_per_call"] = against(
            per_call_us, 1.4, "<=", f"the goal per step call ({label}): about 30x the "
            "peer's Python washout")
        figures[f"washout_streaming{suffix}_samples_per_s"] = 1e6 / per_call_us
    aircraft = load_aircraft()
    figures["washout_tune_pitch_disturbance_s"] = timed(
        lambda: tune_washout(aircraft, "pitch", "disturbance"))
    return figures


@benchmark
def washout_workspace_tuning() -> dict[str, float]:
    """Feasibility of the five flights' trajectories on a base; the workspace-aware tune.

    ``trajectory_feasibility_eval_ms``: one check of every sample (real IK, leg
    velocities, joint angles, interference); ``washout_workspace_tune_s``: the full
    tune of all six channels on the optimised base (target < 3 min on one core).
    """
    import tempfile

    from cuebench.models.geometry import OPTIMISED_PATH, load_geometry
    from cuebench.models.trajectory_feasibility import feasibility_margin, trajectory_feasibility
    from cuebench.pilot.aircraft import load_aircraft
    from cuebench.pilot.flight_file import read_flight_file
    from cuebench.pilot.flight_generation import generate_flights
    from cuebench.washout.envelope import trajectories_from_records
    from cuebench.washout.washout_parameters import default_run_parameters
    from cuebench.washout.workspace_tuning import flight_perception, tune_workspace_washout

    with tempfile.TemporaryDirectory() as folder:
        flights = [read_flight_file(p) for p in generate_flights(folder, progress=False)]
    geometry, params = load_geometry(OPTIMISED_PATH), default_run_parameters()
    trajectories = trajectories_from_records(flights, params)
    trajectory_feasibility(geometry, trajectories)  # compile / load the cached kernels
    figures = {
        "trajectory_feasibility_samples": float(sum(len(t) for t in trajectories)),
        "trajectory_feasibility_eval_ms": 1e3 * timed(
            lambda: trajectory_feasibility(geometry, trajectories), repeat=10),
    }
    for budget in ("quick", "full"):
        result = tune_workspace_washout(load_aircraft(), params, flights,
                                        feasibility_margin(geometry), budget=budget,
                                        perception=flight_perception(flights,
                                                                     geometry.pilot_head_m))
        suffix = "" if budget == "full" else "_quick"
        figures[f"washout_workspace_tune{suffix}_s"] = result.time_s
        figures[f"washout_workspace_tune{suffix}_cpu_s"] = result.cpu_s
        figures[f"washout_workspace_tune{suffix}_evaluations"] = float(result.evaluations)
        figures[f"washout_workspace_tune{suffix}_cost"] = result.cost
    return figures


@benchmark
def fault_campaign() -> dict[str, float]:
    """Fault campaign wall time, 2 local workers against serial, on Wright Flyer.

    Both warm (the worker processes' server started, the kernels compiled, each
    process's bench built): what a campaign costs within a design, on an otherwise idle
    machine (a loaded one gives the campaign fewer cores than it asks for).
    """
    import tempfile

    from cuebench.bench.campaign import run_campaign
    from cuebench.bench.fault_phases import scenario_matrix
    from cuebench.bench.fault_scenario import CampaignSettings
    from cuebench.models import OPTIMISED_PATH, load_geometry
    from cuebench.pilot.flight_file import read_flight_file
    from cuebench.pilot.flight_generation import generate_flights
    from cuebench.washout.flight_trajectory import trajectory_from_flight

    with tempfile.TemporaryDirectory() as folder:
        paths = generate_flights(folder, progress=False)
        trajectories = {p.stem: trajectory_from_flight(read_flight_file(p)) for p in paths}
    geometry, settings = load_geometry(OPTIMISED_PATH), CampaignSettings()
    scenarios = scenario_matrix(geometry, trajectories, settings=settings)
    for workers in (1, 2):  # warm: a few scenarios on each path
        run_campaign(geometry, trajectories, scenarios[:4], settings, workers=workers)
    results: list = []
    parallel_s = timed(lambda: results.extend(
        run_campaign(geometry, trajectories, scenarios, settings, workers=2)))
    serial_s = timed(lambda: run_campaign(geometry, trajectories, scenarios, settings, workers=1))
    simulated_s = sum(settings.duration_s if s.safety_enabled else settings.unguarded_duration_s
                      for s in scenarios)
    return {
        "fault_campaign_scenarios": float(len(scenarios)),
        "fault_campaign_wall_2_workers_s": parallel_s,
        "fault_campaign_wall_serial_s": serial_s,
        "fault_campaign_serial_to_parallel_ratio": against(
            serial_s / parallel_s, 1.8, ">=", f"serial, {serial_s:.3g} s wall"),
        "fault_campaign_real_time_factor_serial": simulated_s / serial_s,
        "fault_campaign_guarded_passed": float(sum(r.passed for r in results
                                                   if r.safety_enabled)),
        "fault_campaign_unguarded_flagged": float(sum(bool(r.exceeded) for r in results
                                                      if not r.safety_enabled)),
    }


@benchmark
def campaign_interrupt() -> dict[str, float]:
    """Ctrl-C on ``cuebench faults --workers 2``: time from SIGINT to exit, and the resume."""
    import os
    import signal
    import subprocess
    import tempfile
    from pathlib import Path

    from cuebench.pilot.flight_generation import generate_flights

    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        generate_flights(root / "flights", maneuvers=["pitch_doublet_descent"], progress=False)
        command = [sys.executable, "-m", "cuebench.bench.design.cli", "faults",
                   "--geometry", "baseline",
                   "--flights", str(root / "flights"), "--types", "runaway", "--legs", "0,1,2",
                   "--workers", "2", "--rrd-dir", str(root / "rrd"),
                   "--cache-dir", str(root / "cache")]
        # Ctrl-C's default disposition in the child, as a shell gives a foreground command
        # (this process may have come to ignore SIGINT, which a child would inherit).
        process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                   start_new_session=True,
                                   preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        while not list((root / "cache").glob("*.pickle")) and process.poll() is None:
            time.sleep(0.02)
        sent = time.perf_counter()
        os.killpg(process.pid, signal.SIGINT)
        status = process.wait()
        stopped_s = time.perf_counter() - sent
        finished = len(list((root / "cache").glob("*.pickle")))
        rerun_s = timed(lambda: subprocess.run(command, capture_output=True, check=False))
    return {"faults_interrupt_exit_status": float(status),
            "faults_interrupt_stop_s": stopped_s,
            "faults_interrupt_scenarios_kept": float(finished),
            "faults_interrupt_resume_wall_s": rerun_s}


@benchmark
def loads_sweep() -> dict[str, float]:
    """``cuebench loads`` on the default design: the envelope sweep on 2 workers."""
    from cuebench.bench.envelope_sweep import SweepSettings, sweep_envelope
    from cuebench.models import OPTIMISED_PATH, load_geometry
    from cuebench.models.workspace import WRIGHT_FLYER_ENVELOPE_PATH
    from cuebench.washout.envelope import load_envelope

    geometry, envelope = load_geometry(OPTIMISED_PATH), load_envelope(WRIGHT_FLYER_ENVELOPE_PATH)
    results: list = []
    wall_s = timed(lambda: results.append(sweep_envelope(geometry, envelope, SweepSettings(),
                                                         workers=2)))
    result = results[0]
    return {
        "loads_sweep_s": wall_s,
        "loads_sweep_trajectories": float(result.trajectories),
        "loads_sweep_scale": result.scale,
        "loads_sweep_worst_margin": result.worst.margin,
    }


@benchmark
def jsbsim_aircraft() -> dict[str, float]:
    """``cuebench aircraft from-jsbsim c172p``: trim, linearisation, Q/R tuning."""
    import numpy as np
    from cuebench.pilot.jsbsim_aircraft import aircraft_from_jsbsim, mode_table

    start = time.perf_counter()
    result = aircraft_from_jsbsim("c172p")
    rows = mode_table(result)
    figures = {
        "from_jsbsim_c172p_s": time.perf_counter() - start,
        "c172p_trim_airspeed_m_s": result.trim.airspeed_m_s,
        "c172p_trim_throttle": result.trim.throttle_norm,
        "c172p_max_mode_difference_fraction": float(
            np.max([row["relative_difference"] for row in rows])),
        "c172p_modes_outside_tolerance": float(sum(not row["matches"] for row in rows)),
    }
    for adaptation in result.tuning.adaptations:
        key = f"c172p_crossover_{adaptation.axis}_{adaptation.task}_rad_s"
        figures[key] = adaptation.metrics.crossover_rad_s
    return figures


@benchmark(single_core=True)
def washout_mpc() -> dict[str, float]:
    """MPC cueing solve times on the Wright Flyer flights and the optimised base.

    One core (where the OS allows). The flights are generated once into a
    temporary folder (seed 0). Real time needs the median well under, and the p99
    inside, the solve period (50 ms at 20 Hz).
    """
    import tempfile
    from pathlib import Path

    import numpy as np
    from cuebench.models.codesign.leg_constraints import mpc_cueing
    from cuebench.models.geometry import OPTIMISED_PATH, load_geometry
    from cuebench.pilot.flight_file import read_flight_file
    from cuebench.pilot.flight_generation import generate_flights

    geometry = load_geometry(OPTIMISED_PATH)
    times, fallbacks, samples = [], 0, 0
    with tempfile.TemporaryDirectory() as folder:
        generate_flights(Path(folder), progress=False)
        cueing = None
        started = time.perf_counter()
        for path in sorted(Path(folder).glob("*.csv")):
            flight = read_flight_file(path)
            cueing = cueing or mpc_cueing(geometry, dt_s=1.0 / flight.sample_rate_hz)
            cueing.reset()
            cueing.run(flight.specific_force_body, flight.angular_rate_body)
            times.extend(cueing.statistics.solve_times_s)
            fallbacks += cueing.statistics.fallbacks
            samples += len(flight.t_s)
        wall = time.perf_counter() - started
    ms = 1e3 * np.asarray(times)
    period_ms = 1e3 * cueing.params.solve_period_s
    return {
        "washout_mpc_solve_ms_median": float(np.median(ms)),
        "washout_mpc_solve_ms_p99": against(float(np.percentile(ms, 99)), period_ms, "<=",
                                            "the solve period"),
        "washout_mpc_solve_ms_max": float(ms.max()),
        "washout_mpc_solve_period_ms": period_ms,
        "washout_mpc_fallbacks": float(fallbacks),
        "washout_mpc_samples_per_s": samples / wall,
    }


@benchmark(single_core=True)
def washout_mpc_hybrid() -> dict[str, float]:
    """The design's MPC against the tuned classical washout, side by side, on one core.

    The five Wright Flyer flights (seed 0) on the optimised base. The peer is the
    classical set tuned for that base (the workspace-aware tune, quick budget, with its
    command smoothing); the MPC is the shipped hybrid, which feeds that set's rotation
    forward, held to an envelope the base holds
    (:func:`models.codesign.mpc_envelope.fit_mpc_to_base`).
    """
    import tempfile

    from cuebench.models.codesign.cueing_comparison import compare_cueing
    from cuebench.models.codesign.mpc_envelope import fit_mpc_to_base
    from cuebench.models.geometry import OPTIMISED_PATH, load_geometry
    from cuebench.models.trajectory_feasibility import feasibility_margin
    from cuebench.pilot.aircraft import load_aircraft
    from cuebench.pilot.flight_file import read_flight_file
    from cuebench.pilot.flight_generation import generate_flights
    from cuebench.washout.mpc_parameters import MPC_HYBRID_PATH, load_mpc_parameters
    from cuebench.washout.washout_parameters import default_run_parameters
    from cuebench.washout.workspace_tuning import flight_perception, tune_workspace_washout

    with tempfile.TemporaryDirectory() as folder:
        flights = [read_flight_file(p) for p in generate_flights(folder, progress=False)]
    geometry = load_geometry(OPTIMISED_PATH)
    classical = tune_workspace_washout(
        load_aircraft(), default_run_parameters(), flights, feasibility_margin(geometry),
        budget="quick", perception=flight_perception(flights, geometry.pilot_head_m)).params
    hybrid = load_mpc_parameters(MPC_HYBRID_PATH)
    started = time.perf_counter()
    fit = fit_mpc_to_base(geometry, hybrid, flights, classical)
    fit_s = time.perf_counter() - started
    comparison = compare_cueing(geometry, flights, classical, hybrid, omct=False,
                                mpc_run=fit.run)
    runs = comparison["algorithms"]
    gains = [runs["mpc"]["correlation"][axis] - runs["classical"]["correlation"][axis]
             for axis in runs["mpc"]["correlation"]]
    solve = runs["mpc"]["solve_ms"]
    return {
        "mpc_hybrid_classical_error_total": runs["classical"]["perception_error_total"],
        "mpc_hybrid_error_total": runs["mpc"]["perception_error_total"],
        "mpc_hybrid_error_reduction": comparison["total_error_reduction"],
        "mpc_hybrid_min_correlation_gain": float(min(gains)),
        "mpc_hybrid_classical_peak_stroke_fraction": runs["classical"]["peak_stroke_fraction"],
        "mpc_hybrid_peak_stroke_fraction": runs["mpc"]["peak_stroke_fraction"],
        "mpc_hybrid_free_objective": fit.rounds[0]["objective"],
        "mpc_hybrid_held_objective": fit.objective,
        "mpc_hybrid_rounds": float(len(fit.rounds)),
        "mpc_hybrid_fallbacks": float(runs["mpc"]["fallbacks"]),
        "mpc_hybrid_solve_ms_median": solve["median"],
        "mpc_hybrid_solve_ms_p99": against(solve["p99"], 1e3 * hybrid.solve_period_s, "<=",
                                           "the solve period"),
        "mpc_hybrid_solve_ms_max": solve["max"],
        "mpc_hybrid_fit_to_base_s": fit_s,
    }


@benchmark
def command_line() -> dict[str, float]:
    """``cuebench --help`` and ``cuebench washout --help``: wall time of the console script,
    best of 5, against the limits (0.5 s and 0.7 s)."""
    import subprocess
    from pathlib import Path

    script = str(Path(sys.executable).parent / "cuebench")
    figures = {}
    for name, argv, limit in (("cli_help_s", ["--help"], 0.5),
                              ("cli_washout_help_s", ["washout", "--help"], 0.7)):
        seconds = timed(lambda argv=argv: subprocess.run([script, *argv], check=True,
                                                         capture_output=True), repeat=5)
        figures[name] = against(seconds, limit, "<=", "the start-up limit")
    return figures


def _limits_table(figures: dict) -> str:
    """The figures that have a limit, one a line, each beside its limit."""
    lines = []
    for name, figure in figures.items():
        if isinstance(figure, dict):
            state = "ok" if figure["met"] else "NOT MET"
            lines.append(f"{name}: {figure['value']:.4g} {figure['relation']} "
                         f"{figure['limit']:.4g} ({figure['compared_with']}) {state}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", default=[""], metavar="NAME",
                        help="run only the benchmarks whose name contains one of these "
                             f"(of {', '.join(f.__name__ for f in BENCHMARKS)})")
    args = parser.parse_args(argv)
    names = [name for value in args.only for name in value.split(",")]
    chosen = [func for func in BENCHMARKS if any(name in func.__name__ for name in names)]
    if not chosen:
        parser.error(f"--only {' '.join(args.only)}: no benchmark matches")
    figures: dict = {}
    started = time.perf_counter()
    for func in chosen:
        print(f"[benchmark] {func.__name__}", file=sys.stderr, flush=True)
        begun = time.perf_counter()
        with one_core() if func.__name__ in ONE_CORE else contextlib.nullcontext():
            figures.update(func())
        figures[f"benchmark_{func.__name__}_s"] = time.perf_counter() - begun
    figures["benchmark_total_s"] = against(time.perf_counter() - started, 300.0, "<=",
                                           "the whole benchmark's budget")
    print(json.dumps(figures, indent=2))
    print(_limits_table(figures), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
