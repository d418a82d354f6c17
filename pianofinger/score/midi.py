"""MIDI reader: a Standard MIDI File becomes the touches of both hands (through mido).

Timing. In type 0 and 1 files every ``set_tempo`` of every track applies to
all tracks; in type 2 files each track keeps its own. Without ``set_tempo`` a
file plays at MIDI's default 120 quarter notes per minute
(``tempo_source="default"``); ``tempo`` replaces every tempo (``"override"``).

Notes. ``note_on`` with velocity 0 is a ``note_off``. Repeated ``note_on`` of
one pitch on one channel of one track pair with the releases first in, first
out. A release without a pending ``note_on`` is ignored; a note never released
ends with its track (warning); a note of no duration lasts ``MIN_DURATION_S``
(warning). Notes of one hand on one key that begin within 20 ms of each other
(two tracks doubling a voice) are one touch, the longer (a warning counts
them), and a key struck again while held is released at the new stroke
(:func:`~pianofinger.score.timing.one_press_per_key`, as for MusicXML voices).
The sustain pedal (CC64) and other controllers are ignored.
Intensity is velocity / 127; liaison comes from the timing
(:mod:`pianofinger.score.timing`). A touch's source is ``NoteRef("track N",
None, "eK")``, K the index of its ``note_on`` among the events of track N.

Instruments. Notes on the percussion channel (10) or on a General MIDI
program that is not a keyboard (:data:`KEYBOARD_PROGRAMS`; a channel without
``program_change`` is a piano) are skipped, with a warning per track, as the
MusicXML reader skips parts of other instruments; a file with no keyboard
note is refused.

Hands, in this order:

1. ``split`` given: pitch >= ``split`` is right, the rest left.
2. Two or more tracks hold notes (or else, two or more channels do): of the two
   tracks (channels) with most notes, the one of higher mean pitch is the right
   hand and the other the left. Any further track (channel) joins the hand whose
   mean pitch is nearer its own, with a warning. Tracks without notes (such as
   a conductor track of tempo and meter) play no part.
3. Otherwise a dynamic split, onset group by onset group (notes within 20 ms,
   :mod:`pianofinger.timeline`). The split point starts at middle C (60). Of
   the ways to cut a group's sorted pitches into a low (left) and a high
   (right) part, take the one where each hand strikes at most
   ``HAND_MAX_NOTES`` notes spanning at most ``HAND_SPAN_SEMITONES``, whose
   split point lies nearest the previous one (ties: the narrower wider hand,
   then fewer left-hand notes). The split point then moves only as far as that
   cut requires. Groups that no cut keeps within reach take the cut that
   exceeds it least, with a warning.
"""

from __future__ import annotations

import logging
import struct
from collections import defaultdict, deque
from dataclasses import dataclass, replace
from pathlib import Path

import mido
import numpy as np

from pianofinger.errors import ScoreError, located
from pianofinger.score.timing import MIN_DURATION_S, lengthen_empty, liaisons_from_timing, one_press_per_key
from pianofinger.timeline import ONSET_TOLERANCE_S, group_onsets
from pianofinger.touches import LIAISON_NORMAL, Hand, NoteRef, Piece, Touch, make_piece

log = logging.getLogger(__name__)

#: MIDI's tempo when a file sets none, microseconds per quarter note (120 per minute).
MIDI_DEFAULT_TEMPO_US = 500_000

#: Dynamic split: widest span of one hand's notes struck together, semitones (a major
#: ninth, within reach of a medium hand).
HAND_SPAN_SEMITONES = 14

#: Dynamic split: most notes one hand strikes together.
HAND_MAX_NOTES = 5

#: Dynamic split: the split point before the first chord, MIDI key (middle C).
INITIAL_SPLIT = 60

#: General MIDI programs (0-based, as in the file) of keyboard instruments: pianos, electric
#: pianos, harpsichord, clavinet, celesta (0-8), organs and accordions (16-21, 23; 22 is the
#: harmonica). Notes on other programs, or on the percussion channel, are skipped.
KEYBOARD_PROGRAMS = frozenset(range(0, 9)) | frozenset(range(16, 22)) | {23}

