"""Exception hierarchy of escooter_rs.

Every error the package raises derives from :class:`EscooterError`; the
subclasses also derive from the standard type a caller would catch
(``ValueError`` for bad input, ``ArithmeticError`` for a failed integration).
"""

from __future__ import annotations

__all__ = ["EscooterError", "ParameterError", "IntegrationError", "RecordingFormatError", "MissingDependencyError"]


class EscooterError(Exception):
    """Base class of every escooter_rs error."""


class ParameterError(EscooterError, ValueError):
    """A parameter is outside its allowed range.

    Attributes
    ----------
    parameter : str or None
        Dotted name of the offending parameter (``tire_front.k_n_per_m``).
    value : str or None
        The value given, as text.
    allowed : str or None
        The allowed range, in words.
    """

    def __init__(
        self, message: str, parameter: str | None = None, value: str | None = None, allowed: str | None = None
    ):
        super().__init__(message)
        self.parameter = parameter
        self.value = value
        self.allowed = allowed


class IntegrationError(EscooterError, ArithmeticError):
    """The time integration failed (non-finite state) at time ``t_s``."""

    def __init__(self, message: str, t_s: float | None = None):
        super().__init__(message)
        self.t_s = t_s


class RecordingFormatError(EscooterError, ValueError):
    """A recording, case or profile file is malformed; names file, column and row."""

    def __init__(self, message: str, file: str | None = None, column: str | None = None, row: int | None = None):
        super().__init__(message)
        self.file = file
        self.column = column
        self.row = row


class MissingDependencyError(EscooterError, ImportError):
    """An optional package a feature needs is not installed; the message names the extra to install.

    Attributes
    ----------
    package : str
        The missing import name (``pyarrow``).
    extra : str
        The ``escooter_rs[...]`` extra that installs it.
    """

    def __init__(self, message: str, package: str, extra: str):
        super().__init__(message)
        self.package = package
        self.extra = extra
