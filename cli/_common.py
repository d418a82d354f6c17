"""Shared options and the one place where library errors become CLI errors."""

from __future__ import annotations

import contextlib
import logging
import sys

import click

from pianofinger.errors import PianofingerError


class _StderrWarnings(logging.Handler):
    """Print the library's warnings as ``Warning: ...`` lines on stderr."""

    def emit(self, record: logging.LogRecord) -> None:
        click.echo(f"Warning: {record.getMessage()}", err=True)


@contextlib.contextmanager
def warnings_to_stderr(quiet: bool = False):
    """Print pianofinger's log warnings as ``Warning: ...`` on stderr (none when ``quiet``)
    while the block runs; the logger is restored afterwards."""
    logger = logging.getLogger("pianofinger")
    saved = (logger.level, logger.propagate, list(logger.handlers))
    handler = _StderrWarnings(level=logging.WARNING)
    if not quiet:
        logger.addHandler(handler)
    # with no handler, logging's last resort would print bare messages
    logger.setLevel(logging.ERROR if quiet else logging.WARNING)
    logger.propagate = False
    try:
        yield
    finally:
        logger.setLevel(saved[0])
        logger.propagate = saved[1]
        if handler in logger.handlers:
            logger.removeHandler(handler)


@contextlib.contextmanager
def user_errors():
    """Turn :class:`PianofingerError` into click's one-line ``Error:`` and exit 1."""
    try:
        yield
    except PianofingerError as err:
        raise click.ClickException(str(err)) from None


def show_progress() -> bool:
    """True when progress output makes sense (stderr is a terminal)."""
    return sys.stderr.isatty()


def score_options(func):
    """Add ``--format`` and ``--tempo`` (how to read the score) to a command."""
    func = click.option(
        "--tempo",
        type=click.FloatRange(min=1.0, max=1000.0),
        default=None,
        metavar="QPM",
        help="Quarter notes per minute, overriding every tempo in the file.",
    )(func)
    func = click.option(
        "--format",
        "format_",
        type=click.Choice(["musicxml", "midi", "pig"]),
        default=None,
        help="Reader to use instead of the one chosen by the file's suffix.",
    )(func)
    func = click.option(
        "--split",
        type=click.IntRange(21, 108),
        default=None,
        metavar="PITCH",
        help="MIDI: key number from which notes go to the right hand.",
    )(func)
    return func
