"""Stage 1 of the integrated design: aircraft dynamics and the pilot model.

Shared foundations of every stage also live here, because every stage
depends on this one: :class:`InputError`, parameter files, atomic writes.
"""

from pilot.flight_file import FlightFileError, FlightRecord, read_flight_file, write_flight_file
from pilot.parameter_files import ParameterFileError, load_parameters, save_parameters
from pilot.validation import InputError

__all__ = [
    "FlightFileError",
    "FlightRecord",
    "InputError",
    "ParameterFileError",
    "load_parameters",
    "read_flight_file",
    "save_parameters",
    "write_flight_file",
]
