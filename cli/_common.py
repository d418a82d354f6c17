"""Shared options and the one place where library errors become CLI errors."""

from __future__ import annotations

import contextlib
import logging
import sys
from pathlib import Path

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


class HandSize(click.ParamType):
    """``S``, ``M``, ``L`` or a thumb-to-little flat span in centimetres."""

    name = "S|M|L|CM"

    def convert(self, value, param, ctx):
        if isinstance(value, (int, float)):
            return float(value)
        text = str(value).strip()
        if text.upper() in ("S", "M", "L"):
            return text.upper()
        try:
            span = float(text)
        except ValueError:
            self.fail(f"expected S, M, L or a span in cm, got {value!r}", param, ctx)
        if not 14.0 <= span <= 30.0:
            self.fail(f"expected a span of 14-30 cm, got {value!r}", param, ctx)
        return span


def model_options(func):
    """Add ``--hand-size`` and ``--params`` (the hand and the model's parameters) to a command."""
    func = click.option(
        "--params",
        "params_file",
        type=click.Path(path_type=Path, dir_okay=False),
        default=None,
        metavar="FILE.toml",
        help="Model parameters (TOML) replacing the defaults; see docs/cost-terms.md.",
    )(func)
    func = click.option(
        "--hand-size",
        type=HandSize(),
        default="M",
        show_default=True,
        help="Hand size: S, M, L or the flat thumb-to-little span in cm.",
    )(func)
    return func


def _kernels_on_disk() -> bool:
    from pianofinger.evaluator.powell import compiled_on_disk  # numba: imported only when searching

    return compiled_on_disk()


def _kernels_compiled() -> bool:
    from pianofinger.evaluator.powell import powell_continue  # what a pose solve runs

    return bool(powell_continue.signatures)


class Progress:
    """A one-line progress display on stderr for long searches (silent when not a terminal)."""

    def __init__(self, label: str, enabled: bool):
        self.label = label
        self.enabled = enabled
        self._shown = ""
        #: say why the first onsets take long when the kernels are not compiled yet
        self._compiling = enabled and not _kernels_on_disk()

    def __call__(self, hand, done: int, total: int) -> None:
        if not self.enabled:
            return
        text = f"{self.label}: {hand.value} hand {done}/{total} onsets"
        if self._compiling:
            if _kernels_compiled():
                self._compiling = False
            else:
                text += " (compiling the hand model's kernels, once after an install: 30-40 s)"
        if text != self._shown:
            click.echo(f"\r{text.ljust(len(self._shown))}", err=True, nl=False)
            self._shown = text

    def close(self) -> None:
        """Clear the line."""
        if self.enabled and self._shown:
            click.echo("\r" + " " * len(self._shown) + "\r", err=True, nl=False)
