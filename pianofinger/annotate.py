"""Score in, fingered score out: load, search, write (what ``pianofinger annotate`` and ``batch`` run)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from pianofinger.errors import ScoreError, located
from pianofinger.fingering import Fingering
from pianofinger.score import format_of, load_piece
from pianofinger.touches import Hand

#: Output suffixes each writer accepts.
MUSICXML_SUFFIXES = (".musicxml", ".xml", ".mxl")
PIG_SUFFIXES = (".txt",)


@dataclass(frozen=True)
class Annotation:
    """What :func:`annotate_file` did: the fingering, where it went and how long it took (s)."""

    fingering: Fingering
    output: Path
    seconds: float

    @property
    def notes(self) -> int:
        """Touches of both hands."""
        return self.fingering.piece.note_count

    @property
    def fingered(self) -> int:
        """Touches that received a finger."""
        return sum(finger is not None for _, finger in self.fingering.fingered())

    @property
    def cost(self) -> float:
        """Cost of both hands (integral of G)."""
        return self.fingering.right.cost + self.fingering.left.cost


def default_output(path: Path, format: str) -> Path:
    """``<stem>.fingered.musicxml`` beside a MusicXML score, ``<stem>.fingered.txt`` (PIG) otherwise.

    MIDI has no standard way to print a finger, so MIDI input is written as a PIG
    fingering file.
    """
    suffix = ".musicxml" if format == "musicxml" else ".txt"
    return path.with_name(f"{path.stem}.fingered{suffix}")


def annotate_file(
    path,
    output=None,
    *,
    format: str | None = None,
    tempo: float | None = None,
    split: int | None = None,
    hands: tuple[Hand, ...] = (Hand.RIGHT, Hand.LEFT),
    hand_size: str | float = "M",
    params=None,
    alternatives: int = 0,
    respect_printed: bool = True,
    report=None,
    progress=None,
    jobs: int = 1,
    exact_costs: bool = True,
) -> Annotation:
    """Finger every note of a score and write the fingered score (and a JSON report).

    Parameters
    ----------
    path : str or Path
        The score (MusicXML, MIDI or PIG).
    output : str or Path, optional
        Where to write; its suffix picks the writer (.musicxml/.xml/.mxl for a
        MusicXML score, .txt for PIG).  Default: :func:`default_output`.
    hands, hand_size, params, alternatives, respect_printed, progress, jobs, exact_costs
        Passed to :func:`pianofinger.search.find_fingering` (``jobs`` 2 searches the
        two hands of a long piece at once).
    report : str or Path, optional
        Also write the JSON report (docs/report.md) there.

    Raises
    ------
    ScoreError
        If the score is unreadable, the output would overwrite it, or the
        output suffix does not fit the input.
    """
    from pianofinger.hand import hand_model
    from pianofinger.search import find_fingering

    began = time.perf_counter()
    path = Path(path)
    kind = format_of(path, format)
    output = Path(output) if output is not None else default_output(path, kind)
    _check_output(path, kind, output)
    if report is not None:
        _check_report(Path(report), path, output)
    piece = load_piece(path, format=kind, tempo=tempo, split=split)
    fingering = find_fingering(
        piece, hands=hands, model=hand_model(hand_size), params=params, alternatives=alternatives,
        respect_printed=respect_printed, progress=progress, jobs=jobs, exact_costs=exact_costs,
    )
    if output.suffix.lower() in MUSICXML_SUFFIXES:
        from pianofinger.writers.musicxml import annotate_musicxml

        annotate_musicxml(path, fingering, output)
    else:
        from pianofinger.writers.pig import write_pig

        write_pig(fingering, output)
    seconds = time.perf_counter() - began  # reading, searching and writing the score
    if report is not None:
        from pianofinger.writers.report import write_report

        write_report(fingering, report, seconds=seconds, hand_size=hand_size)
    return Annotation(fingering, output, seconds)


def _check_output(path: Path, kind: str, output: Path) -> None:
    if output.resolve() == path.resolve():
        raise ScoreError(located(path, "the output would overwrite the input; choose another -o"))
    suffix = output.suffix.lower()
    if suffix in MUSICXML_SUFFIXES and kind != "musicxml":
        raise ScoreError(located(output, f"a {kind} score can only be written as PIG text (.txt)"))
    if suffix not in MUSICXML_SUFFIXES + PIG_SUFFIXES:
        raise ScoreError(located(output, f"unknown output type {suffix or '(no suffix)'!r}; "
                                         "expected .musicxml, .xml, .mxl or .txt"))
    if not output.parent.is_dir():
        raise ScoreError(located(output, "the output folder does not exist"))


def _check_report(report: Path, path: Path, output: Path) -> None:
    """Refuse, before the slow search, a report that would replace the score or the fingered
    score, or that has no folder to go to."""
    if report.resolve() == path.resolve():
        raise ScoreError(located(report, "the report would overwrite the input; choose another --report"))
    if report.resolve() == output.resolve():
        raise ScoreError(located(report, "the report would overwrite the fingered score; choose another --report"))
    if not report.parent.is_dir():
        raise ScoreError(located(report, "the report folder does not exist"))
