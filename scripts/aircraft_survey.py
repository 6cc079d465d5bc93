"""A survey of JSBSim's library: ``cuebench aircraft from-jsbsim`` on every fixed-wing aircraft.

Each aircraft runs in its own process, one at a time at ``nice`` 19 (JSBSim is CPU
heavy, and a crash of JSBSim, such as a segmentation fault, is then one aircraft's
reported failure), with the from-jsbsim defaults and ``--altitude``. Each row is kept in
``OUT/rows/<aircraft>.json`` as soon as it is done, so an interrupted survey resumes
where it stopped (``--redo`` runs the named aircraft again). After every aircraft the
survey rewrites ``OUT/survey.md`` (a Markdown table: trim speed and throttle, mode
match, simulator class, warnings, exit status with the reason, CPU time) and
``OUT/survey.json`` (the same rows, and for every aircraft that works the inputs of its
maneuver scaling, for the test suite's cached check: ``tests/data/aircraft_survey.json``).
``--store DIR`` copies the generated files of every aircraft that works (aircraft,
maneuvers and design TOML) to ``DIR/<aircraft>/`` and the table's JSON to
``DIR/../aircraft_survey.json``: the suite checks them without JSBSim
(``tests/data/survey``). ``--quick-designs N`` also runs ``cuebench design --quick``
on the generated files of N aircraft, spread over the categories, and adds its exit
status.

Examples
--------
``python scripts/aircraft_survey.py -o out/survey --store tests/data/survey``
``python scripts/aircraft_survey.py -o out/survey --only Camel SGS --redo``
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import signal
import subprocess
import sys
from pathlib import Path

from cuebench.pilot.atomic_write import atomic_write_text
from cuebench.pilot.jsbsim_aircraft import NOT_FIXED_WING, fixed_wing_aircraft

_TRIM = re.compile(r"trim (?P<v>[\d.]+) m/s at [\d.]+ m, throttle (?P<throttle>[\d.]+)")
_CLASS = re.compile(r"category (?P<category>\w+) \((?P<mass>\d+) kg\): simulator class "
                    r"(?P<simulator>\w+)")
_MODE = re.compile(r"^\s+(pitch|roll)\s.*\|\s*(?P<difference>[\d.]+)%$")
#: Order of the categories when the quick designs are spread over them.
_CATEGORIES = ("transport", "general_aviation", "light")


def _cuebench() -> str:
    return str(Path(sys.executable).with_name("cuebench"))


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


#: CPU time one aircraft may take [s]; past it the process is stopped (a failure).
CPU_LIMIT_S = 300


def _run(argv: list[str], log: Path, cpu_limit_s: int = CPU_LIMIT_S
         ) -> tuple[int, str, str, float]:
    """Run ``argv`` at nice 19 within ``cpu_limit_s``; its exit status, output and CPU
    time [s]."""
    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_CPU, (cpu_limit_s, cpu_limit_s + 5))

    start = _children_cpu_s()
    process = subprocess.run(["nice", "-n", "19", *argv], capture_output=True, text=True,
                             check=False, preexec_fn=limit)
    log.parent.mkdir(parents=True, exist_ok=True)
    log.write_text(f"$ {' '.join(argv)}\n{process.stdout}\n--- stderr\n{process.stderr}",
                   "utf-8")
    status = process.returncode
    if status < 0:  # killed by a signal: the shell's 128 + N
        status = 128 - status
    return status, process.stdout, process.stderr, _children_cpu_s() - start


def _crash(status: int) -> str:
    """The reason of a process that a signal ended (exit status 128 + N), or ''."""
    if status <= 128:
        return ""
    if status - 128 in (signal.SIGXCPU, signal.SIGKILL):
        return f"stopped: more than the survey's {CPU_LIMIT_S} s of CPU (exit {status})"
    try:
        name = signal.Signals(status - 128).name
    except ValueError:
        name = f"signal {status - 128}"
    return f"JSBSim crashed ({name}, exit {status}) while loading or flying the aircraft"


def _last_error(stderr: str) -> str:
    lines = [line for line in stderr.splitlines() if line.startswith("cuebench: error")]
    if lines:
        return lines[-1].removeprefix("cuebench: error: ")
    tail = [line for line in stderr.splitlines() if line.strip()]
    return tail[-1] if tail else ""


def survey_one(model: str, out: Path, altitude_m: float | None) -> dict:
    """``from-jsbsim`` on ``model``: one row of the table."""
    folder = out / model
    status, stdout, stderr, seconds = _run(
        [_cuebench(), "aircraft", "from-jsbsim", model, "-o", str(folder),
         *([] if altitude_m is None else ["--altitude", f"{altitude_m:g}"])],
        out / "logs" / f"{model}.log")
    row = {"aircraft": model, "status": status, "cpu_s": round(seconds, 1),
           "warnings": [line.removeprefix("cuebench: warning: ")
                        for line in stderr.splitlines() if line.startswith("cuebench: warning")],
           "reason": "" if status == 0 else (_crash(status) or _last_error(stderr))}
    trim, klass = _TRIM.search(stdout), _CLASS.search(stdout)
    if trim:
        row.update(airspeed_m_s=float(trim["v"]), throttle=float(trim["throttle"]))
    if klass:
        row.update(category=klass["category"], mass_kg=int(klass["mass"]),
                   simulator=klass["simulator"])
    differences = [float(m["difference"]) for line in stdout.splitlines()
                   if (m := _MODE.match(line))]
    if differences:
        row["worst_mode_difference_percent"] = max(differences)
    if status == 0:
        row["validation"] = _validate(folder, model)
        row["scaling_inputs"] = _scaling_inputs(folder, model)
    return row


def _scaling_inputs(folder: Path, model: str) -> dict:
    """What :func:`pilot.maneuver_scaling.scaled_maneuvers` took, read from the files."""
    from cuebench.pilot.aircraft import load_aircraft
    from cuebench.pilot.maneuvers import load_maneuvers

    aircraft = load_aircraft(folder / f"{model}.toml")
    setup = load_maneuvers(folder / f"{model}_maneuvers.toml").setup
    maneuvers = load_maneuvers(folder / f"{model}_maneuvers.toml").maneuvers
    return {"airspeed_m_s": setup.trim_guess[0], "alpha_rad": setup.trim_guess[1],
            "pitch_command_norm": setup.trim_guess[2], "throttle_norm": setup.throttle_cmd_norm,
            "altitude_m": maneuvers[0].altitude_m,
            "pitch_numerator": list(aircraft.pitch_numerator),
            "pitch_denominator": list(aircraft.pitch_denominator),
            "pitch_nose_up_sign": setup.pitch_nose_up_sign,
            "roll_right_sign": setup.roll_right_sign,
            "ranges": {"pitch": setup.pitch_surface_range_rad,
                       "roll": setup.roll_surface_range_rad},
            "climb_rate_limits_m_s": list(setup.climb_rate_limits_m_s),
            "load_factor_limits": list(setup.load_factor_limits)}


def _validate(folder: Path, model: str) -> str:
    """The generated files read back through their own validators (design config included)."""
    from cuebench.bench.design.config import load_design_config
    from cuebench.pilot.validation import InputError

    try:
        load_design_config(folder / f"{model}_design.toml")
    except InputError as err:
        return f"fails: {err}"
    return "passes"


def quick_design(row: dict, out: Path) -> dict:
    """``cuebench design --quick`` on one surveyed aircraft's files."""
    model = row["aircraft"]
    status, _, stderr, seconds = _run(
        [_cuebench(), "design", "--quick", "--quiet", "--config",
         str(out / model / f"{model}_design.toml"), "-o", str(out / "designs" / model)],
        out / "logs" / f"{model}_design.log")
    return {"design_status": status, "design_cpu_s": round(seconds, 1),
            "design_reason": (_crash(status) or _last_error(stderr)) if status else "",
            "design_traceback": "Traceback" in stderr}


