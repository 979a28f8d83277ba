"""Exception hierarchy of the toolkit.

Every error that bad input can cause derives from :class:`WindshearError` (itself a
``ValueError``), so that the command line can turn it into a clear message and exit
status 2 while a genuine bug still shows its traceback.
"""

from __future__ import annotations


class WindshearError(ValueError):
    """Base class of all input errors raised by this toolkit."""


class GeometryError(WindshearError):
    """An aircraft geometry is invalid (chord, span, section order, NaN ...)."""


class AvlFormatError(GeometryError):
    """An AVL geometry file cannot be read; the message names the file and line."""

    def __init__(self, message: str, *, path: str | None = None, line: int | None = None):
        where = ""
        if path is not None:
            where = f"{path}:{line}: " if line is not None else f"{path}: "
        super().__init__(where + message)
        self.path = path
        self.line = line


class FlowConditionError(WindshearError):
    """A flow condition (alpha, beta, Mach, rates, gradient tensor) is invalid."""


class WindFieldError(WindshearError):
    """A wind-field model or gridded wind file is invalid."""


class LateralModelError(WindshearError):
    """A lateral-dynamics model input (inertia, airspeed, gradient name ...) is invalid."""


class StudyError(WindshearError):
    """A study (encounter, sweep, report) was asked for something it cannot do."""


class ProblemSizeError(WindshearError):
    """A computation would need more memory than its stated limit (the message gives the
    estimate and how to raise the limit)."""
