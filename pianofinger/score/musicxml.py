"""Read MusicXML scores (.musicxml, .xml, .mxl) into key touches, through music21.

How a score becomes touches (docs/touches.md gives the NoteRef keys):

* Time follows the tempo map: metronome marks and ``<sound tempo>``, each converted to
  quarter notes a minute by its beat unit (dotted quarter = 60 is 90); the first mark
  also holds before it. ``tempo`` replaces the map; a score without marks is read at
  ``DEFAULT_TEMPO_QPM``, with a warning. Repeats are not expanded: fingering is printed
  once per written note, so each written note is one touch.
* Hands (one piano is read): staff 1 of a keyboard part is the right hand, other staves
  the left; two single-staff keyboard parts ("Piano RH", "Piano LH") are right, left; a
  lone single-staff part is the right hand, or the left if all its clefs are F clefs.
  Parts music21 names as other instruments are skipped with a warning; parts it cannot
  name are taken as keyboards.
* Chord members are separate touches. Tied notes are one touch (first onset to last end;
  NoteRef, intensity and finger of the first note, liaison of the last). Voices are read
  apart; a key sounded by two voices at once is one touch (the longer), and a key struck
  again while still held is released at the new stroke.
* Grace notes steal time before the beat: a run of n graces before a main note at T
  fills [T - n*g, T], g = ``GRACE_FRACTION`` of the main note within [``GRACE_MIN_S``,
  ``GRACE_MAX_S``]. ``GRACE_MIN_S`` exceeds the 20 ms onset tolerance of
  :mod:`pianofinger.timeline`, so a grace never joins its main note's chord. Graces
  before the first beat delay the whole piece, so that no time is negative.
* Intensity: ``DYNAMIC_LEVELS`` from each mark on, per staff (mf before any); a staff
  without dynamics of its own follows the first read staff that has some (piano scores
  often write them once for both hands). ``SUDDEN_DYNAMICS`` lift only the notes at the
  mark; accents and strong accents add their boosts; capped at 1. Hairpins are ignored.
* Liaison: 0 for staccato, staccatissimo, spiccato (also under a slur); 1 for a note
  slurred to the next of its voice (the n-th voice of its staff in each measure); else 0.5.
* Printed fingering: the first digit of a ``<fingering>``, if 1-5. music21 gathers a
  chord's fingerings in pitch order, losing which note had which, so they count only
  when every note of the chord has one, or every note but the continuations of ties
  (which take the finger of the note they continue).
"""

from __future__ import annotations

import bisect
import contextlib
import io
import logging
import re
import warnings
import zipfile
import zlib
from dataclasses import dataclass, replace
from fractions import Fraction
from pathlib import Path
from xml.etree import ElementTree

from music21 import (
    articulations,
    chord,
    clef,
    dynamics,
    harmony,
    instrument,
    note,
    spanner,
    stream,
)
from music21.exceptions21 import Music21Exception
from music21.musicxml.xmlToM21 import MusicXMLImporter
from music21.tempo import MetronomeMark

from pianofinger.errors import ScoreError, located
from pianofinger.score import DEFAULT_TEMPO_QPM
from pianofinger.score.timing import one_press_per_key
from pianofinger.touches import (
    LIAISON_NORMAL,
    LIAISON_SLUR,
    LIAISON_STACCATO,
    Hand,
    NoteRef,
    Piece,
    Touch,
    make_piece,
)

logger = logging.getLogger(__name__)

#: Intensity (0-1] of each dynamic level.
DYNAMIC_LEVELS = {
    "pppp": 0.1, "ppp": 0.2, "pp": 0.3, "p": 0.4, "mp": 0.5,
    "mf": 0.6, "f": 0.7, "ff": 0.8, "fff": 0.9, "ffff": 1.0,
}  # fmt: skip
#: Level of the notes before a staff's first dynamic mark.
DEFAULT_DYNAMIC = "mf"
#: Marks that accent the notes starting where they stand, leaving the level unchanged.
SUDDEN_DYNAMICS = frozenset({"sf", "sfz", "sffz", "fz", "sfp", "rf", "rfz"})
SUDDEN_BOOST = 0.2
ACCENT_BOOST = 0.1
STRONG_ACCENT_BOOST = 0.15
#: Grace note length: this fraction of the main note, clamped to [GRACE_MIN_S, GRACE_MAX_S] (s).
GRACE_FRACTION = 0.25
GRACE_MIN_S = 0.03
GRACE_MAX_S = 0.06