def _spread(rows: list[dict], count: int) -> list[dict]:
    """Up to ``count`` working aircraft, taken in turn from each category."""
    by_category = {c: [r for r in rows if r["status"] == 0 and r.get("category") == c]
                   for c in _CATEGORIES}
    chosen: list[dict] = []
    while len(chosen) < count and any(by_category.values()):
        for category in _CATEGORIES:
            if by_category[category] and len(chosen) < count:
                chosen.append(by_category[category].pop(0))
    return chosen


def _table(rows: list[dict]) -> str:
    head = ("| aircraft | exit | trim m/s | throttle | worst mode diff | category | simulator "
            "| warnings | CPU s | quick design | reason |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|\n")
    lines = []
    for r in rows:
        design = "" if "design_status" not in r else (
            f"{r['design_status']}" + (" (traceback)" if r["design_traceback"] else ""))
        reason = r["reason"] or r.get("design_reason", "")
        lines.append(
            f"| {r['aircraft']} | {r['status']} | {r.get('airspeed_m_s', '')} | "
            f"{r.get('throttle', '')} | "
            + (f"{r['worst_mode_difference_percent']:.2f} %" if
               "worst_mode_difference_percent" in r else "")
            + f" | {r.get('category', '')} | {r.get('simulator', '')} | {len(r['warnings'])} "
            f"| {r.get('cpu_s', '')} | {design} | {reason.replace('|', '/')} |")
    works = sum(r["status"] == 0 and r.get("validation") == "passes" for r in rows)
    summary = (f"\n{works} of {len(rows)} surveyed fixed-wing aircraft work "
               f"({100.0 * works / len(rows):.0f} %; the library has "
               f"{len(fixed_wing_aircraft())}). Not fixed-wing, not surveyed: "
               + ", ".join(f"{k} ({v})" for k, v in NOT_FIXED_WING.items()) + ".\n")
    return head + "\n".join(lines) + "\n" + summary


