"""Errors that end a command with a clear one-line message instead of a traceback."""

from __future__ import annotations


class FlightsimError(Exception):
    """Base class: a failure the user can act on.

    Parameters
    ----------
    message
        One line that names what went wrong and where.
    exit_status
        Process exit status the CLI uses for it (2: bad input).
    """

    def __init__(self, message: str, exit_status: int = 2) -> None:
        super().__init__(message)
        self.exit_status = exit_status


class ScenarioError(FlightsimError):
    """A scenario file that cannot be flown as written (exit status 2)."""


class TrimError(FlightsimError):
    """A flight condition that cannot be trimmed (exit status 2)."""


class PropertyError(FlightsimError):
    """A JSBSim property name that the loaded model does not have."""


class ModelError(FlightsimError):
    """A linear-model file that is missing or malformed."""
