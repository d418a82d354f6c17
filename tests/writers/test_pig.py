"""PIG writer: PIG files round-trip with only the finger column changed; other pieces are written from touches."""

from __future__ import annotations

from pathlib import Path

import pytest

from pianofinger import Hand, load_piece
from pianofinger.score.pig import pitch_from_spelling
from pianofinger.writers.pig import HEADER, write_pig

FIXTURES = Path(__file__).resolve().parents[2] / "fixtures"

SOURCE = (
    "//Version: PianoFingering_v170101\r\n"
    "0\t0.0\t0.495\tC4\t64\t80\t0\t1\r\n"
    "1\t0.5\t0.6\tD4\t127\t80\t0\t2_1\r\n"
    "2\t1.0\t1.5\tEb4\t0\t80\t0\t4_\r\n"
    "3\t0.0\t1.0\tC3\t100\t80\t1\t-5\r\n"
    "4\t0.0\t1.0\tG3\t100\t80\t1\t-1_-2\r\n"
    "5\t1.0\t2.0000\tBb2\t100\t80\t1\r\n"  # no finger column, time written with trailing zeros
)


def notes(piece):
    return [(t.hand, t.pitch, t.start, t.end, t.intensity, t.source) for t in piece.right + piece.left]


def columns(text: str) -> list[list[str]]:
    return [line.split("\t") for line in text.splitlines()[1:]]


@pytest.fixture
def pig_file(tmp_path) -> Path:
    path = tmp_path / "001-1_fingering.txt"
    path.write_bytes(SOURCE.encode("utf-8"))
    return path


def test_round_trip_replaces_only_the_finger_column(pig_file, tmp_path, fingering_of):
    piece = load_piece(pig_file)
    fingering = fingering_of(piece, lambda t: None if t.pitch == 63 else 1 + t.pitch % 5)
    output = tmp_path / "out.txt"
    write_pig(fingering, output)
    written = output.read_bytes().decode("utf-8")
    assert written == (
        "//Version: PianoFingering_v170101\r\n"
        "0\t0.0\t0.495\tC4\t64\t80\t0\t1\r\n"
        "1\t0.5\t0.6\tD4\t127\t80\t0\t3\r\n"
        "2\t1.0\t1.5\tEb4\t0\t80\t0\t0\r\n"
        "3\t0.0\t1.0\tC3\t100\t80\t1\t-4\r\n"
        "4\t0.0\t1.0\tG3\t100\t80\t1\t-1\r\n"
        "5\t1.0\t2.0000\tBb2\t100\t80\t1\t-2\r\n"
    )
    again = load_piece(output)
    assert notes(again) == notes(piece)
    assert [t.finger for t in again.right + again.left] == [f for _, f in fingering.fingered()]


def test_real_pig_file_round_trips_byte_for_byte(pig_folder, tmp_path, fingering_of):
    source = pig_folder / "FingeringFiles" / "001-1_fingering.txt"
    piece = load_piece(source)
    output = tmp_path / "out.txt"
    write_pig(fingering_of(piece, lambda t: t.finger), output)  # the file's own fingers
    before, after = source.read_bytes().splitlines(keepends=True), output.read_bytes().splitlines(keepends=True)
    assert len(after) == len(before) and after[0] == before[0]
    for old, new in zip(before[1:], after[1:], strict=True):
        kept, _, finger = old.rstrip(b"\r\n").rpartition(b"\t")
        assert new.rstrip(b"\r\n").rpartition(b"\t")[0] == kept
        assert new[len(new.rstrip(b"\r\n")):] == old[len(old.rstrip(b"\r\n")):]
        if b"_" not in finger:  # a substitution "4_1" keeps only the finger that strikes: "4"
            assert new == old
        else:
            assert new.rstrip(b"\r\n").rpartition(b"\t")[2] == finger.split(b"_")[0]


def test_written_from_touches(tmp_path, fingering_of):
    piece = load_piece(FIXTURES / "demo_minuet.musicxml")
    fingering = fingering_of(piece, lambda t: None if t.index == 0 and t.hand is Hand.LEFT else 1 + t.index % 5)
    output = tmp_path / "minuet.txt"
    write_pig(fingering, output)
    text = output.read_text(encoding="utf-8")
    assert text.startswith(HEADER + "\n") and text.endswith("\n")
    rows = columns(text)
    assert [row[0] for row in rows] == [str(i) for i in range(piece.note_count)]
    onsets = [(float(row[1]), row[6], pitch_from_spelling(row[3])) for row in rows]
    assert onsets == sorted(onsets)  # time order, the right hand (channel 0) first, then by pitch
    assert all("b" not in row[3] for row in rows) and {row[5] for row in rows} == {"80"}
    by_pitch_and_start = {(t.pitch, round(t.start, 6)): (t, f) for t, f in fingering.fingered()}
    for row in rows:
        touch, finger = by_pitch_and_start[(pitch_from_spelling(row[3]), float(row[1]))]
        assert float(row[2]) == pytest.approx(touch.end, abs=1e-6)
        assert int(row[4]) == round(touch.intensity * 127)
        assert row[6] == ("0" if touch.hand is Hand.RIGHT else "1")
        assert int(row[7]) == (0 if finger is None else finger if touch.hand is Hand.RIGHT else -finger)
    again = load_piece(output)
    for side in Hand:
        assert [(t.pitch, t.start) for t in again.touches(side)] == [
            (t.pitch, pytest.approx(t.start, abs=1e-6)) for t in piece.touches(side)
        ]
        assert [t.finger for t in again.touches(side)] == list(fingering.hand(side).fingers)


def test_never_over_the_source(pig_file, fingering_of):
    fingering = fingering_of(load_piece(pig_file))
    with pytest.raises(ValueError, match="other than the source"):
        write_pig(fingering, pig_file.parent / "." / pig_file.name)
    assert pig_file.read_bytes() == SOURCE.encode("utf-8")


def test_a_changed_source_is_refused(pig_file, tmp_path, fingering_of):
    fingering = fingering_of(load_piece(pig_file))
    pig_file.write_bytes(SOURCE.replace("5\t1.0", "6\t1.0").encode("utf-8"))
    with pytest.raises(ValueError, match="note 6"):
        write_pig(fingering, tmp_path / "out.txt")
