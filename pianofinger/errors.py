"""The whole exception hierarchy of pianofinger.

Errors a user can cause (a bad score, an impossible constraint) are
:class:`PianofingerError` subclasses; the CLI turns them into one line
``Error: ...`` and exit status 1.  Programming errors stay plain
``ValueError``/``TypeError``.
"""

from __future__ import annotations


class PianofingerError(Exception):
    """Base class of every error a user can cause."""

    exit_code = 1


class ScoreError(PianofingerError, ValueError):
    """A score file is unreadable or holds something we cannot play.

    The message names the file and, where it applies, the measure.
    """


class UnsupportedFormatError(ScoreError):
    """The file's suffix (or ``--format``) names no reader we have."""


class FingeringError(PianofingerError, ValueError):
    """A fingering given by the user does not fit the touches it is for."""


class NoFingeringError(PianofingerError):
    """The search found no feasible fingering; the message says why."""


class PoseError(PianofingerError):
    """The hand could not be posed where a pose was required."""


class MissingDependencyError(PianofingerError, ImportError):
    """An optional extra is not installed; the message says which and how to install it."""


class ClusterError(PianofingerError):
    """A Dask scheduler address is malformed or cannot be reached."""


class ParameterError(PianofingerError, ValueError):
    """A parameters file (TOML) is unreadable or names unknown parameters."""


def located(path: object, message: str, measure: object | None = None) -> str:
    """Return ``"<path>[, measure M]: <message>"``, the form every user error takes."""
    where = f"{path}"
    if measure is not None:
        where += f", measure {measure}"
    return f"{where}: {message}"
