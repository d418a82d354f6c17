"""MIDI reader: golden tests on MIDI built inline from mido message text."""

from __future__ import annotations

from pathlib import Path

import mido
import pytest

from pianofinger.errors import ScoreError
from pianofinger.score import load_piece
from pianofinger.score.midi import read_midi
from pianofinger.score.timing import liaisons_from_timing
from pianofinger.touches import NoteRef

FIXTURES = Path(__file__).resolve().parents[2] / "fixtures"
META = {"set_tempo", "track_name", "end_of_track"}


def message(text: str):
    """Return a message from mido's text form; meta messages as ``set_tempo tempo=1 time=0``."""
    kind, *fields = text.split()
    if kind not in META:
        return mido.Message.from_str(text)
    values = dict(field.split("=") for field in fields)
    return mido.MetaMessage(kind, **{k: v if k == "name" else int(v) for k, v in values.items()})


def write_midi(tmp_path, *tracks, type=1, ticks_per_beat=480, name="piece.mid"):
    """Save tracks (each a list of message texts) as a MIDI file and return its path."""
    midi = mido.MidiFile(type=type, ticks_per_beat=ticks_per_beat)
    for texts in tracks:
        midi.tracks.append(mido.MidiTrack(message(text) for text in texts))
    path = tmp_path / name
    midi.save(path)
    return path


def on(note, time=0, channel=0, velocity=64):
    return f"note_on channel={channel} note={note} velocity={velocity} time={time}"


def off(note, time=0, channel=0):
    return f"note_off channel={channel} note={note} velocity=0 time={time}"


def timing(touches):
    return [(t.pitch, pytest.approx(t.start, abs=1e-12), pytest.approx(t.end, abs=1e-12))
            for t in touches]


def test_overlapping_same_pitch_pairs_first_in_first_out(tmp_path):
    # the releases pair first in, first out (0-0.5 s and 0.25-0.75 s); the key cannot be held
    # while it is struck again, so the first press ends at the second, as in MusicXML
    path = write_midi(tmp_path, [on(60), on(60, 240), off(60, 240), off(60, 240)])
    piece = load_piece(path)
    assert timing(piece.right) == [(60, 0.0, 0.25), (60, 0.25, 0.75)]
    assert [t.source for t in piece.right] == [NoteRef("track 0", None, "e0"),
                                              NoteRef("track 0", None, "e1")]
    assert piece.left == () and piece.tempo_source == "default"


def test_a_key_doubled_by_two_tracks_of_one_hand_is_one_touch(tmp_path):
    # a melody doubled by a second piano track: that track joins the right hand, whose mean
    # pitch is nearer its own, and the doubled E4 is struck once, held as long
    # as the longer note and as loud as the louder
    piano_right = [on(64, velocity=40), off(64, 480), on(67), off(67, 480)]
    voice = [on(64, 5, velocity=100), off(64, 715)]
    piano_left = [on(48), off(48, 480), on(43), off(43, 480)]
    piece = load_piece(write_midi(tmp_path, piano_right, voice, piano_left))
    assert timing(piece.right) == [(64, 0.0, 0.75), (67, 0.5, 1.0)]
    assert piece.right[0].intensity == 100 / 127
    assert "1 notes struck on a key the same hand strikes at once were merged into one touch" in piece.warnings


def test_tracks_of_other_instruments_and_percussion_are_skipped(tmp_path):
    # a song: a sung melody (Voice Oohs, program 54) and drums beside the piano's two hands
    voice = ["program_change channel=2 program=53 time=0", on(72, channel=2), off(72, 480, channel=2)]
    drums = [on(36, channel=9), off(36, 240, channel=9)]
    right = ["program_change channel=0 program=0 time=0", on(64), off(64, 480)]
    left = [on(48, channel=1), off(48, 480, channel=1), on(43, channel=1), off(43, 480, channel=1)]
    piece = load_piece(write_midi(tmp_path, voice, drums, right, left))
    assert [t.pitch for t in piece.right] == [64] and [t.pitch for t in piece.left] == [48, 43]
    assert "skipping track 0 (1 notes, program 54): not a keyboard" in piece.warnings
    assert "skipping track 1 (1 notes, percussion): not a keyboard" in piece.warnings


