"""Score readers: a file becomes a :class:`~pianofinger.touches.Piece`, chosen by suffix."""

from __future__ import annotations

from pathlib import Path

from pianofinger.errors import ScoreError, UnsupportedFormatError, located
from pianofinger.touches import Piece

#: Reader name for each file suffix.
FORMAT_BY_SUFFIX = {
    ".musicxml": "musicxml",
    ".xml": "musicxml",
    ".mxl": "musicxml",
    ".mid": "midi",
    ".midi": "midi",
    ".txt": "pig",
}

FORMATS = ("musicxml", "midi", "pig")

#: Tempo (quarter notes per minute) used when a score has no tempo mark.
DEFAULT_TEMPO_QPM = 100.0

__all__ = ["DEFAULT_TEMPO_QPM", "FORMATS", "FORMAT_BY_SUFFIX", "format_of", "load_piece"]


def format_of(path: Path, format: str | None = None) -> str:
    """Return the reader name for ``path``: ``format`` if given, else from the suffix.

    Raises
    ------
    UnsupportedFormatError
        If the suffix (or ``format``) names no reader.
    """
    if format is not None:
        if format not in FORMATS:
            raise UnsupportedFormatError(
                located(path, f"expected a format among {', '.join(FORMATS)}, got {format!r}")
            )
        return format
    suffix = path.suffix.lower()
    if suffix not in FORMAT_BY_SUFFIX:
        known = " ".join(sorted(FORMAT_BY_SUFFIX))
        raise UnsupportedFormatError(
            located(path, f"unknown file type {suffix or '(no suffix)'!r}; expected one of {known}")
        )
    return FORMAT_BY_SUFFIX[suffix]


def load_piece(
    path,
    *,
    format: str | None = None,
    tempo: float | None = None,
    split: int | None = None,
) -> Piece:
    """Read a score file into the touches of both hands.

    Parameters
    ----------
    path : str or Path
        A MusicXML (.musicxml, .xml, .mxl), MIDI (.mid, .midi) or PIG (.txt) file.
    format : {"musicxml", "midi", "pig"}, optional
        Overrides the choice by suffix.
    tempo : float, optional
        Quarter notes per minute, replacing every tempo of the file (MusicXML, MIDI).
    split : int, optional
        MIDI only: key number from which notes go to the right hand, for files
        whose tracks do not separate the hands.

    Raises
    ------
    ScoreError
        If the file is missing, empty or unreadable, or holds no playable notes;
        the message names the file (and the measure where it applies).
    """
    path = Path(path)
    kind = format_of(path, format)
    if not path.exists():
        raise ScoreError(located(path, "no such file"))
    if path.is_dir():
        raise ScoreError(located(path, "is a folder, not a score file"))
    if path.stat().st_size == 0:
        raise ScoreError(located(path, "the file is empty"))
    if tempo is not None and not tempo > 0:
        raise ValueError(f"Expected a tempo > 0 quarter notes per minute, got {tempo}")
    if kind == "musicxml":
        from pianofinger.score.musicxml import read_musicxml

        return read_musicxml(path, tempo=tempo)
    if kind == "midi":
        from pianofinger.score.midi import read_midi

        return read_midi(path, tempo=tempo, split=split)
    from pianofinger.score.pig import read_pig

    return read_pig(path)
