"""``load_piece``: which reader a file goes to, and the errors raised before any reader runs."""

from __future__ import annotations

import re

import mido
import pytest

from pianofinger import Piece, ScoreError, UnsupportedFormatError, load_piece
from pianofinger.score import FORMAT_BY_SUFFIX, format_of

READERS = {
    "musicxml": "pianofinger.score.musicxml.read_musicxml",
    "midi": "pianofinger.score.midi.read_midi",
    "pig": "pianofinger.score.pig.read_pig",
}


@pytest.fixture
def calls(monkeypatch):
    """Replace the three readers by recorders; returns the list of (reader, path, kwargs)."""
    seen = []
    for kind, target in READERS.items():
        def fake(path, _kind=kind, **kwargs):
            seen.append((_kind, path, kwargs))
            return Piece(right=(), left=(), path=path, format=_kind)

        monkeypatch.setattr(target, fake)
    return seen


@pytest.mark.parametrize(
    ("name", "kind"),
    [("a.musicxml", "musicxml"), ("a.xml", "musicxml"), ("a.mxl", "musicxml"), ("A.MXL", "musicxml"),
     ("a.mid", "midi"), ("a.midi", "midi"), ("B.MID", "midi"), ("001-1_fingering.txt", "pig")],
)  # fmt: skip
def test_suffix_chooses_the_reader(tmp_path, calls, name, kind):
    path = tmp_path / name
    path.write_bytes(b"x")
    piece = load_piece(str(path))  # a str is fine too
    assert piece.format == kind
    assert [(c[0], c[1]) for c in calls] == [(kind, path)]


def test_every_suffix_names_a_known_reader():
    assert set(FORMAT_BY_SUFFIX.values()) == set(READERS)
    assert all(s == s.lower() and s.startswith(".") for s in FORMAT_BY_SUFFIX)


def test_format_overrides_the_suffix(tmp_path, calls):
    path = tmp_path / "score.mid"
    path.write_bytes(b"x")
    load_piece(path, format="musicxml", tempo=90.0)
    assert calls == [("musicxml", path, {"tempo": 90.0})]
    assert format_of(tmp_path / "anything.doc", "pig") == "pig"


def test_options_reach_the_reader(tmp_path, calls):
    for name in ("a.musicxml", "b.mid", "c.txt"):
        (tmp_path / name).write_bytes(b"x")
    load_piece(tmp_path / "a.musicxml", tempo=60.0, split=60)
    load_piece(tmp_path / "b.mid", tempo=60.0, split=60)
    load_piece(tmp_path / "c.txt", tempo=60.0, split=60)
    assert [(c[0], c[2]) for c in calls] == [
        ("musicxml", {"tempo": 60.0}),  # split only means something for MIDI
        ("midi", {"tempo": 60.0, "split": 60}),
        ("pig", {}),  # PIG files carry seconds already
    ]


def test_real_files_of_each_format(tmp_path, fixtures):
    midi = mido.MidiFile(ticks_per_beat=480)
    midi.tracks.append(mido.MidiTrack([
        mido.Message.from_str("note_on channel=0 note=60 velocity=64 time=0"),
        mido.Message.from_str("note_off channel=0 note=60 velocity=0 time=480"),
    ]))  # fmt: skip
    midi.save(tmp_path / "one.mid")
    (tmp_path / "001-1_fingering.txt").write_text("//Version: PianoFingering_v170101\n0\t0.0\t0.5\tC4\t64\t80\t0\t1\n")
    assert load_piece(tmp_path / "one.mid").format == "midi"
    assert load_piece(tmp_path / "001-1_fingering.txt").format == "pig"
    assert load_piece(fixtures / "chords.musicxml").format == "musicxml"


def test_missing_file(tmp_path):
    path = tmp_path / "gone.musicxml"
    with pytest.raises(ScoreError, match=rf"^{re.escape(str(path))}: no such file$"):
        load_piece(path)


def test_directory(tmp_path):
    folder = tmp_path / "scores.musicxml"
    folder.mkdir()
    with pytest.raises(ScoreError, match=rf"^{re.escape(str(folder))}: is a folder, not a score file$"):
        load_piece(folder)


@pytest.mark.parametrize("name", ["empty.musicxml", "empty.mxl", "empty.mid", "empty.txt"])
def test_empty_file(tmp_path, name):
    path = tmp_path / name
    path.touch()
    with pytest.raises(ScoreError, match=rf"^{re.escape(str(path))}: the file is empty$"):
        load_piece(path)


@pytest.mark.parametrize(("name", "shown"), [("letter.doc", "'.doc'"), ("README", "'(no suffix)'")])
def test_unknown_suffix(tmp_path, name, shown):
    path = tmp_path / name
    path.write_text("not a score")
    with pytest.raises(UnsupportedFormatError, match=rf"^{re.escape(str(path))}: unknown file type {re.escape(shown)}"):
        load_piece(path)
    with pytest.raises(ScoreError, match=r"expected one of \.mid \.midi \.musicxml \.mxl \.txt \.xml$"):
        load_piece(path)  # an UnsupportedFormatError is a ScoreError


def test_unknown_suffix_is_reported_before_a_missing_file(tmp_path):
    with pytest.raises(UnsupportedFormatError, match="unknown file type '.doc'"):
        load_piece(tmp_path / "gone.doc")


def test_bad_format_name(tmp_path):
    path = tmp_path / "score.musicxml"
    path.write_text("<score-partwise/>")
    with pytest.raises(
        UnsupportedFormatError,
        match=rf"^{re.escape(str(path))}: expected a format among musicxml, midi, pig, got 'abc'$",
    ):
        load_piece(path, format="abc")


@pytest.mark.parametrize("tempo", [0.0, -5.0])
def test_non_positive_tempo_is_a_programming_error(fixtures, tempo):
    with pytest.raises(ValueError, match="Expected a tempo > 0") as caught:
        load_piece(fixtures / "chords.musicxml", tempo=tempo)
    assert not isinstance(caught.value, ScoreError)
