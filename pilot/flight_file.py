"""Flight files: the aircraft motion that drives the washout (paper: Fig. 12 input).

Format
------
A flight file is a UTF-8 CSV file ``F.csv`` with one header line and one row
per sample, plus an optional sidecar ``F.json`` with the metadata.

Required columns (any order; further columns are kept in
:attr:`FlightRecord.extra`):

========  =======  ============================================================
column    unit     meaning
========  =======  ============================================================
``t``     s        time, strictly increasing, constant sample interval
``f_x``   m/s²     specific force at the pilot station, aviation body axes
``f_y``   m/s²     (x forward, y right, z down; at rest, level: (0, 0, −9.81))
``f_z``   m/s²
``p``     rad/s    body angular rates (roll, pitch, yaw)
``q``     rad/s
``r``     rad/s
``phi``   rad      Euler angles 3-2-1: roll, pitch, yaw (heading)
``theta`` rad
``psi``   rad
========  =======  ============================================================

Lines that start with ``#`` before the header are comments; blank lines are
ignored. The sidecar JSON is an object with (all optional for imported
files): ``aircraft``, ``maneuver``, ``sample_rate_hz``, ``seed``, ``units``
(column → unit string; if given, the required columns must carry the units
above) and anything else the producer wants to record.

Validation (:func:`read_flight_file`)
-------------------------------------
Every problem raises :class:`FlightFileError` naming the file and the first
bad line (1-based, as an editor shows it): unreadable or empty file, missing
or duplicate columns, a row with the wrong number of fields, a field that is
not a finite number, time not strictly increasing, a sample interval that
differs from the first one by more than 1 % (the sample rate must be
constant), fewer than two samples, and values outside a plausible range,
which is how wrong units are detected:

- |p|, |q|, |r| > 10 rad/s (573 °/s): degrees per second where rad/s are expected;
- |φ| > π, |θ| > π/2, |ψ| > 2π: degrees where radians are expected;
- |f| > 100 m/s² on a sample, or a median |f| outside [2, 25] m/s²
  (ft/s² give ≈ 32, g units ≈ 1 in level flight);
- φ, θ that disagree with the specific force (:func:`attitude_misfit_deg` > 45°): the
  attitude's gravity direction must match the specific force on the median sample, which
  angles in degrees fail even in calm flight, where every value is within the ranges
  above (the message says whether reading them as degrees would agree).

:func:`write_flight_file` writes the CSV and its sidecar atomically: both
files are complete, or neither is touched.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from cuebench.pilot.atomic_write import atomic_path
from cuebench.pilot.validation import InputError

__all__ = [
    "FLIGHT_COLUMNS",
    "FLIGHT_UNITS",
    "MAX_ANGULAR_RATE_RAD_S",
    "MAX_SPECIFIC_FORCE_M_S2",
    "FlightFileError",
    "FlightRecord",
    "attitude_misfit_deg",
    "flight_file_paths",
    "read_flight_file",
    "write_flight_file",
]

#: Required columns, in the order they are written.
FLIGHT_COLUMNS: tuple[str, ...] = ("t", "f_x", "f_y", "f_z", "p", "q", "r", "phi", "theta", "psi")
#: SI unit of each required column.
FLIGHT_UNITS: dict[str, str] = {
    "t": "s",
    **dict.fromkeys(("f_x", "f_y", "f_z"), "m/s^2"),
    **dict.fromkeys(("p", "q", "r"), "rad/s"),
    **dict.fromkeys(("phi", "theta", "psi"), "rad"),
}

#: Largest |specific force| [m/s²] and |angular rate| [rad/s] a flight record holds: beyond
#: them a file is taken for one in other units, and a flight for a departure.
MAX_SPECIFIC_FORCE_M_S2 = 100.0
MAX_ANGULAR_RATE_RAD_S = 10.0
#: Largest plausible |value| of a column, with what exceeding it suggests.
_LIMITS: dict[str, tuple[float, str]] = {
    **dict.fromkeys(("p", "q", "r"),
                    (MAX_ANGULAR_RATE_RAD_S, "degrees/s where rad/s are expected?")),
    "phi": (math.pi, "degrees where radians are expected?"),
    "theta": (math.pi / 2, "degrees where radians are expected?"),
    "psi": (2 * math.pi, "degrees where radians are expected?"),
    **dict.fromkeys(("f_x", "f_y", "f_z"),
                    (MAX_SPECIFIC_FORCE_M_S2, "ft/s^2 where m/s^2 are expected?")),
}
_MEDIAN_SPECIFIC_FORCE_M_S2 = (2.0, 25.0)
#: Largest plausible median angle between the specific force and −gravity of φ, θ [deg].
_ATTITUDE_MISFIT_DEG = 45.0
_SAMPLE_INTERVAL_RTOL = 0.01


class FlightFileError(InputError):
    """A flight file (or flight record) that is not valid; names the file and line."""


@dataclass(frozen=True, eq=False)
class FlightRecord:
    """One flight: the aircraft motion at the pilot station, sampled at a constant rate.

    Attributes
    ----------
    t_s : ndarray (N,)
        Time [s], strictly increasing, constant interval.
    specific_force_body : ndarray (N, 3)
        Specific force at the pilot station in aviation body axes [m/s²].
    angular_rate_body : ndarray (N, 3)
        Body angular rates p, q, r [rad/s].
    attitude : ndarray (N, 3)
        Euler angles φ, θ, ψ (3-2-1) [rad].
    metadata : dict
        ``aircraft``, ``maneuver``, ``sample_rate_hz``, ``seed``, ``units``
        and whatever else the producer recorded.
    extra : dict of str to ndarray (N,)
        Further columns of the file (e.g. altitude, controls), as written.
    """

    t_s: np.ndarray
    specific_force_body: np.ndarray
    angular_rate_body: np.ndarray
    attitude: np.ndarray
    metadata: dict[str, Any] = field(default_factory=dict)
    extra: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        columns = _record_columns(self)
        _validate_columns(columns, "flight record", lambda i: f"sample {i}")

    @property
    def sample_rate_hz(self) -> float:
        """Samples per second [Hz]."""
        return float((len(self.t_s) - 1) / (self.t_s[-1] - self.t_s[0]))

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample [s]."""
        return float(self.t_s[-1] - self.t_s[0])


