"""Write a fingering as a PIG fingering file (format in /work/shared/data/README.md).

One note a line, tab separated: ``id onset offset spelled-pitch onset-velocity
offset-velocity channel finger``, after a ``//Version: PianoFingering_v170101`` header.
Channel 0 is the right hand with fingers 1..5, channel 1 the left with -1..-5; a note
without a finger gets 0.

A piece read from a PIG file is written back line by line: every byte of the source
stays as it was (header, ids, times, spellings, velocities, separators, line ends) except
the finger column. Any other piece is written from its touches: ids in time order (onset,
then right hand first, then pitch), pitches spelled with sharps, onset velocity
``round(intensity * 127)``, offset velocity ``OFFSET_VELOCITY``, times in seconds to the
microsecond.
"""

from __future__ import annotations

import codecs
import re
from pathlib import Path

from pianofinger.fingering import Fingering
from pianofinger.touches import Hand, Touch, pitch_name
from pianofinger.writers import write_atomic

HEADER = "//Version: PianoFingering_v170101"
#: Offset (release) velocity written for every note, as in the PIG files.
OFFSET_VELOCITY = 80
CHANNEL = {Hand.RIGHT: 0, Hand.LEFT: 1}

_LINE = re.compile(r"[^\r\n]*(?:\r\n|\n|\r)|[^\r\n]+\Z")
#: A note line: its first seven columns, then the finger column if there is one.
_NOTE = re.compile(r"(\s*(\S+)(?:\s+\S+){6})(?:(\s+)\S+)?(\s*)")


def write_pig(fingering: Fingering, output: Path) -> None:
    """Write a fingering of both hands to ``output`` as a PIG file, atomically.

    Parameters
    ----------
    fingering : Fingering
        The fingering; if its piece was read from a PIG file, that file is re-read.
    output : Path
        The file to write; never the file the piece came from.

    Raises
    ------
    ValueError
        If ``output`` is the source file, or the source file's note ids no longer
        match the touches.
    """
    output = Path(output)
    piece = fingering.piece
    source = Path(piece.path) if piece.path is not None else None
    if source is not None and (output.resolve() == source.resolve() or (output.exists() and output.samefile(source))):
        raise ValueError(f"Expected an output other than the source, got {output}")
    if piece.format == "pig" and source is not None:
        data = source.read_bytes()
        bom = codecs.BOM_UTF8 if data.startswith(codecs.BOM_UTF8) else b""
        text = _refinger(data[len(bom):].decode("utf-8"), fingering)
        write_atomic(output, bom + text.encode("utf-8"))
    else:
        write_atomic(output, _from_touches(fingering).encode("utf-8"))


def finger_column(touch: Touch, finger: int | None) -> str:
    """Return the PIG finger of a touch: 1..5 for the right hand, -1..-5 for the left, 0 for none."""
    if finger is None:
        return "0"
    return str(finger if touch.hand is Hand.RIGHT else -finger)


def _refinger(text: str, fingering: Fingering) -> str:
    """Return a PIG file's text with the finger column of every note line set from ``fingering``."""
    by_id = {}
    for touch, finger in fingering.fingered():
        if touch.source is None:
            raise ValueError(f"Expected touches read from the PIG file, got touch {touch.index} without a source")
        by_id[touch.source.note] = finger_column(touch, finger)
    lines = []
    seen = set()
    for line in _LINE.findall(text):
        body = line.rstrip("\r\n")
        end = line[len(body):]
        note = _NOTE.fullmatch(body) if not body.lstrip().startswith("//") else None
        if note is not None:
            columns, note_id, gap, trail = note.groups()
            if note_id not in by_id:
                raise ValueError(f"Expected a touch for note {note_id} of the PIG file, found none")
            seen.add(note_id)
            body = columns + (gap or "\t") + by_id[note_id] + trail
        lines.append(body + end)
    if unseen := by_id.keys() - seen:
        raise ValueError(f"Expected the PIG file to hold notes {sorted(unseen)[:5]}, found none")
    return "".join(lines)


def _from_touches(fingering: Fingering) -> str:
    """Return PIG text for the touches of both hands, numbered in time order."""
    notes = sorted(fingering.fingered(), key=lambda tf: (tf[0].start, CHANNEL[tf[0].hand], tf[0].pitch))
    lines = [HEADER]
    for i, (touch, finger) in enumerate(notes):
        velocity = min(max(round(touch.intensity * 127), 1), 127)
        lines.append("\t".join((
            str(i), _seconds(touch.start), _seconds(touch.end), pitch_name(touch.pitch),
            str(velocity), str(OFFSET_VELOCITY), str(CHANNEL[touch.hand]), finger_column(touch, finger),
        )))
    return "\n".join(lines) + "\n"


def _seconds(value: float) -> str:
    """Seconds to the microsecond, without trailing zeros (0.156289, 1.5, 0)."""
    return f"{value:.6f}".rstrip("0").rstrip(".")