_SAME = 1e-6  # quarter notes or seconds: onsets closer than this are simultaneous
_MUSIC21_ERRORS = (Music21Exception, ArithmeticError, LookupError, TypeError, ValueError, AttributeError)


@dataclass(frozen=True)
class _Staff:
    """A staff that is read: its music21 part, MusicXML part id, staff number and hand."""

    part: stream.Part
    part_id: str
    number: int
    hand: Hand


@dataclass(slots=True)
class _Written:
    """A written note or chord: where it stands and, for a grace, (k, run length, main length)."""

    element: note.Note | chord.Chord
    onset: float  # quarter notes from the start of the score
    measure: int | None
    offset: str  # onset inside the measure, as a reduced fraction
    voice: int
    grace: tuple[int, int, float] | None = None


def read_musicxml(path: Path, tempo: float | None = None) -> Piece:
    """Read a MusicXML file into the touches of both hands.

    Parameters
    ----------
    path : Path
        A .musicxml or .xml file, or a compressed .mxl archive.
    tempo : float, optional
        Quarter notes per minute, replacing every tempo mark of the score.

    Raises
    ------
    ScoreError
        If the file is not well-formed MusicXML, holds no keyboard part or no notes, or
        a note is out of range (the message names the file and the measure).
    """
    path = Path(path)
    warned: list[str] = []
    score = _parse(path, warned)
    staves = _select_staves(score, path, warned)
    if tempo is not None:
        marks, tempo_source = [(0.0, float(tempo))], "override"
    else:
        marks, tempo_source = _tempo_marks(score), "score"
        if not marks:
            marks, tempo_source = [(0.0, DEFAULT_TEMPO_QPM)], "default"
            _warn(warned, located(path, f"no tempo mark; using {DEFAULT_TEMPO_QPM:g} quarter notes a minute"))
    times = _TempoMap(marks)
    read = [_read_staff(staff) for staff in staves]
    shared = next((dynamic_marks for _, dynamic_marks in read if dynamic_marks), [])
    slurred = _slurred(score, [written for written, _ in read])
    touches = []
    for staff, (written, dynamic_marks) in zip(staves, read, strict=True):
        touches += _touches(staff, written, _Dynamics(dynamic_marks or shared), slurred, times)
    touches = one_press_per_key(touches, _SAME)
    earliest = min((t.start for t in touches), default=0.0)
    if earliest < 0:
        touches = [replace(t, start=t.start - earliest, end=t.end - earliest) for t in touches]
    metadata = score.metadata
    title = (metadata.title or metadata.movementName or "") if metadata is not None else ""
    return make_piece(touches, path, "musicxml", title=title, tempo_source=tempo_source, warnings=tuple(warned))


def _warn(warned: list[str], message: str) -> None:
    logger.warning(message)
    warned.append(message)


def _parse(path: Path, warned: list[str]) -> stream.Score:
    """Parse the file with music21's MusicXML importer; every failure is a ScoreError."""
    try:
        root = ElementTree.fromstring(_xml_bytes(path))
    except ElementTree.ParseError as err:
        raise ScoreError(located(path, f"not well-formed XML ({err})")) from None
    if root.tag != "score-partwise":
        hint = " (timewise MusicXML is not supported)" if root.tag == "score-timewise" else ""
        raise ScoreError(located(path, f"expected a MusicXML <score-partwise> document, got <{root.tag}>{hint}"))
    importer = MusicXMLImporter()
    try:
        with warnings.catch_warnings(record=True) as caught, contextlib.redirect_stdout(io.StringIO()):
            warnings.simplefilter("always")
            importer.xmlRootToScore(root, importer.stream)
    except _MUSIC21_ERRORS as err:
        reason = " ".join(str(err).split()) or type(err).__name__
        raise ScoreError(located(path, f"cannot read the MusicXML: {reason}")) from None
    for message in dict.fromkeys(" ".join(str(w.message).split()) for w in caught):
        _warn(warned, located(path, f"music21: {message}"))
    return importer.stream