def _record_columns(record: FlightRecord) -> dict[str, np.ndarray]:
    """Return the record's data as named columns, checking the array shapes."""
    t = np.asarray(record.t_s, dtype=float)
    if t.ndim != 1:
        raise FlightFileError(f"flight record: t_s must have shape (N,) (got {t.shape})")
    columns = {"t": t}
    for name, keys in (
        ("specific_force_body", ("f_x", "f_y", "f_z")),
        ("angular_rate_body", ("p", "q", "r")),
        ("attitude", ("phi", "theta", "psi")),
    ):
        values = np.asarray(getattr(record, name), dtype=float)
        if values.shape != (len(t), 3):
            raise FlightFileError(
                f"flight record: {name} must have shape ({len(t)}, 3) (got {values.shape})"
            )
        columns.update(zip(keys, values.T, strict=True))
    for name, values in record.extra.items():
        if name in FLIGHT_COLUMNS or not name or "," in name:
            raise FlightFileError(f"flight record: invalid extra column name {name!r}")
        values = np.asarray(values, dtype=float)
        if values.shape != t.shape:
            raise FlightFileError(f"flight record: extra column {name!r} must have shape (N,)")
        columns[name] = values
    return columns


def _validate_columns(
    columns: Mapping[str, np.ndarray], source: str, where: Callable[[int], str]
) -> None:
    """Check finite values, time, sample rate and unit ranges; ``where(i)`` names row i."""
    n = len(columns["t"])
    if n < 2:
        raise FlightFileError(f"{source}: needs at least 2 samples (got {n})")
    for name, values in columns.items():
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise FlightFileError(f"{source}: {where(bad[0])}: {name} is not finite")
    t = columns["t"]
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0.0)
    if bad.size:
        i = bad[0] + 1
        raise FlightFileError(
            f"{source}: {where(i)}: time {t[i]:g} s does not increase (previous {t[i - 1]:g} s)"
        )
    bad = np.flatnonzero(np.abs(dt - dt[0]) > _SAMPLE_INTERVAL_RTOL * dt[0])
    if bad.size:
        i = bad[0] + 1
        raise FlightFileError(
            f"{source}: {where(i)}: sample interval {dt[i - 1]:g} s differs from "
            f"{dt[0]:g} s (the sample rate must be constant)"
        )
    for name, (limit, hint) in _LIMITS.items():
        bad = np.flatnonzero(np.abs(columns[name]) > limit)
        if bad.size:
            i = bad[0]
            raise FlightFileError(
                f"{source}: {where(i)}: {name} = {columns[name][i]:g} is outside "
                f"±{limit:g} {FLIGHT_UNITS[name]}: {hint}"
            )
    norm = np.sqrt(columns["f_x"] ** 2 + columns["f_y"] ** 2 + columns["f_z"] ** 2)
    median = float(np.median(norm))
    low, high = _MEDIAN_SPECIFIC_FORCE_M_S2
    if not low <= median <= high:
        raise FlightFileError(
            f"{source}: median |f| = {median:g} m/s^2 is outside [{low:g}, {high:g}] "
            "(level flight gives 9.81): specific force in the wrong units?"
        )
    misfit = attitude_misfit_deg(columns)
    if misfit > _ATTITUDE_MISFIT_DEG:
        as_degrees = attitude_misfit_deg(columns, angle_scale=math.pi / 180.0)
        hint = (f"read as degrees they agree within {as_degrees:.0f}°: phi/theta (and p/q/r) "
                "in degrees where radians are expected?" if as_degrees < _ATTITUDE_MISFIT_DEG
                else "phi/theta in the wrong units or axes?")
        raise FlightFileError(
            f"{source}: phi/theta disagree with the specific force: its median angle to "
            f"the gravity direction they imply is {misfit:.0f}° (at most "
            f"{_ATTITUDE_MISFIT_DEG:g}° in real flight, read as radians); {hint}"
        )


