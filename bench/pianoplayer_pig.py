"""pianoplayer 3.0.2 on the PIG test pieces, scored like pianofinger (not a test; docs/accuracy.md).

pianoplayer reads MusicXML (and, with an extra, MIDI, but writes fingerings only
for MusicXML input), not PIG text, so each piece's notes (from
``NNN-1_fingering.txt``) become a two-track MIDI file (track 0 the right hand,
track 1 the left, at 120 qpm so one second is two beats), which music21 turns
into a two-part MusicXML score (quantised); pianoplayer fingers it,
and its fingers are matched back to the PIG notes hand by hand
by aligning the pitch sequences (notes in onset order, chords low to high).
A note pianoplayer leaves unfingered or that does not align gets finger 0,
which matches no annotator.  The estimates are written as PIG text into OUTDIR
and scored with ``pianofinger benchmark PIG_DIR --estimates OUTDIR``.

    python -m venv /tmp/ppvenv && /tmp/ppvenv/bin/pip install pianoplayer==3.0.2
    python bench/pianoplayer_pig.py ../shared/data/pig --pianoplayer /tmp/ppvenv/bin/pianoplayer -o pp-estimates
    pianofinger benchmark ../shared/data/pig --estimates pp-estimates

pianoplayer is never a dependency of ours; it runs in its own virtual environment.
"""

from __future__ import annotations

import argparse
import difflib
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import mido

from pianofinger.benchmark import TEST_PIECES, annotator_files, fingering_folder

TICKS_PER_BEAT = 480
TICKS_PER_SECOND = 960  # 120 quarter notes a minute


def pig_rows(path: Path) -> list[list[str]]:
    """The note lines of a PIG file, split into columns."""
    lines = path.read_text(encoding="utf-8-sig").splitlines()
    return [line.split() for line in lines if line.strip() and not line.startswith("//")]


def write_midi(rows, path: Path) -> None:
    """A two-track MIDI file of the PIG notes: channel 0 (right hand) on track 0, 1 on track 1."""
    from pianofinger.score.pig import pitch_from_spelling

    song = mido.MidiFile(ticks_per_beat=TICKS_PER_BEAT)
    for channel in ("0", "1"):
        events = []
        for row in rows:
            if row[6] != channel:
                continue
            pitch = pitch_from_spelling(row[3])
            start = round(float(row[1]) * TICKS_PER_SECOND)
            end = max(round(float(row[2]) * TICKS_PER_SECOND), start + 1)
            events.append((start, 1, mido.Message("note_on", note=pitch, velocity=max(1, int(row[4])))))
            events.append((end, 0, mido.Message("note_off", note=pitch, velocity=0)))
        track = mido.MidiTrack()
        if channel == "0":
            track.append(mido.MetaMessage("set_tempo", tempo=500_000, time=0))
        now = 0
        for tick, _, message in sorted(events, key=lambda e: (e[0], e[1])):
            track.append(message.copy(time=tick - now))
            now = tick
        song.tracks.append(track)
    song.save(path)


def pianoplayer_fingers(xml: Path) -> list[list[tuple[int, int]]]:
    """(MIDI pitch, finger or 0) of the notes of each part of pianoplayer's output, in onset
    order, chords low to high."""
    from music21 import converter

    score = converter.parse(str(xml))
    parts = []
    for part in score.parts:
        notes = []
        for element in part.recurse().notes:
            members = list(element.notes) if element.isChord else [element]
            fingers = [a.fingerNumber for a in element.articulations if hasattr(a, "fingerNumber")]
            for n in members:
                own = [a.fingerNumber for a in n.articulations if hasattr(a, "fingerNumber")]
                finger = own[0] if own else (fingers[members.index(n)] if len(fingers) == len(members) else 0)
                if n.tie is not None and n.tie.type != "start":
                    continue
                notes.append((float(element.getOffsetInHierarchy(score)), n.pitch.midi, int(finger or 0)))
        parts.append([(pitch, finger) for _, pitch, finger in sorted(notes)])
    return parts


def estimate_piece(source: Path, out: Path, executable: str) -> tuple[float, int, int]:
    """Run pianoplayer on one piece; write the PIG estimate; return (seconds, notes, aligned)."""
    from pianofinger.score.pig import pitch_from_spelling

    rows = pig_rows(source)
    with tempfile.TemporaryDirectory() as work:
        midi, score, xml = Path(work) / "piece.mid", Path(work) / "piece.musicxml", Path(work) / "out.xml"
        write_midi(rows, midi)
        from music21 import converter

        converter.parse(str(midi), quantizePost=True).write("musicxml", str(score))
        began = time.perf_counter()
        done = subprocess.run([executable, str(score), "-o", str(xml), "--quiet", "-z", "--manual-routing",
                               "-rpart", "0", "-lpart", "1"], capture_output=True, text=True, check=False)
        seconds = time.perf_counter() - began
        parts = pianoplayer_fingers(xml) if done.returncode == 0 and xml.is_file() else [[], []]
    fingers = ["0"] * len(rows)
    aligned = 0
    for channel, part, sign in (("0", parts[0] if parts else [], 1), ("1", parts[1] if len(parts) > 1 else [], -1)):
        mine = sorted((float(r[1]), pitch_from_spelling(r[3]), i) for i, r in enumerate(rows) if r[6] == channel)
        matcher = difflib.SequenceMatcher(None, [p for _, p, _ in mine], [p for p, _ in part], autojunk=False)
        for block in matcher.get_matching_blocks():
            for j in range(block.size):
                finger = part[block.b + j][1]
                if 1 <= finger <= 5:
                    fingers[mine[block.a + j][2]] = str(sign * finger)
                    aligned += 1
    text = "//Version: PianoFingering_v170101\n" + "".join(
        "\t".join(row[:7] + [finger]) + "\n" for row, finger in zip(rows, fingers))
    out.write_text(text, encoding="utf-8")
    return seconds, len(rows), aligned


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pig_dir", type=Path)
    parser.add_argument("--pianoplayer", required=True, help="the pianoplayer script of its own venv")
    parser.add_argument("-o", "--output", type=Path, default=Path("pp-estimates"))
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    folder = fingering_folder(args.pig_dir)
    args.output.mkdir(parents=True, exist_ok=True)
    todo = [(annotator_files(folder, p)[0], p) for p in TEST_PIECES]
    total_s = total_notes = total_aligned = 0
    with ThreadPoolExecutor(args.jobs) as pool:
        futures = [pool.submit(estimate_piece, src, args.output / src.name, args.pianoplayer) for src, _ in todo]
        for (_, piece), future in zip(todo, futures):
            seconds, notes, aligned = future.result()
            total_s, total_notes, total_aligned = total_s + seconds, total_notes + notes, total_aligned + aligned
            print(f"{piece:03d}: {notes} notes, {aligned} fingered and aligned, {seconds:.1f} s", file=sys.stderr)
    print(f"{len(todo)} pieces, {total_notes} notes, {total_aligned} fingered and aligned, "
          f"{total_s:.0f} s of pianoplayer time ({total_notes / total_s:.1f} notes/s)")


if __name__ == "__main__":
    main()