def test_a_file_without_keyboard_notes_is_refused(tmp_path):
    path = write_midi(tmp_path, ["program_change channel=0 program=40 time=0", on(67), off(67, 480)])
    with pytest.raises(ScoreError, match="piece.mid: has no keyboard part"):
        load_piece(path)


def test_velocity_zero_is_note_off_and_stray_release_ignored(tmp_path):
    path = write_midi(tmp_path, [off(64), on(62, velocity=127), on(62, 480, velocity=0),
                                 off(62, 0), on(64, 0, velocity=1), off(64, 240)])
    piece = load_piece(path)
    assert timing(piece.right) == [(62, 0.0, 0.5), (64, 0.5, 0.75)]
    assert [t.intensity for t in piece.right] == [1.0, 1 / 127]
    assert piece.warnings == ()


def test_unreleased_note_ends_with_its_track(tmp_path, caplog):
    path = write_midi(tmp_path, [on(60), on(62, 480), off(62, 480), "end_of_track time=960"])
    piece = load_piece(path)
    assert timing(piece.right) == [(60, 0.0, 2.0), (62, 0.5, 1.0)]
    assert piece.warnings == ("1 notes never released; they end with their track",)
    assert "never released" in caplog.text


def test_zero_length_note_lasts_10_ms(tmp_path):
    piece = load_piece(write_midi(tmp_path, [on(60, 480), off(60)]))
    assert timing(piece.right) == [(60, 0.5, 0.51)]
    assert piece.warnings == ("1 notes of no duration were given 0.01 s",)


NOTES_ACROSS_A_TEMPO_CHANGE = [on(60), off(60, 480), on(62), off(62, 960), on(64), off(64, 480)]


@pytest.mark.parametrize("midi_type", [0, 1])
def test_tempo_change_mid_file(tmp_path, midi_type):
    tempos = ["set_tempo tempo=500000 time=0", "set_tempo tempo=250000 time=960"]
    if midi_type == 0:  # the second tempo falls inside the note 62 (ticks 480-1440)
        track = [tempos[0], on(60), off(60, 480), on(62), tempos[1].replace("960", "480"),
                 off(62, 480), on(64), off(64, 480)]
        path = write_midi(tmp_path, track, type=0)
    else:
        path = write_midi(tmp_path, tempos, NOTES_ACROSS_A_TEMPO_CHANGE)
    piece = load_piece(path)
    assert piece.tempo_source == "score"
    assert timing(piece.right) == [(60, 0.0, 0.5), (62, 0.5, 1.25), (64, 1.25, 1.5)]


def test_tempo_override_replaces_every_tempo(tmp_path):
    path = write_midi(tmp_path, ["set_tempo tempo=250000 time=0"], NOTES_ACROSS_A_TEMPO_CHANGE)
    piece = load_piece(path, tempo=60)
    assert piece.tempo_source == "override"
    assert timing(piece.right) == [(60, 0.0, 1.0), (62, 1.0, 3.0), (64, 3.0, 4.0)]


def test_type_2_tracks_keep_their_own_tempo(tmp_path):
    path = write_midi(tmp_path, ["set_tempo tempo=1000000 time=0", on(72), off(72, 480)],
                      [on(48), off(48, 480)], type=2)
    piece = load_piece(path)
    assert timing(piece.right) == [(72, 0.0, 1.0)]
    assert timing(piece.left) == [(48, 0.0, 0.5)]