def _xml_bytes(path: Path) -> bytes:
    """Return the MusicXML document of a file, unpacking a compressed .mxl archive."""
    try:
        if not zipfile.is_zipfile(path):
            if path.suffix.lower() == ".mxl":
                raise ScoreError(located(path, "expected a compressed MusicXML (.mxl) file, a zip archive; it is not one"))
            return path.read_bytes()
        with zipfile.ZipFile(path) as archive:
            names = archive.namelist()
            rootfile = None
            if "META-INF/container.xml" in names:
                container = ElementTree.fromstring(archive.read("META-INF/container.xml"))
                rootfile = next((e.get("full-path") for e in container.iter() if e.tag.endswith("rootfile")), None)
            if rootfile not in names:
                scores = [n for n in names if n.lower().endswith((".xml", ".musicxml")) and "META-INF" not in n]
                if not scores:
                    raise ScoreError(located(path, "the .mxl archive holds no MusicXML file"))
                rootfile = scores[0]
            return archive.read(rootfile)
    except (zipfile.BadZipFile, zlib.error, EOFError, ElementTree.ParseError) as err:
        raise ScoreError(located(path, f"corrupt .mxl archive ({err})")) from None
    except OSError as err:
        raise ScoreError(located(path, f"cannot read the file ({err.strerror or err})")) from None


def _containers(measure: stream.Measure):
    """Yield (stream, offset in the measure, voice index): the measure, then each voice."""
    yield measure, 0.0, 0
    for rank, voice in enumerate(measure.voices):
        yield voice, float(measure.elementOffset(voice)), rank


def _tempo_marks(score: stream.Score) -> list[tuple[float, float]]:
    """Return (offset in quarter notes, quarter notes a minute) of every tempo mark, in time order."""
    found = score.recurse().getElementsByClass(MetronomeMark)
    marks = [(float(mark.getOffsetInHierarchy(score)), mark.getQuarterBPM()) for mark in found]
    return sorted(((offset, float(qpm)) for offset, qpm in marks if qpm is not None and qpm > 0), key=lambda mark: mark[0])


class _TempoMap:
    """Piecewise-constant tempo: quarter-note offsets to seconds."""

    def __init__(self, marks: list[tuple[float, float]]):
        self.offsets, self.seconds, self.qpm = [0.0], [0.0], [marks[0][1]]
        for offset, qpm in marks:
            if offset <= self.offsets[-1] + _SAME:
                continue  # the first mark at an offset wins (and the first also holds from 0)
            self.seconds.append(self.at(offset))
            self.offsets.append(offset)
            self.qpm.append(qpm)

    def at(self, offset: float) -> float:
        """Return the time in seconds of an offset in quarter notes."""
        i = max(bisect.bisect_right(self.offsets, offset + _SAME) - 1, 0)
        return self.seconds[i] + (offset - self.offsets[i]) * 60.0 / self.qpm[i]


def _select_staves(score: stream.Score, path: Path, warned: list[str]) -> list[_Staff]:
    """Choose the staves of one piano and their hands (module docstring); warn about the rest."""
    parts: dict[str, list[tuple[int, stream.Part]]] = {}
    for part in score.parts:
        found = re.fullmatch(r"(.+)-Staff(\d+)", str(part.id)) if isinstance(part, stream.PartStaff) else None
        part_id = getattr(part.getInstrument(), "partId", None) or (found[1] if found else str(part.id))
        parts.setdefault(part_id, []).append((int(found[2]) if found else 1, part))
    keyboards = []
    for part_id, staves in parts.items():
        if _is_keyboard(staves[0][1]):
            keyboards.append((part_id, staves))
        else:
            _warn(warned, located(path, f"skipping part {staves[0][1].partName!r} ({part_id}): not a keyboard"))
    if not keyboards:
        if parts:
            raise ScoreError(located(path, "expected a piano (keyboard) part, found none"))
        return []
    (first_id, first), rest = keyboards[0], keyboards[1:]
    if len(first) > 1:
        chosen = [_Staff(p, first_id, n, Hand.RIGHT if n == 1 else Hand.LEFT) for n, p in first]
    elif rest and len(rest[0][1]) == 1:
        (second_id, second), rest = rest[0], rest[1:]
        chosen = [_Staff(first[0][1], first_id, 1, Hand.RIGHT), _Staff(second[0][1], second_id, 1, Hand.LEFT)]
    else:
        clefs = list(first[0][1].recurse().getElementsByClass(clef.Clef))
        bass = bool(clefs) and all(isinstance(c, clef.FClef) for c in clefs)
        chosen = [_Staff(first[0][1], first_id, 1, Hand.LEFT if bass else Hand.RIGHT)]
    for part_id, staves in rest:
        _warn(warned, located(path, f"skipping part {staves[0][1].partName!r} ({part_id}): one piano is read"))
    return chosen


