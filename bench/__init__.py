"""Stage 5: the MuJoCo test bench, the fault campaign and the chain OMCT (the bench library).

The integrated design, the application that calls every stage, is the
sub-package :mod:`bench.design`; nothing here imports it. Names are imported on
first use (PEP 562), so that ``cuebench --help``, whose entry point lives in
:mod:`bench.design.cli`, does not pay for importing MuJoCo.
"""

from pilot.lazy_exports import lazy_getattr

#: Public name → defining module.
_EXPORTS = {
    "BenchEvent": "bench.physics",
    "BenchLog": "bench.bench_log",
    "BenchPhysics": "bench.physics",
    "BenchRecorder": "bench.bench_log",
    "CampaignSettings": "bench.fault_scenario",
    "Fault": "bench.faults",
    "FaultError": "bench.faults",
    "FaultScenario": "bench.fault_scenario",
    "Hook": "bench.scenario",
    "MeasuredCueing": "bench.measured_cueing",
    "SafetyParameters": "bench.safety",
    "Scenario": "bench.scenario",
    "ScenarioLimits": "bench.fault_scenario",
    "ScenarioResult": "bench.fault_scenario",
    "TrajectoryDriver": "bench.trajectory_driver",
    "VerifyLimits": "bench.verify",
    "chain_omct": "bench.chain_omct",
    "load_faults": "bench.faults",
    "run_campaign": "bench.campaign",
    "run_scenario": "bench.campaign",
    "scenario_matrix": "bench.fault_phases",
    "verify_trajectory": "bench.verify",
    "write_recording": "bench.rerun_log",
}

__all__ = sorted(_EXPORTS)


__getattr__ = lazy_getattr(__name__, _EXPORTS)