def test_two_tracks_higher_mean_pitch_is_right(tmp_path):
    conductor = ["track_name name=Sonatina time=0", "set_tempo tempo=500000 time=0"]
    high = [on(65), off(65, 480), on(55), off(55, 480)]  # mean 60, dips below the other's top
    low = [on(57), off(57, 480), on(59), off(59, 480), on(59), off(59, 480)]  # mean 58.3
    piece = load_piece(write_midi(tmp_path, conductor, low, high))
    assert [t.pitch for t in piece.right] == [65, 55]
    assert [t.pitch for t in piece.left] == [57, 59, 59]
    assert {t.source.part for t in piece.right} == {"track 2"}
    assert piece.title == "Sonatina" and piece.warnings == ()


def test_third_track_merges_into_the_nearer_hand(tmp_path):
    right = [on(72), off(72, 480)] * 3
    left = [on(40), off(40, 480)] * 2
    inner = [on(66), off(66, 240)]
    piece = load_piece(write_midi(tmp_path, right, inner, left))
    assert sorted(t.pitch for t in piece.right) == [66, 72, 72, 72]
    assert [t.pitch for t in piece.left] == [40, 40]
    assert piece.warnings == (
        "track 1 (1 notes) merged into the right hand (track 0 is right, track 2 left)",
    )


def test_two_channels_in_one_track_are_the_hands(tmp_path):
    track = [on(50, channel=1), on(70, channel=0), on(50, 240, channel=0), off(70, 240),
             off(50, 0, channel=0), off(50, 0, channel=1)]
    piece = load_piece(write_midi(tmp_path, track))
    assert timing(piece.right) == [(70, 0.0, 0.5), (50, 0.25, 0.5)]
    assert timing(piece.left) == [(50, 0.0, 0.5)]


def chords(*groups, beat=480):
    """Return a track striking each group of pitches together, one beat each."""
    texts = []
    for pitches in groups:
        texts += [on(p) for p in pitches]
        texts += [off(p, beat if i == 0 else 0) for i, p in enumerate(pitches)]
    return texts


def test_dynamic_split_follows_right_hand_across_middle_c(tmp_path):
    piece = load_piece(write_midi(tmp_path, chords(
        (36, 64, 67, 72),  # C2 | E4 G4 C5
        (43, 59, 62, 67),  # G2 | B3 D4 G4: a split at 60 would give the left 43-59
        (40, 57, 60, 64),  # E2 | A3 C4 E4: the split moves down to 57
        (59,),  # B3 alone, above the split: right
        (36, 53, 57, 60),  # C2 | F3 A3 C4: the split moves down to 53
        (36, 48),  # C2 C3, below the split: both left
        (60, 72),  # C4 C5, above it: both right
        (60, 76),  # C4 E5 is too wide for one hand: split between them
    )))
    right = [[t.pitch for t in piece.right if t.group == g] for g in range(7)]
    assert right == [[64, 67, 72], [59, 62, 67], [57, 60, 64], [59], [53, 57, 60], [60, 72],
                     [76]]
    assert [t.pitch for t in piece.left] == [36, 43, 40, 36, 36, 48, 60]
    assert piece.warnings == ()


def test_dynamic_split_warns_when_a_chord_is_out_of_reach(tmp_path):
    piece = load_piece(write_midi(tmp_path, chords((30, 50, 70, 90))))
    assert [t.pitch for t in piece.left] == [30, 50]
    assert piece.warnings == ("1 chords could not be split with each hand within "
                              "14 semitones and 5 notes",)


def test_split_override_applies_to_every_note(tmp_path):
    path = write_midi(tmp_path, chords((43, 59, 62)), [on(55), off(55, 480)])
    piece = read_midi(path, split=59)
    assert [t.pitch for t in piece.right] == [59, 62]
    assert [t.pitch for t in piece.left] == [43, 55]


def test_sustain_pedal_does_not_lengthen_touches(tmp_path):
    track = ["control_change channel=0 control=64 value=127 time=0", on(60), off(60, 240),
             on(64, 240), off(64, 240), "control_change channel=0 control=64 value=0 time=480"]
    piece = load_piece(write_midi(tmp_path, track))
    assert timing(piece.right) == [(60, 0.0, 0.25), (64, 0.5, 0.75)]