#: The General MIDI percussion channel (0-based).
PERCUSSION_CHANNEL = 9

#: What mido raises on a file it cannot parse.
_PARSE_ERRORS = (OSError, EOFError, ValueError, LookupError, TypeError, struct.error,
                 mido.KeySignatureError)


@dataclass(frozen=True, slots=True)
class _Note:
    """A paired note_on/note_off: ticks, velocity 1-127, and where it was in the file."""

    pitch: int
    start_tick: int
    end_tick: int
    velocity: int
    track: int
    channel: int
    event: int
    #: the General MIDI program in force on its channel when it began (0, a piano, if none)
    program: int

    @property
    def on_keyboard(self) -> bool:
        """Whether a keyboard instrument plays it (:data:`KEYBOARD_PROGRAMS`, not percussion)."""
        return self.channel != PERCUSSION_CHANNEL and self.program in KEYBOARD_PROGRAMS


def read_midi(path: Path, tempo: float | None = None, split: int | None = None) -> Piece:
    """Read a MIDI file into a :class:`~pianofinger.touches.Piece` (rules in the module doc).

    Parameters
    ----------
    path : Path
        A Standard MIDI File, type 0, 1 or 2.
    tempo : float, optional
        Quarter notes per minute, replacing every ``set_tempo`` of the file.
    split : int, optional
        MIDI key from which notes go to the right hand, replacing the hand
        assignment by tracks, channels or the dynamic split.

    Raises
    ------
    ScoreError
        If the file is not a readable MIDI file or holds no notes.
    """
    midi = _parse(path)
    warnings: list[str] = []
    notes = _paired_notes(midi, warnings)
    if not notes:
        raise ScoreError(located(path, "has no notes"))
    notes = _keyboard_notes(notes, path, warnings)
    tempos = _tempo_events(midi)
    if tempo is not None:
        tempo_source = "override"
        tempos = [[(0, 60e6 / tempo)] for _ in midi.tracks]
    else:
        tempo_source = "score" if any(tempos) else "default"
    starts, ends = _seconds_of(notes, tempos, midi.ticks_per_beat)
    ends, lengthened = lengthen_empty(starts, ends)
    if lengthened:
        warnings.append(f"{lengthened} notes of no duration were given {MIN_DURATION_S:g} s")
    pitches = [n.pitch for n in notes]
    hands = _hands(notes, pitches, starts, split, warnings)
    pressed = [
        Touch(0, n.pitch, float(starts[i]), float(ends[i]), n.velocity / 127, LIAISON_NORMAL,
              hands[i], source=NoteRef(f"track {n.track}", None, f"e{n.event}"))
        for i, n in enumerate(notes)
    ]
    touches = one_press_per_key(pressed, ONSET_TOLERANCE_S)
    if len(touches) < len(pressed):
        warnings.append(f"{len(pressed) - len(touches)} notes struck on a key the same hand strikes at once "
                        "were merged into one touch")
    for hand in Hand:
        mine = [i for i, t in enumerate(touches) if t.hand is hand]
        liaisons = liaisons_from_timing([touches[i].start for i in mine], [touches[i].end for i in mine])
        for i, liaison in zip(mine, liaisons, strict=True):
            touches[i] = replace(touches[i], liaison=float(liaison))
    for message in warnings:
        log.warning("%s: %s", path, message)
    return make_piece(touches, path, "midi", title=_title(midi), tempo_source=tempo_source,
                      warnings=tuple(warnings))


def _parse(path: Path) -> mido.MidiFile:
    """Return the parsed file, or raise a one-line :class:`ScoreError`."""
    try:
        midi = mido.MidiFile(path)
    except _PARSE_ERRORS as err:
        detail = "the file ends too early" if isinstance(err, EOFError) else str(err)
        detail = detail.splitlines()[0] if detail.strip() else type(err).__name__
        raise ScoreError(located(path, f"not a readable MIDI file ({detail})")) from None
    if midi.type not in (0, 1, 2):
        raise ScoreError(located(path, f"not a readable MIDI file (format {midi.type})"))
    if midi.ticks_per_beat <= 0:
        raise ScoreError(located(path, "not a readable MIDI file (SMPTE time division)"))
    return midi


