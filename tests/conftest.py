"""Shared pytest configuration, and the heavy artefacts that tests share.

Heavy artefacts are made once per test run (:func:`shared_folder`): the five Wright Flyer
flights (:func:`wright_flyer_flight_dir`) and the Wright Flyer quick design
(:func:`quick_design`). They are read-only for the tests: a test that changes one works on
a copy. The tests that use the quick design run on one xdist worker (the
``xdist_group`` ``quick_design``, with ``--dist loadgroup`` from pyproject.toml), so it is
designed once; the tests marked ``long`` are sent out first, so that the two workers end
together. The tests on Dask share one local cluster (:func:`dask_scheduler`).
"""

import fcntl
import os
import shutil
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import pytest
from cuebench.pilot.blas_threads import single_threaded_blas
from hypothesis import settings

single_threaded_blas()  # as the command line does: xdist's workers are processes already
matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

# Deadlines are off: CI shares two cores, and a slow example is not a failure.
settings.register_profile("cuebench", deadline=None, max_examples=60)
settings.load_profile("cuebench")


def expected_safe_state(fault):
    """The safe state a contained fault must end in: a hold where a leg cannot be moved (a
    valve at its null; a failed length transducer, which the pose sensor contradicts), else
    a park (the descent onto the cushions after a supply loss included)."""
    from cuebench.bench.faults import components

    stuck = {"valve-0", "position-sensor"}
    return "hold" if any(part.type in stuck for part in components(fault)) else "park"


def pytest_addoption(parser):
    parser.addoption("--update-reference", action="store_true",
                     help="write the quick design's figures to tests/data/"
                          "design_quick_figures.json (after an intended change of figures "
                          "or of the results' layout)")


def pytest_configure(config):
    config.addinivalue_line("markers", "long: a test of more than ~10 s, sent out first")


@pytest.hookimpl(tryfirst=True)  # before xdist reads the groups
def pytest_collection_modifyitems(config, items):
    """Group the tests that use the quick design on one worker; long tests first."""
    for item in items:
        fixtures = getattr(item, "fixturenames", ())
        if "quick_design" in fixtures:
            item.add_marker(pytest.mark.xdist_group("quick_design"))
        elif "dask_scheduler" in fixtures:
            item.add_marker(pytest.mark.xdist_group("dask"))

    def rank(item):
        group = item.get_closest_marker("xdist_group")
        if group:  # a group's tests in a row (without xdist too)
            return 0, group.args[0] if group.args else group.kwargs.get("name", "")
        return (1 if item.get_closest_marker("long") else 2), ""

    items.sort(key=rank)  # stable: the collection order within each rank


def shared_folder(tmp_path_factory, name: str, make: Callable[[Path], object]) -> Path:
    """A folder made once per test run by ``make(folder)``, shared by every xdist worker.

    The first worker that asks makes it (under a lock, in the run's temporary root); the
    others wait for it and reuse it. Treat it as read-only.
    """
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent  # the workers' folders share this parent
    folder = root / name
    with (root / f"{name}.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (root / f"{name}.done").exists():
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir()
            make(folder)
            (root / f"{name}.done").touch()
    return folder


class _SharedCluster:
    """A Dask ``LocalCluster`` of two worker processes (one thread each), started by the
    first test that asks and closed after the last test in a row that uses it (an idle
    cluster costs CPU: its heartbeats)."""

    cluster = None

    def address(self) -> str:
        if self.cluster is None:
            from dask.distributed import LocalCluster

            self.cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                        dashboard_address=":0")
        return self.cluster.scheduler_address

    def close(self) -> None:
        if self.cluster is not None:
            self.cluster.close()
            self.cluster = None


_DASK = _SharedCluster()


@pytest.fixture(scope="session")
def dask_scheduler() -> Iterator[str]:
    """The address of a Dask LocalCluster (two worker processes) shared by the tests that
    run on Dask: they are one xdist group, run one after the other."""
    try:
        yield _DASK.address()
    finally:
        _DASK.close()