def attitude_misfit_deg(columns: Mapping[str, np.ndarray], angle_scale: float = 1.0) -> float:
    """Median angle [deg] between the specific force and the gravity direction of φ, θ.

    In unaccelerated flight the specific force is the opposite of gravity, which in
    body axes is g (−sin θ, sin φ cos θ, cos φ cos θ) (Euler angles 3-2-1: Stevens,
    Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed., Wiley, 2016).
    Manoeuvres tilt it by their load factor, but over a flight its median angle stays
    small (a few degrees in the Wright Flyer flights); angles in degrees read as
    radians put it far off (a bank of 3° read as 3 rad: 172°). ``angle_scale``
    multiplies φ and θ first (π/180 tests the degrees reading).
    """
    phi, theta = angle_scale * columns["phi"], angle_scale * columns["theta"]
    force = np.column_stack([columns["f_x"], columns["f_y"], columns["f_z"]])
    up = np.column_stack([np.sin(theta), -np.sin(phi) * np.cos(theta),
                          -np.cos(phi) * np.cos(theta)])
    norm = np.linalg.norm(force, axis=1)
    cosine = np.einsum("ij,ij->i", force, up) / np.where(norm > 0.0, norm, 1.0)
    return float(np.degrees(np.median(np.arccos(np.clip(cosine, -1.0, 1.0)))))


def _read_sidecar(path: Path) -> dict[str, Any]:
    """Read ``path`` (a sidecar JSON) if it exists; check its units."""
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as err:
        raise FlightFileError(f"{path}: cannot read ({err})") from None
    except json.JSONDecodeError as err:
        raise FlightFileError(f"{path}: line {err.lineno}: invalid JSON ({err.msg})") from None
    if not isinstance(data, dict):
        raise FlightFileError(f"{path}: line 1: top level must be a JSON object")
    units = data.get("units", {})
    if not isinstance(units, dict):
        raise FlightFileError(f"{path}: 'units' must be an object (column → unit)")
    for name, unit in units.items():
        if name in FLIGHT_UNITS and unit != FLIGHT_UNITS[name]:
            raise FlightFileError(
                f"{path}: units.{name} is {unit!r}; flight files use {FLIGHT_UNITS[name]!r}"
            )
    return data


def read_flight_file(path: str | os.PathLike[str]) -> FlightRecord:
    """Read and validate a flight file (format: see the module docstring).

    Parameters
    ----------
    path : path-like
        The CSV file; its sidecar ``<stem>.json`` is read if present.

    Returns
    -------
    FlightRecord

    Raises
    ------
    FlightFileError
        On any problem, naming the file and the first bad line.
    """
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise FlightFileError(f"{path}: file not found") from None
    except UnicodeDecodeError as err:
        raise FlightFileError(f"{path}: not UTF-8 text ({err.reason})") from None
    except OSError as err:
        raise FlightFileError(f"{path}: cannot read ({err.strerror})") from None
    header: list[str] | None = None
    rows: list[list[float]] = []
    line_numbers: list[int] = []
    try:
        reader = csv.reader(io.StringIO(text, newline=""))
        for row in reader:
            line_no = reader.line_num
            if not row or all(not cell.strip() for cell in row):
                continue
            if header is None:
                if row[0].lstrip().startswith("#"):
                    continue
                header = _parse_header(row, path, line_no)
                continue
            if len(row) != len(header):
                raise FlightFileError(
                    f"{path}: line {line_no}: {len(row)} fields, the header has {len(header)}"
                )
            rows.append(
                [_parse_number(c, name, path, line_no) for c, name in zip(row, header, strict=True)]
            )
            line_numbers.append(line_no)
    except csv.Error as err:
        raise FlightFileError(f"{path}: malformed CSV ({err})") from None
    if header is None:
        raise FlightFileError(f"{path}: line 1: empty file (no header line)")
    if not rows:
        raise FlightFileError(f"{path}: no data rows after the header")
    data = np.asarray(rows, dtype=float)
    columns = {name: data[:, j] for j, name in enumerate(header)}
    _validate_columns(columns, str(path), lambda i: f"line {line_numbers[i]}")
    metadata = _read_sidecar(path.with_suffix(".json"))
    sample_rate = (len(data) - 1) / (columns["t"][-1] - columns["t"][0])
    declared = metadata.get("sample_rate_hz")
    if declared is not None:
        if isinstance(declared, bool) or not isinstance(declared, int | float):
            raise FlightFileError(f"{path.with_suffix('.json')}: sample_rate_hz must be a number")
        if not math.isclose(declared, sample_rate, rel_tol=_SAMPLE_INTERVAL_RTOL):
            raise FlightFileError(
                f"{path.with_suffix('.json')}: sample_rate_hz = {declared:g} but the data "
                f"in {path} are sampled at {sample_rate:g} Hz"
            )
    metadata = {
        "aircraft": None,
        "maneuver": None,
        "seed": None,
        **metadata,
        "sample_rate_hz": float(sample_rate),
        "units": {**metadata.get("units", {}), **FLIGHT_UNITS},
    }
    return FlightRecord(
        t_s=columns["t"],
        specific_force_body=np.column_stack([columns[k] for k in ("f_x", "f_y", "f_z")]),
        angular_rate_body=np.column_stack([columns[k] for k in ("p", "q", "r")]),
        attitude=np.column_stack([columns[k] for k in ("phi", "theta", "psi")]),
        metadata=metadata,
        extra={name: columns[name] for name in header if name not in FLIGHT_COLUMNS},
    )


