"""The integrated motion-cueing design of paper Fig. 1, stage by stage.

Stages, in the order of Fig. 1, each calling the stage library that owns it:

1. ``pilot``: adapt Hosman's pilot model to the aircraft (Table 1, real-flight
   rows; Figs 9, 10);
2. ``washout``: tune the washout in the pilot–simulated-aircraft loop and re-adapt
   the pilot (Table 1, simulator rows; Figs 10, 11); OMCT of the filter alone;
3. ``flights``: fly JSBSim with the adapted pilot model (flight files);
4. ``trajectories``: the flight files through the tuned washout;
5. ``envelope``: the hyperellipsoid of the trajectories (Table 2, Fig. 12);
6. ``hexapod``: optimise the attachment points to the envelope (Fig. 13);
7. ``verification`` and ``faults``: the MuJoCo bench runs and the fault campaign;
8. ``feedback``: Fig. 1's feedback step: the OMCT through the whole chain
   (washout, kinematics, actuators, platform) measured on the bench goes back
   into the pilot-loop analysis as the cueing system's frequency response;
   where the pilot's behaviour does not hold, the washout is re-tuned with the
   measured motion system in the loop and the check repeats.

Each stage runs through :class:`bench.stage_cache.StageCache`, keyed by its
configuration slice and the digests of its upstream results, so a rerun with
one setting changed recomputes only what depends on it. A stage whose library
is missing is reported as "not available" (and so is everything downstream); a
stage that raises is reported as "failed" with its error, and the report is
still written.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bench.design_config import DesignConfig
from bench.report import NOT_AVAILABLE, write_report
from bench.stage_cache import StageCache, StageResult
from pilot.parameter_files import parameters_to_mapping
from pilot.progress import Progress
from pilot.validation import InputError

__all__ = ["STAGE_NAMES", "StageUnavailable", "run_design"]


class StageUnavailable(Exception):
    """A stage cannot run because a library it needs is not there (yet)."""


@dataclass(frozen=True)
class _Context:
    """What a stage's computation gets: the configuration, upstream results, progress."""

    config: DesignConfig
    upstream: Mapping[str, StageResult]
    progress: bool

    def progress_bar(self, label: str, total: int) -> Progress:
        return Progress(f"design: {label}", total, enabled=self.progress)


@dataclass(frozen=True)
class _Stage:
    name: str
    upstream: tuple[str, ...]
    inputs: Callable[[DesignConfig], Any]
    compute: Callable[[_Context, Path], dict[str, Any]]


def _sections(*names: str) -> Callable[[DesignConfig], dict[str, Any]]:
    """Config slice: the named top-level sections as plain mappings."""

    def inputs(config: DesignConfig) -> dict[str, Any]:
        return {name: parameters_to_mapping(getattr(config, name)) for name in names}

    return inputs


def _figure(group: str, title: str, path: str, caption: str = "") -> dict[str, str]:
    return {"group": group, "title": title, "path": path, "caption": caption}


# --------------------------------------------------------------------------------------
# Stages. Each compute function writes its files into ``directory`` and returns a JSON
# summary with ``report`` (sections of the results mapping) and ``figures`` (paths
# relative to ``directory``).
# --------------------------------------------------------------------------------------


def _paper_row(config: DesignConfig, axis: str, task: str, feedback: str) -> dict | None:
    """The paper's Table 1 row, for the Wright Flyer only."""
    if config.aircraft.name != "wright_flyer":
        return None
    from pilot.paper_table import paper_row

    return paper_row(axis, task, feedback).to_dict()


def _conditions() -> list[tuple[str, str]]:
    from pilot.aircraft import AXES, TASKS

    return [(axis, task) for task in TASKS for axis in AXES]


def _pilot_stage(context: _Context, directory: Path) -> dict[str, Any]:
    """Stage 1: adapt the weights to the real aircraft (Table 1 real-flight rows)."""
    from pilot.adaptation import FEEDBACK_CONDITIONS, adapt_weights

    config = context.config
    conditions = [(a, t, f) for a, t in _conditions() for f in FEEDBACK_CONDITIONS]
    bar = context.progress_bar("pilot adaptation", len(conditions))
    rows = []
    for axis, task, feedback in conditions:
        adaptation = adapt_weights(config.aircraft, axis, task, feedback)
        rows.append({**adaptation.to_dict(), "paper": _paper_row(config, axis, task, feedback)})
        bar.advance(f"{axis} {task} {feedback}")
    (directory / "adapted_weights.json").write_text(json.dumps(rows, indent=1), "utf-8")
    return {"detail": f"{len(rows)} adaptations", "report": {"table1": rows}, "figures": []}