def pytest_runtest_teardown(item, nextitem):
    """Close the shared Dask cluster after the last test in a row that uses it."""
    if "dask_scheduler" in item.fixturenames and (
            nextitem is None or "dask_scheduler" not in nextitem.fixturenames):
        _DASK.close()


@pytest.fixture(scope="session")
def wright_flyer_flight_dir(tmp_path_factory) -> Path:
    """The five shipped Wright Flyer flights, seed 0, flown once per run (read-only)."""
    from cuebench.pilot.flight_generation import generate_flights

    return shared_folder(tmp_path_factory, "wright_flyer_flights",
                         lambda folder: generate_flights(folder, seed=0, progress=False))


def flight_subset(flight_dir: Path, names, folder: Path) -> Path:
    """``folder`` with copies of the flights ``names`` of ``flight_dir``: the files that
    ``generate_flights(folder, maneuvers=names)`` writes (each maneuver has its own
    turbulence seed, so a subset flies the same)."""
    folder.mkdir(parents=True, exist_ok=True)
    for name in names:
        shutil.copy(flight_dir / f"{name}.csv", folder / f"{name}.csv")
    return folder


@pytest.fixture(scope="session")
def wright_flyer_trajectories(wright_flyer_flight_dir):
    """The five flights through the default washout, by maneuver name."""
    from cuebench.pilot.flight_file import read_flight_file
    from cuebench.washout.flight_trajectory import trajectory_from_flight

    return {path.stem: trajectory_from_flight(read_flight_file(path))
            for path in sorted(wright_flyer_flight_dir.glob("*.csv"))}


@dataclass(frozen=True)
class QuickDesign:
    """``cuebench design --quick`` of the Wright Flyer: its exit status and its folder."""

    status: int
    out: Path


@pytest.fixture(scope="session")
def quick_design(tmp_path_factory) -> QuickDesign:
    """The Wright Flyer quick design, once per run (read-only: rerun on a copy)."""
    from cuebench.bench.design.cli import main

    def design(folder: Path) -> None:
        status = main(["design", "--quick", "-o", str(folder / "design"), "--quiet"])
        (folder / "status").write_text(str(status))

    folder = shared_folder(tmp_path_factory, "quick_design", design)
    return QuickDesign(int((folder / "status").read_text()), folder / "design")


CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]


def render_report(index, screenshot=None, width=1280, height=800):
    """Open a report page in headless Chromium (Debian's, at :data:`CHROMIUM`) and measure it.

    Returns a dict: ``window`` (width, height), ``verdict_box`` (the verdict banner's
    bounding box, or None), ``verdict_text``, ``tables`` (each table's right edge and
    width [px]), ``images`` (each image's src and natural width: 0 when it did not load).
    """
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": width, "height": height})
            page.goto(index.resolve().as_uri(), wait_until="load")
            if screenshot is not None:
                page.screenshot(path=str(screenshot))
            banner = page.query_selector("#verdict")
            verdict_box = banner.bounding_box() if banner else None
            verdict_text = banner.inner_text() if banner else ""
            # Every table counts, also those in collapsed <details>.
            page.evaluate("() => document.querySelectorAll('details').forEach(d => d.open = true)")
            measured = page.evaluate(
                """() => ({
                    tables: Array.from(document.querySelectorAll('table')).map(t => {
                        const box = t.getBoundingClientRect();
                        return {right: box.right, width: box.width};
                    }),
                    images: Array.from(document.images).map(i => ({
                        src: i.getAttribute('src'), complete: i.complete,
                        natural_width: i.naturalWidth})),
                    scroll_width: document.documentElement.scrollWidth,
                })"""
            )
            measured["window"] = (width, height)
            measured["verdict_box"] = verdict_box
            measured["verdict_text"] = verdict_text
        finally:
            browser.close()
    return measured