def test_liaison_thresholds(tmp_path):
    # 1000 ticks per beat at 1 s per beat: one tick is one millisecond.
    track = ["set_tempo tempo=1000000 time=0",
             on(60), off(60, 991),  # released 9 ms before the next onset: legato
             on(62, 9), off(62, 989),  # 11 ms before: normal
             on(64, 11), off(64, 499),  # sounds 499 of 1000 ms: staccato
             on(65, 501), off(65, 501),  # 501 of 1000 ms: normal
             on(67, 499), on(69, 1000), off(67, 500),  # overlaps the next: legato
             off(69, 100)]  # the last: normal
    piece = load_piece(write_midi(tmp_path, track, ticks_per_beat=1000))
    assert [t.liaison for t in piece.right] == [1.0, 0.5, 0.0, 0.5, 1.0, 0.5]


def test_a_gap_of_exactly_the_legato_gap_is_legato_whatever_the_rounding():
    # PIG times in seconds as text: next onset minus release is 10 ms, just above or just
    # below 0.010 in binary floating point (these two were read as 0.5 and 1.0 before)
    for end, onset in ((2.03, 2.04), (0.39, 0.40)):
        assert liaisons_from_timing([end - 0.1, onset], [end, onset + 0.1])[0] == 1.0


def test_liaison_skips_notes_of_the_same_chord():
    starts = [0.0, 0.005, 1.0]  # the first two are one chord
    ends = [0.2, 1.0, 1.5]
    assert liaisons_from_timing(starts, ends).tolist() == [0.0, 1.0, 0.5]


def test_garbage_bytes(tmp_path):
    path = tmp_path / "noise.mid"
    path.write_bytes(bytes(range(256)))
    with pytest.raises(ScoreError, match=r"not a readable MIDI file \(MThd not found") as caught:
        load_piece(path)
    assert str(caught.value).startswith(str(path)) and "\n" not in str(caught.value)


def test_truncated_file(tmp_path):
    path = write_midi(tmp_path, chords((60, 64), (62, 65)))
    path.write_bytes(path.read_bytes()[:-7])
    with pytest.raises(ScoreError, match=r"not a readable MIDI file \(the file ends too early\)"):
        load_piece(path)


def test_text_file_is_not_midi(tmp_path):
    path = tmp_path / "notes.mid"
    path.write_text("C4 D4 E4\n")
    with pytest.raises(ScoreError, match="not a readable MIDI file"):
        load_piece(path)


def test_file_without_notes(tmp_path):
    path = write_midi(tmp_path, ["set_tempo tempo=500000 time=0"], [])
    with pytest.raises(ScoreError, match="piece.mid: has no notes"):
        load_piece(path)


@pytest.mark.parametrize("fixture", ["two_part_piano.musicxml", "midi_roundtrip.musicxml"])
def test_roundtrip_through_music21_matches_musicxml(tmp_path, fixture):
    """music21 writes a conductor track (tempo, meter, no notes) and one track per part or staff.

    The conductor track holds no notes, so the two note tracks decide the hands,
    the treble one having the higher mean pitch. (Fixtures with repeats are left
    out: music21's MIDI export plays them, the MusicXML reader does not.)
    """
    music21 = pytest.importorskip("music21")
    source = FIXTURES / fixture
    exported = tmp_path / "roundtrip.mid"
    music21.converter.parse(source).write("midi", fp=exported)
    assert len(mido.MidiFile(exported).tracks) == 3  # conductor, right, left
    from_xml, from_midi = load_piece(source), load_piece(exported)
    assert from_midi.tempo_source == "score"
    for hand in ("right", "left"):
        xml_touches, midi_touches = getattr(from_xml, hand), getattr(from_midi, hand)
        assert [t.pitch for t in midi_touches] == [t.pitch for t in xml_touches]
        for a, b in zip(xml_touches, midi_touches, strict=True):
            assert b.start == pytest.approx(a.start, abs=1e-3)