STAGES: tuple[_Stage, ...] = (
    _Stage("pilot", (), _sections("aircraft"), _pilot_stage),
)
STAGE_NAMES: tuple[str, ...] = tuple(stage.name for stage in STAGES)


# --------------------------------------------------------------------------------------
# Orchestration
# --------------------------------------------------------------------------------------


def _publish(source: Path, target: Path) -> None:
    """Put a stage file into the report directory (hard link if possible)."""
    target.parent.mkdir(parents=True, exist_ok=True)
    target.unlink(missing_ok=True)
    try:
        os.link(source, target)
    except OSError:
        shutil.copyfile(source, target)


def _assemble(
    config: DesignConfig,
    out: Path,
    stage_rows: list[dict[str, Any]],
    done: Mapping[str, StageResult],
) -> dict[str, Any]:
    results: dict[str, Any] = {
        "title": f"cuebench design: {config.name}",
        "aircraft": config.aircraft.name,
        "stages": stage_rows,
        "figures": [],
        "config": parameters_to_mapping(config),
    }
    for name, result in done.items():
        for figure in result.data.get("figures", []):
            relative = f"figures/{name}/{figure['path']}"
            _publish(result.path(figure["path"]), out / relative)
            results["figures"].append({**figure, "path": relative})
        for section, value in result.data.get("report", {}).items():
            if isinstance(value, list):
                rows = []
                for row in value:
                    if isinstance(row, Mapping) and row.get("rrd"):
                        relative = f"rrd/{name}/{row['rrd']}"
                        _publish(result.path(row["rrd"]), out / relative)
                        row = {**row, "rrd": relative}
                    rows.append(row)
                results.setdefault(section, []).extend(rows)
            else:
                results[section] = value
    return results


def run_design(
    config: DesignConfig,
    out_dir: str | os.PathLike[str],
    *,
    use_cache: bool = True,
    progress: bool = True,
    stages: tuple[_Stage, ...] | None = None,
) -> dict[str, Any]:
    """Run the integrated design and write ``index.html`` and ``results.json``.

    Parameters
    ----------
    config : DesignConfig
    out_dir : path
        Output directory; the stage cache is ``out_dir/.cache``.
    use_cache : bool
        False recomputes every stage.
    progress : bool
        Progress lines on stderr.

    Returns
    -------
    dict
        The results mapping written to ``results.json`` (layout: :mod:`bench.report`).
    """
    out = Path(out_dir)
    cache = StageCache(out / ".cache", enabled=use_cache)
    stages = STAGES if stages is None else stages
    overall = Progress("design", len(stages), enabled=progress)
    done: dict[str, StageResult] = {}
    rows: list[dict[str, Any]] = []
    for stage in stages:
        missing = [name for name in stage.upstream if name not in done]
        row: dict[str, Any] = {"name": stage.name, "status": NOT_AVAILABLE, "seconds": None}
        if missing:
            row["detail"] = f"needs {', '.join(missing)}"
        else:
            upstream = {name: done[name] for name in stage.upstream}
            context = _Context(config, upstream, progress)
            start = time.perf_counter()
            try:
                result = cache.run(
                    stage.name,
                    stage.inputs(config),
                    lambda directory, stage=stage, context=context: stage.compute(
                        context, directory
                    ),
                    upstream=upstream,
                )
            except StageUnavailable as err:
                row["detail"] = str(err)
            except InputError:
                raise
            except Exception as err:  # a stage's bug must not lose the others' results
                row.update(status="failed", detail=f"{type(err).__name__}: {err}")
                log = out / "errors.log"
                log.parent.mkdir(parents=True, exist_ok=True)
                with log.open("a", encoding="utf-8") as stream:
                    stream.write(f"--- stage {stage.name}\n{traceback.format_exc()}\n")
                print(f"cuebench design: stage {stage.name} failed: {err}", file=sys.stderr)
            else:
                done[stage.name] = result
                row.update(
                    status="cached" if result.cached else "computed",
                    seconds=round(result.seconds, 3),
                    wall_seconds=round(time.perf_counter() - start, 3),
                    detail=result.data.get("detail", ""),
                )
        rows.append(row)
        overall.advance(f"{stage.name}: {row['status']}")
    results = _assemble(config, out, rows, done)
    write_report(results, out)
    return results