def _write(rows: list[dict], out: Path) -> None:
    atomic_write_text(out / "survey.json", json.dumps(rows, indent=1) + "\n")
    atomic_write_text(out / "survey.md", _table(rows))


def _row(model: str, out: Path, altitude_m: float | None, redo: bool) -> dict:
    """The kept row of ``model``, or a new one (kept at once)."""
    kept = out / "rows" / f"{model}.json"
    if kept.exists() and not redo:
        return json.loads(kept.read_text("utf-8"))
    row = survey_one(model, out, altitude_m)
    kept.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(kept, json.dumps(row, indent=1) + "\n")
    return row


def _store(rows: list[dict], out: Path, store: Path) -> None:
    """The generated files of the aircraft that work, and the rows, for the test suite."""
    for row in rows:
        if row["status"] == 0 and row.get("validation") == "passes":
            model = row["aircraft"]
            (store / model).mkdir(parents=True, exist_ok=True)
            for name in (f"{model}.toml", f"{model}_maneuvers.toml", f"{model}_design.toml"):
                text = (out / model / name).read_text("utf-8")  # its comments name the folder
                atomic_write_text(store / model / name,
                                  text.replace(str(out / model), str(store / model)))
    atomic_write_text(store.parent / "aircraft_survey.json", json.dumps(rows, indent=1) + "\n")


def _kept(library: list[str], out: Path, done: dict[str, dict]) -> list[dict]:
    """The rows so far, in the library's order: this run's and those kept before."""
    rows = []
    for model in library:
        kept = out / "rows" / f"{model}.json"
        if model in done:
            rows.append(done[model])
        elif kept.exists():
            rows.append(json.loads(kept.read_text("utf-8")))
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--out", type=Path, default=Path("out/survey"))
    parser.add_argument("--altitude", type=float, default=None,
                        help="trim height [m] (default: from-jsbsim's)")
    parser.add_argument("--only", nargs="*", default=None,
                        help="these aircraft only, in this order")
    parser.add_argument("--redo", action="store_true", help="run kept aircraft again")
    parser.add_argument("--quick-designs", type=int, default=0, metavar="N")
    parser.add_argument("--store", type=Path, default=None, metavar="DIR",
                        help="copy the working aircraft's files here (tests/data/survey)")
    args = parser.parse_args(argv)
    library = fixed_wing_aircraft()
    unknown = sorted(set(args.only or ()) - set(library))
    if unknown:
        parser.error(f"not a fixed-wing aircraft of JSBSim's library: {', '.join(unknown)}")
    os.makedirs(args.out, exist_ok=True)
    done: dict[str, dict] = {}
    for model in args.only or library:  # in the order given
        done[model] = _row(model, args.out, args.altitude, args.redo)
        print(f"{model}: exit {done[model]['status']} {done[model]['reason']}", flush=True)
        _write(_kept(library, args.out, done), args.out)
    rows = _kept(library, args.out, done)
    for row in _spread(rows, args.quick_designs):
        if "design_status" not in row:
            row.update(quick_design(row, args.out))
            kept = args.out / "rows" / f"{row['aircraft']}.json"
            atomic_write_text(kept, json.dumps(row, indent=1) + "\n")
            _write(rows, args.out)
    _write(rows, args.out)
    if args.store is not None:
        _store(rows, args.out, args.store)
    print(_table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
