"""The one family of user-caused errors.

Everything the user can get wrong (a bad network file, an unreadable signal, a value out of range)
raises a subclass of :class:`Ens3Error`. The CLI turns these into one line on stderr and exit
status 2; anything else is a bug and may show a traceback. Each message says what was wrong and,
where it is not obvious, what to do about it.
"""

from __future__ import annotations

import numbers


class Ens3Error(Exception):
    """Base class of every error the user caused (exit status 2 from the CLI)."""


class NetworkError(Ens3Error):
    """A neuro-module (file or in-memory) is invalid."""


class SignalError(Ens3Error):
    """A signal buffer or an input file is unusable (unreadable, wrong shape, NaN/inf …)."""


class SimulatorError(Ens3Error):
    """A simulator was driven wrongly (wrong number of values, run past its end …)."""


class ParameterError(Ens3Error):
    """An evolution parameter (TOML file, ``--set``) is unknown, of the wrong type or out of range."""


class CheckpointError(Ens3Error):
    """A file is not a valid ens3 checkpoint (garbage, truncated, foreign, or another schema version)."""


class TaskError(Ens3Error):
    """No evolution task of that name, or a run configuration that does not define one."""


def is_whole(value: object, minimum: int | None = None, maximum: int | None = None) -> bool:
    """Whether ``value`` is an integer — any ``numbers.Integral`` (Python's, numpy's), never a bool — within
    ``minimum`` … ``maximum`` (each optional): the test behind every "must be a … integer" error."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        return False
    # typeshed's numbers.Integral declares only < and <=; Python's and numpy's integers have >= too
    return (minimum is None or value >= minimum) and (maximum is None or value <= maximum)  # type: ignore[operator]