def assert_readable(measured):
    """The verdict in the first screen, no table wider than the window, every image loaded."""
    width, height = measured["window"]
    box = measured["verdict_box"]
    assert box is not None and box["y"] >= 0 and box["y"] + box["height"] <= height, box
    assert measured["verdict_text"].startswith("Verdict: ")
    assert measured["tables"]
    for table in measured["tables"]:
        assert table["right"] <= width and table["width"] <= width, table
    assert measured["scroll_width"] <= width
    assert measured["images"]
    for image in measured["images"]:
        assert image["complete"] and image["natural_width"] > 0, image


def synthetic_results(directory):
    """:func:`synthetic_mapping` as typed results (``bench.design.results.DesignResults``)."""
    from cuebench.bench.design.results import DesignResults

    return DesignResults.from_json(synthetic_mapping(directory))


def synthetic_mapping(directory):
    """A design's ``results.json`` mapping at full size (``bench.design.results``), with its
    files in ``directory``: 5 verification runs (one correlation 0.931 against 0.95), the
    72-run fault campaign (9/36 guarded pass, 36/36 unguarded flagged, 22 columns), the
    feedback step and three figures."""
    from pathlib import Path

    import matplotlib.pyplot as plt
    from cuebench.bench.design.results import SCHEMA_VERSION

    directory = Path(directory)
    figures = []
    for group, name in (("pilot", "fig9"), ("omct", "omct_filter"), ("hexapod", "fig13")):
        path = directory / "figures" / f"{name}.png"
        path.parent.mkdir(parents=True, exist_ok=True)
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot([0, 1], [0, 1])
        fig.savefig(path)
        plt.close(fig)
        figures.append({"group": group, "title": name, "path": f"figures/{name}.png",
                        "caption": "test figure"})
    stages = ["pilot", "washout", "flights", "trajectories", "envelope", "hexapod",
              "verification", "faults", "feedback"]

    def verification_row(flight, correlation):
        checks = {
            "forces_within_rating": {"passed": True, "value": 2100.0, "limit": 4000.0,
                                     "unit": "N"},
            "legs_within_stroke": {"passed": True, "value": [0.62, 0.72], "limit": [0.6, 0.8],
                                   "unit": "m"},
            "leg_velocity_within_rating": {"passed": True, "value": 0.1, "limit": 0.5,
                                           "unit": "m/s"},
            "leg_tracking": {"passed": True, "value": 0.003, "limit": 0.005, "unit": "m"},
            "constraint_violation": {"passed": True, "value": 5e-5, "limit": 1e-4, "unit": "m"},
            "specific_force_correlation": {"passed": correlation >= 0.95, "value": correlation,
                                           "limit": 0.95, "unit": "1"},
            "no_warnings": {"passed": True, "value": {}, "limit": {}, "unit": "count"},
            "finite": {"passed": True, "value": True, "limit": True, "unit": "bool"},
        }
        return {"flight": flight, "trajectory_scale": 1.0,
                "passed": all(c["passed"] for c in checks.values()), "duration_s": 20.0,
                "peak_leg_force_n": 2100.0, "peak_leg_tracking_error_m": 0.003,
                "constraint_violation_m": 5e-5, "specific_force_correlation": correlation,
                "failed_checks": [k for k, c in checks.items() if not c["passed"]],
                "predicted_specific_force_correlation": correlation,
                "checks": checks}

    faults = []
    for kind in ("runaway", "valve-0", "loss-of-pressure"):
        for leg in range(6):
            for phase in ("fast", "far"):
                for guarded in (True, False):
                    passed = (leg < 3 and phase == "fast") if guarded else True
                    verdict = ("pass" if passed else "FAIL") if guarded else "flagged"
                    name = f"{kind}-leg{leg}+-{phase}-{'safe' if guarded else 'unguarded'}"
                    faults.append({
                        "scenario": name, "passed": passed, "fault_type": kind, "leg": leg,
                        "trajectory_scale": 1.0, "verdict": verdict,
                        "trajectory": "straight_turbulence",
                        "failed_checks": "" if passed else "head_acceleration, cushion_force",
                        "phase": phase, "safety_enabled": guarded, "manifest_s": 0.4,
                        "detected_s": 0.426 if guarded else None,
                        "detection_latency_s": 0.026 if guarded else None,
                        "monitor": "velocity_tracking" if guarded else None,
                        "isolated_leg": leg if guarded else None,
                        "safe_state": ("hold" if kind == "valve-0" else "park") if guarded
                        else None,
                        "peak_servo_force_n": 4000.0, "peak_cushion_force_n": 12345.678,
                        "peak_base_reaction_n": 4895.88, "peak_platform_reaction_n": 4808.49,
                        "peak_head_acceleration_m_s2": 3.83,
                        "peak_uncommanded_motion_m": 0.00405,
                        "min_leg_length_m": 0.6122, "max_leg_length_m": 0.6945, "error": None})
    weights = {"W_C_att": 0.994, "W_C_rate": 0.0, "W_SCC": 0.537}
    feedback_rows = [
        {"axis": axis, "task": task, "holds": True, "weights": weights,
         "reference_crossover_rad_s": 3.5, "reference_phase_margin_deg": 35.0,
         "bench_crossover_rad_s": 3.9, "bench_phase_margin_deg": 25.6,
         "bench_closed_loop_stable": True, "readapted_crossover_rad_s": 3.4,
         "readapted_phase_margin_deg": 28.4, "readapted_weights": weights}
        for axis in ("pitch", "roll") for task in ("disturbance", "maneuver")]
    limiting = {"bound": "stroke", "leg": 2, "direction": {}, "pose": {}}
    return {
        "schema_version": SCHEMA_VERSION,
        "title": "cuebench design: synthetic",
        "aircraft": "synthetic",
        "stages": [{"name": n, "status": "computed", "seconds": 1.0, "detail": "ok"}
                   for n in stages],
        "figures": figures,
        "pilot": {"table1": [{
            "axis": "pitch", "task": "disturbance", "feedback": "visual-motion",
            "weights": weights, "std_error_deg": 3.0, "crossover_rad_s": 3.6,
            "phase_margin_deg": 41.5, "closed_loop_stable": True, "std_control": 0.2,
            "cost": 0.01, "sensitivity_peak": 2.0, "paper": None}]},
        "hexapod": {"baseline_objective": 0.9, "optimised_objective": 1.02,
                    "improvement_percent": 13.3, "paper_baseline_objective": 0.82,
                    "paper_optimised_objective": 1.13, "stroke_m": 0.2,
                    "baseline_limiting": limiting, "optimised_limiting": limiting,
                    "warnings": []},
        "verification": {"runs": [verification_row(f"flight_{i}", 0.931 if i == 2 else 0.97)
                                  for i in range(5)]},
        "faults": {"scenarios": faults},
        "feedback": {"holds": True, "iterations_run": 1, "verdict": "holds",
                     "phase_margin_tolerance_deg": 10.0, "crossover_tolerance": 0.15,
                     "iterations": [{"holds": True, "rows": feedback_rows, "omct": {},
                                     "washout": {"maneuver": "synthetic"}}]},
    }


@pytest.fixture(scope="session")
def bench_multisine():
    """``name → (geometry, physics, runs)``: the six multisine runs of a shipped geometry on
    the bench (:func:`bench.motion_response.multisine_runs`), run once per session."""
    from cuebench.bench.motion_response import multisine_runs
    from cuebench.bench.physics import BenchPhysics
    from cuebench.models.geometry import load_geometry, resolve_geometry_path

    cache: dict[str, tuple] = {}

    def runs(name: str | None = None):
        path = resolve_geometry_path(name)
        if path not in cache:
            geometry = load_geometry(path)
            physics = BenchPhysics(geometry)
            cache[path] = (geometry, physics, multisine_runs(geometry, physics))
        return cache[path]

    return runs
