"""Stage 1 of the integrated design: aircraft dynamics and the pilot model.

Shared foundations of every stage also live here, because every stage
depends on this one: :class:`InputError`, parameter files, atomic writes.
"""

from pilot.parameter_files import ParameterFileError, load_parameters, save_parameters
from pilot.validation import InputError

__all__ = ["InputError", "ParameterFileError", "load_parameters", "save_parameters"]