def _paired_notes(midi: mido.MidiFile, warnings: list[str]) -> list[_Note]:
    """Pair every track's note_on and note_off events into notes, in file order."""
    notes = []
    unreleased = 0
    for track_index, track in enumerate(midi.tracks):
        pending: dict[tuple[int, int], deque] = defaultdict(deque)
        programs: dict[int, int] = defaultdict(int)
        tick = 0
        for event, message in enumerate(track):
            tick += message.time
            if message.type == "program_change":
                programs[message.channel] = message.program
            elif message.type == "note_on" and message.velocity > 0:
                pending[message.channel, message.note].append((tick, message.velocity, event,
                                                               programs[message.channel]))
            elif message.type in ("note_on", "note_off"):
                key = (message.channel, message.note)
                if pending[key]:
                    start, velocity, on_event, program = pending[key].popleft()
                    notes.append(_Note(message.note, start, tick, velocity, track_index,
                                       message.channel, on_event, program))
        for (channel, pitch), queue in pending.items():
            unreleased += len(queue)
            notes.extend(_Note(pitch, start, tick, velocity, track_index, channel, on_event, program)
                         for start, velocity, on_event, program in queue)
    if unreleased:
        warnings.append(f"{unreleased} notes never released; they end with their track")
    return notes


def _keyboard_notes(notes: list[_Note], path: Path, warnings: list[str]) -> list[_Note]:
    """The notes a keyboard plays; the others are skipped with a warning per track.

    Raises
    ------
    ScoreError
        If no note is on a keyboard program.
    """
    kept = [n for n in notes if n.on_keyboard]
    if not kept:
        raise ScoreError(located(path, "has no keyboard part: every note is on the percussion channel or a "
                                       "General MIDI program other than a piano, organ or accordion"))
    skipped: dict[int, list[_Note]] = defaultdict(list)
    for n in notes:
        if not n.on_keyboard:
            skipped[n.track].append(n)
    for track, members in sorted(skipped.items()):
        what = sorted({"percussion" if n.channel == PERCUSSION_CHANNEL else f"program {n.program + 1}"
                       for n in members})
        warnings.append(f"skipping track {track} ({len(members)} notes, {', '.join(what)}): not a keyboard")
    return kept


def _tempo_events(midi: mido.MidiFile) -> list[list[tuple[int, int]]]:
    """Return, per track, the (tick, microseconds per quarter) tempo changes that apply to it."""
    own = []
    for track in midi.tracks:
        tick, changes = 0, []
        for message in track:
            tick += message.time
            if message.type == "set_tempo":
                changes.append((tick, message.tempo))
        own.append(changes)
    if midi.type == 2:
        return own
    shared = sorted((change for changes in own for change in changes), key=lambda c: c[0])
    return [shared for _ in midi.tracks]


def _seconds_of(notes, tempos, ticks_per_beat: int) -> tuple[np.ndarray, np.ndarray]:
    """Return the onsets and releases of the notes in seconds, through each track's tempo map."""
    tracks = np.array([n.track for n in notes])
    ticks = np.array([(n.start_tick, n.end_tick) for n in notes])
    seconds = np.empty(ticks.shape)
    for track_index in set(tracks.tolist()):
        mine = tracks == track_index
        seconds[mine] = _seconds_at(ticks[mine], tempos[track_index], ticks_per_beat)
    return seconds[:, 0], seconds[:, 1]


def _seconds_at(ticks: np.ndarray, changes, ticks_per_beat: int) -> np.ndarray:
    """Return the time in seconds of absolute ticks under (tick, microseconds) tempo changes.

    Before the first change MIDI's default tempo holds; of changes at one tick the last wins.
    """
    begins = np.array([0] + [tick for tick, _ in changes])
    tempo_us = np.array([MIDI_DEFAULT_TEMPO_US] + [tempo for _, tempo in changes])
    seconds_per_tick = tempo_us / (1e6 * ticks_per_beat)
    elapsed = np.concatenate(([0.0], np.cumsum(np.diff(begins) * seconds_per_tick[:-1])))
    segment = np.searchsorted(begins, ticks, side="right") - 1
    return elapsed[segment] + (ticks - begins[segment]) * seconds_per_tick[segment]


