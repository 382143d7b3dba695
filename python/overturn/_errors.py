"""The exceptions of the package."""

from typing import Optional


class OverturnError(Exception):
    """Base class of every error the package raises."""


class InputError(OverturnError, ValueError):
    """Invalid input: a file, an option or a scenario breaks a constraint.

    The message is the command line's (with the option's keyword name, e.g.
    ``increment_deg``, where the command line names its flag ``--increment``).

    Attributes:
        key: the offending key (a file key such as ``mass.cog_m``, or an
            option such as ``increment_deg``), or None where the error has none.
        value: the value given, as text, or None.
        constraint: what the value must satisfy, in words, or None.
    """

    def __init__(
        self,
        message: str,
        key: Optional[str] = None,
        value: Optional[str] = None,
        constraint: Optional[str] = None,
    ) -> None:
        super().__init__(message)
        self.key = key
        self.value = value
        self.constraint = constraint

    def __reduce__(self):  # picklable, so that a Dask task's error reaches the client whole
        return (type(self), (str(self), self.key, self.value, self.constraint))


class AnalysisError(OverturnError, RuntimeError):
    """The analysis failed on valid input (a numerical failure)."""


class InternalError(OverturnError, RuntimeError):
    """A bug in overturn (a Rust panic), with its message. Please report it."""