def _is_keyboard(part: stream.Part) -> bool:
    """Whether music21 knows the part as a keyboard instrument, or cannot name it at all."""
    found = part.getInstrument()
    if type(found) is instrument.Instrument:  # music21 did not recognise it: try the names
        for name in filter(None, (found.instrumentName, part.partName)):
            try:
                found = instrument.fromString(name)
                break
            except instrument.InstrumentException:
                continue
    return type(found) is instrument.Instrument or isinstance(
        found, (instrument.KeyboardInstrument, instrument.Organ)
    )


def _read_staff(staff: _Staff) -> tuple[list[_Written], list[tuple[float, str]]]:
    """Return the written notes and chords of a staff in reading order, and its dynamic marks."""
    written: list[_Written] = []
    marks: list[tuple[float, str]] = []
    for measure in staff.part.getElementsByClass(stream.Measure):
        base = float(staff.part.elementOffset(measure))
        for container, shift, rank in _containers(measure):
            for mark in container.getElementsByClass(dynamics.Dynamic):
                marks.append((base + shift + float(mark.offset), str(mark.value)))
            graces: list[_Written] = []
            for element in container.getElementsByClass((note.Note, chord.Chord)):
                if isinstance(element, harmony.Harmony):
                    continue  # chord symbols are not played
                in_measure = shift + element.offset
                key = str(Fraction(in_measure).limit_denominator(10000))
                here = _Written(element, base + float(in_measure), measure.number, key, rank)
                if element.duration.isGrace:
                    graces.append(here)
                    continue
                _close_graces(graces, float(element.quarterLength))
                written += graces
                written.append(here)
                graces = []
            _close_graces(graces, 0.0)
            written += graces
    return written, marks


def _close_graces(graces: list[_Written], main_length: float) -> None:
    for k, grace in enumerate(graces):
        grace.grace = (k, len(graces), main_length)


def _slurred(score: stream.Score, staves: list[list[_Written]]) -> set[int]:
    """Return the ids of the elements slurred to the next element of their voice."""
    sequences: dict[tuple[int, int], list[_Written]] = {}
    where: dict[int, tuple[tuple[int, int], int]] = {}
    for i, written in enumerate(staves):
        for w in written:
            sequence = sequences.setdefault((i, w.voice), [])
            where[id(w.element)] = ((i, w.voice), len(sequence))
            sequence.append(w)
    onsets = {key: [w.onset for w in sequence] for key, sequence in sequences.items()}
    slurred: set[int] = set()
    for slur in score.spannerBundle.getByClass(spanner.Slur):
        first, last = where.get(id(slur.getFirst())), where.get(id(slur.getLast()))
        if first is None or last is None:
            continue
        key, start = first
        if last[0] == key:
            stop = last[1]
        else:  # the slur ends in another voice or staff: up to that note's onset
            stop = bisect.bisect_left(onsets[key], sequences[last[0]][last[1]].onset - _SAME)
        slurred.update(id(w.element) for w in sequences[key][start:stop])
    return slurred


class _Dynamics:
    """The dynamic marks of a staff: level at an onset, and onsets with a sudden accent."""

    def __init__(self, marks: list[tuple[float, str]]):
        levels = sorted(((o, DYNAMIC_LEVELS[v]) for o, v in marks if v in DYNAMIC_LEVELS), key=lambda m: m[0])
        self.offsets = [o for o, _ in levels]
        self.levels = [level for _, level in levels]
        self.sudden = sorted(o for o, v in marks if v in SUDDEN_DYNAMICS)

    def intensity(self, onset: float, sudden: bool = True) -> float:
        """Return the level at an onset, plus a sudden accent standing exactly there if ``sudden``."""
        i = bisect.bisect_right(self.offsets, onset + _SAME) - 1
        level = self.levels[i] if i >= 0 else DYNAMIC_LEVELS[DEFAULT_DYNAMIC]
        j = bisect.bisect_left(self.sudden, onset - _SAME)
        if sudden and j < len(self.sudden) and self.sudden[j] <= onset + _SAME:
            level += SUDDEN_BOOST
        return level


