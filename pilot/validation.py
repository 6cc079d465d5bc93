"""Input validation shared by every stage.

Every error caused by bad input derives from :class:`InputError`. The command
line prints such an error as one line and exits with status 2; anything else
is a bug and keeps its traceback.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "InputError",
    "require_array",
    "require_finite",
    "require_non_negative",
    "require_positive",
    "require_range",
]


class InputError(ValueError):
    """Bad input: a file, field or parameter outside what is allowed."""


def require_finite(name: str, value: float, error: type[InputError] = InputError) -> float:
    """Return ``value`` as a float, or raise ``error`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise error(f"{name} must be a number (got {value!r})")
    value = float(value)
    if not math.isfinite(value):
        raise error(f"{name} must be finite (got {value})")
    return value


def require_positive(name: str, value: float, error: type[InputError] = InputError) -> float:
    """Return ``value`` if it is a finite number > 0, else raise ``error``."""
    value = require_finite(name, value, error)
    if value <= 0.0:
        raise error(f"{name} must be > 0 (got {value:g})")
    return value


def require_non_negative(name: str, value: float, error: type[InputError] = InputError) -> float:
    """Return ``value`` if it is a finite number >= 0, else raise ``error``."""
    value = require_finite(name, value, error)
    if value < 0.0:
        raise error(f"{name} must be >= 0 (got {value:g})")
    return value


def require_range(
    name: str,
    value: float,
    low: float,
    high: float,
    *,
    open_low: bool = False,
    open_high: bool = False,
    error: type[InputError] = InputError,
) -> float:
    """Return ``value`` if it lies in the interval, else raise ``error``.

    The message states the interval with brackets, e.g. ``(0, 1]``.
    """
    value = require_finite(name, value, error)
    below = value <= low if open_low else value < low
    above = value >= high if open_high else value > high
    if below or above:
        interval = f"{'(' if open_low else '['}{low:g}, {high:g}{')' if open_high else ']'}"
        raise error(f"{name} must be in {interval} (got {value:g})")
    return value


def require_array(
    name: str,
    values: object,
    shape: tuple[int | None, ...],
    error: type[InputError] = InputError,
) -> np.ndarray:
    """Return ``values`` as a finite float64 array of the given shape.

    ``None`` in ``shape`` accepts any length on that axis.
    """
    try:
        array = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise error(f"{name} must be numeric") from None
    expected = "(" + ", ".join("N" if n is None else str(n) for n in shape) + ")"
    if array.ndim != len(shape) or any(
        n is not None and n != m for n, m in zip(shape, array.shape, strict=True)
    ):
        raise error(f"{name} must have shape {expected} (got {array.shape})")
    if not np.all(np.isfinite(array)):
        index = tuple(int(i) for i in np.argwhere(~np.isfinite(array))[0])
        raise error(f"{name} must be finite (non-finite value at index {index})")
    return array
