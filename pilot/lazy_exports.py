"""Package namespaces whose public names load on first use (PEP 562).

The stages import python-control, scipy, numba and MuJoCo; loading them only
when a name is used keeps ``cuebench --help`` fast.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping

__all__ = ["lazy_getattr"]


def lazy_getattr(package: str, exports: Mapping[str, str]) -> Callable[[str], object]:
    """Return a module ``__getattr__`` that imports ``exports[name]`` on first use.

    Parameters
    ----------
    package : str
        Name of the package, for the error message.
    exports : mapping
        Public name → module that defines it.
    """

    def __getattr__(name: str) -> object:
        if name in exports:
            return getattr(importlib.import_module(exports[name]), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__
