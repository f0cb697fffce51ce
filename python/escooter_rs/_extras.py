"""Optional packages and the extras that install them: the one place that says which is which.

Heavy stacks are extras (pyproject.toml ``[project.optional-dependencies]``); a feature
that needs one calls :func:`require`, which imports it or raises
:class:`~escooter_rs.errors.MissingDependencyError` with the ``pip install`` line.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import MissingDependencyError

__all__ = ["EXTRA_OF", "require"]

#: Import name -> the extra that installs it (``pip install 'escooter_rs[EXTRA]'``; ``all`` has every one).
EXTRA_OF = {
    "matplotlib": "plot",
    "pyarrow": "sweep",
    "xarray": "sweep",
    "dask": "dask",
    "distributed": "dask",
    "numba": "bench",
    "pyopencrg": "crg",
    "SALib": "sensitivity",
}


def require(module: str, what: str) -> ModuleType:
    """Import ``module`` (e.g. ``"pyarrow"``) for ``what`` (e.g. ``"design sweeps"``), or say which extra to install."""
    top = module.split(".")[0]
    try:
        return importlib.import_module(module)
    except ImportError:
        extra = EXTRA_OF.get(top, "all")
        raise MissingDependencyError(
            f"{what}: needs the optional package {top}; install it with: pip install 'escooter_rs[{extra}]'",
            top,
            extra,
        ) from None