def _parse_header(row: list[str], path: Path, line_no: int) -> list[str]:
    header = [cell.strip() for cell in row]
    seen: set[str] = set()
    for name in header:
        if not name:
            raise FlightFileError(f"{path}: line {line_no}: empty column name in the header")
        if name in seen:
            raise FlightFileError(f"{path}: line {line_no}: duplicate column {name!r}")
        seen.add(name)
    missing = [name for name in FLIGHT_COLUMNS if name not in seen]
    if missing:
        raise FlightFileError(
            f"{path}: line {line_no}: missing column(s) {', '.join(missing)} "
            f"(required: {','.join(FLIGHT_COLUMNS)})"
        )
    return header


def _parse_number(cell: str, name: str, path: Path, line_no: int) -> float:
    try:
        value = float(cell)
    except ValueError:
        raise FlightFileError(
            f"{path}: line {line_no}: {name} = {cell.strip()!r} is not a number"
        ) from None
    if not math.isfinite(value):
        raise FlightFileError(f"{path}: line {line_no}: {name} is not finite ({cell.strip()})")
    return value


def flight_file_paths(folder: str | os.PathLike[str], option: str = "--flights") -> list[Path]:
    """The flight files (``*.csv``) of a folder, sorted by name.

    Raises
    ------
    FlightFileError
        ``folder`` is not a folder, or holds no flight file; the message names
        ``option`` and says how to make the files.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise FlightFileError(f"{option} {folder}: not a folder of flight files")
    paths = sorted(folder.glob("*.csv"))
    if not paths:
        raise FlightFileError(f"{option} {folder}: no flight files (*.csv); write them with "
                              f"`cuebench flights generate -o {folder}`")
    return paths


def write_flight_file(path: str | os.PathLike[str], record: FlightRecord) -> Path:
    """Write ``record`` as ``path`` (CSV) and its sidecar ``<stem>.json``, atomically.

    Returns the CSV path. Time is written with 6 decimals, every other value
    with 10 significant digits.
    """
    path = Path(path)
    if path.suffix != ".csv":
        raise FlightFileError(f"{path}: flight files end in .csv")
    columns = _record_columns(record)
    names = list(columns)
    data = np.column_stack([columns[name] for name in names])
    buffer = io.StringIO()
    buffer.write(",".join(names) + "\n")
    formats = ["%.6f"] + ["%.10g"] * (len(names) - 1)
    np.savetxt(buffer, data, fmt=formats, delimiter=",")
    metadata = {
        "format": "cuebench flight file 1",
        **record.metadata,
        "sample_rate_hz": record.sample_rate_hz,
        "columns": names,
        "units": {**record.metadata.get("units", {}), **FLIGHT_UNITS},
    }
    sidecar = json.dumps(metadata, indent=2, default=_json_default) + "\n"
    with atomic_path(path) as csv_tmp, atomic_path(path.with_suffix(".json")) as json_tmp:
        csv_tmp.write_text(buffer.getvalue(), encoding="utf-8")
        json_tmp.write_text(sidecar, encoding="utf-8")
    return path


def _json_default(value: object) -> object:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"cannot store {type(value).__name__} in flight-file metadata")