def _touches(staff: _Staff, written: list[_Written], levels: _Dynamics, slurred: set[int], times: _TempoMap) -> list[Touch]:
    """Turn a staff's written notes into touches, one per key press (tied notes merged)."""
    touches: list[Touch] = []
    open_ties: dict[int, list[int]] = {}  # pitch -> indices of touches tied onwards
    for w in written:
        element, arts = w.element, w.element.articulations
        if any(isinstance(a, articulations.Staccato) for a in arts):
            liaison = LIAISON_STACCATO
        else:
            liaison = LIAISON_SLUR if id(element) in slurred else LIAISON_NORMAL
        accent = max((_accent(a) for a in arts), default=0.0)
        intensity = min(1.0, levels.intensity(w.onset, sudden=w.grace is None) + accent)
        start, end = _seconds(w, float(element.quarterLength), times)
        members = sorted(element.notes, key=lambda n: n.pitch.midi) if isinstance(element, chord.Chord) else [element]
        ties = [member.tie.type if member.tie is not None and w.grace is None else None for member in members]
        fingers = _fingers(arts, [tie not in ("stop", "continue") for tie in ties])
        for member, tie, finger in zip(members, ties, fingers, strict=True):
            pitch = member.pitch.midi
            tied = open_ties.get(pitch, ()) if tie in ("stop", "continue") else ()
            held = next((i for i in tied if abs(touches[i].end - start) < _SAME), None)
            if held is not None:
                first = touches[held]
                touches[held] = replace(first, end=end, liaison=liaison, finger=first.finger or finger)
                if tie == "stop":
                    open_ties[pitch].remove(held)
                continue
            grace = "" if w.grace is None else f"g{w.grace[0]}"
            ref = NoteRef(staff.part_id, w.measure, f"{staff.number}:{w.offset}{grace}@{pitch}")
            if tie in ("start", "continue"):
                open_ties.setdefault(pitch, []).append(len(touches))
            touches.append(Touch(0, pitch, start, end, intensity, liaison, staff.hand, source=ref, finger=finger))
    return touches


def _seconds(w: _Written, length: float, times: _TempoMap) -> tuple[float, float]:
    """Return start and end in seconds; a grace note takes its slot before the main note."""
    if w.grace is None:
        return times.at(w.onset), times.at(w.onset + length)
    k, run, main_length = w.grace
    beat = times.at(w.onset)
    main = times.at(w.onset + main_length) - beat
    slot = min(GRACE_MAX_S, max(GRACE_MIN_S, GRACE_FRACTION * main)) if main > 0 else GRACE_MAX_S
    return beat - (run - k) * slot, beat - (run - k - 1) * slot


def _accent(mark) -> float:
    if isinstance(mark, articulations.StrongAccent):
        return STRONG_ACCENT_BOOST
    # music21 makes spiccato an accented staccato; here it is a staccato only
    return ACCENT_BOOST if isinstance(mark, articulations.Accent) and not isinstance(mark, articulations.Staccato) else 0.0


def _fingers(arts, struck: list[bool]) -> list[int | None]:
    """Return the printed finger of each note of a note or chord (pitch order), None where unknown.

    ``struck`` marks the notes that are not the continuation of a tie: a chord whose tied
    notes carry no finger (as fingerings are printed) has one mark for each of the others.
    """
    digits = [re.search(r"\d", str(a.fingerNumber)) for a in arts if isinstance(a, articulations.Fingering)]
    marks = [int(d[0]) if d and d[0] in "12345" else None for d in digits]
    if len(struck) == 1:
        return marks[:1] or [None]
    if len(marks) == len(struck):
        return marks
    if len(marks) == sum(struck):
        given = iter(marks)
        return [next(given) if new else None for new in struck]
    return [None] * len(struck)