def _hands(notes, pitches, starts, split, warnings) -> list[Hand]:
    """Return the hand of each note: by ``split``, tracks, channels or the dynamic split."""
    if split is not None:
        return [Hand.RIGHT if p >= split else Hand.LEFT for p in pitches]
    for kind, key in (("track", lambda n: n.track), ("channel", lambda n: n.channel)):
        labels = [key(n) for n in notes]
        if len(set(labels)) >= 2:
            return _hands_by_stream(labels, pitches, kind, warnings)
    return _dynamic_split(pitches, starts, warnings)


def _hands_by_stream(labels, pitches, kind: str, warnings: list[str]) -> list[Hand]:
    """Give the higher of the two largest streams (tracks or channels) the right hand."""
    members: dict[int, list[int]] = defaultdict(list)
    for label, pitch in zip(labels, pitches, strict=True):
        members[label].append(pitch)
    mean = {label: float(np.mean(p)) for label, p in members.items()}
    largest = sorted(members, key=lambda label: (-len(members[label]), label))
    left, right = sorted(largest[:2], key=lambda label: (mean[label], -label))
    hand_of = {left: Hand.LEFT, right: Hand.RIGHT}
    for label in largest[2:]:
        nearer_right = abs(mean[label] - mean[right]) <= abs(mean[label] - mean[left])
        hand_of[label] = Hand.RIGHT if nearer_right else Hand.LEFT
        warnings.append(
            f"{kind} {label} ({len(members[label])} notes) merged into the "
            f"{hand_of[label].value} hand ({kind} {right} is right, {kind} {left} left)"
        )
    return [hand_of[label] for label in labels]


def _dynamic_split(pitches, starts, warnings: list[str]) -> list[Hand]:
    """Split one stream of notes between the hands, chord by chord (see the module doc)."""
    order = sorted(range(len(pitches)), key=lambda i: (starts[i], pitches[i]))
    hands = [Hand.RIGHT] * len(pitches)
    split, cramped = INITIAL_SPLIT, 0
    for group in group_onsets([starts[i] for i in order]):
        members = sorted((order[g] for g in group), key=lambda i: pitches[i])
        left_count, split, excess = _best_cut([pitches[i] for i in members], split)
        cramped += excess > 0
        for i in members[:left_count]:
            hands[i] = Hand.LEFT
    if cramped:
        warnings.append(
            f"{cramped} chords could not be split with each hand within "
            f"{HAND_SPAN_SEMITONES} semitones and {HAND_MAX_NOTES} notes"
        )
    return hands


def _best_cut(pitches: list[int], previous: int) -> tuple[int, int, int]:
    """Choose where to cut one chord's ascending pitches between the hands.

    Returns
    -------
    tuple of int
        Number of notes going left, the new split point (MIDI key; notes at or
        above it are right) and how far the cut exceeds the hands' reach
        (semitones plus notes; 0 when within reach).
    """
    best = None
    for cut in range(len(pitches) + 1):
        low, high = pitches[:cut], pitches[cut:]
        if low and high and low[-1] == high[0]:
            continue  # a split point cannot separate equal pitches
        floor = low[-1] + 1 if low else 0
        ceiling = high[0] if high else 128
        point = min(max(previous, floor), ceiling)
        spans = [part[-1] - part[0] if part else 0 for part in (low, high)]
        excess = sum(max(0, s - HAND_SPAN_SEMITONES) for s in spans) + sum(
            max(0, len(part) - HAND_MAX_NOTES) for part in (low, high)
        )
        key = (excess, abs(point - previous), max(spans), cut)
        if best is None or key < best[0]:
            best = (key, cut, point)
    (excess, *_), cut, point = best
    return cut, point, excess


def _title(midi: mido.MidiFile) -> str:
    """Return the name of the first track (the file has one), or an empty string."""
    return next((m.name.strip() for m in midi.tracks[0] if m.type == "track_name"), "")
