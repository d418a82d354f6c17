"""Golden tests of the MusicXML reader: one fixture per feature, exact touches.

Every fixture but no_tempo has quarter = 120 (0.5 s a quarter) unless it says otherwise.
"""

from __future__ import annotations

import logging
import zipfile

import pytest
from music21 import chord, converter, corpus, harmony

from pianofinger import Hand, ScoreError, load_piece
from pianofinger.score.musicxml import GRACE_MIN_S, read_musicxml
from pianofinger.timeline import ONSET_TOLERANCE_S


def rows(touches):
    """(pitch, start, end, intensity, liaison, finger, measure, note key) of each touch."""
    return [
        (t.pitch, round(t.start, 6), round(t.end, 6), round(t.intensity, 6), t.liaison, t.finger,
         t.source.measure, t.source.note)
        for t in touches
    ]  # fmt: skip


def single_staff(notes: str, clef: str = "G2") -> str:
    """A one-part piano score of one 4/4 measure (divisions 1, quarter = 120) holding ``notes``."""
    return (
        '<?xml version="1.0" encoding="UTF-8"?><score-partwise version="4.0"><part-list>'
        '<score-part id="P1"><part-name>Piano</part-name></score-part></part-list><part id="P1">'
        '<measure number="1"><attributes><divisions>1</divisions><time><beats>4</beats><beat-type>4</beat-type>'
        f"</time><clef><sign>{clef[0]}</sign><line>{clef[1]}</line></clef></attributes>"
        "<direction><direction-type><metronome><beat-unit>quarter</beat-unit><per-minute>120</per-minute>"
        f"</metronome></direction-type></direction>{notes}</measure></part></score-partwise>"
    )


def n(step: str, octave: int, duration: int | None = 1, extra: str = "", voice: int = 1) -> str:
    """A <note>; ``duration=None`` for a grace note (``extra="<grace/>"``)."""
    length = "" if duration is None else f"<duration>{duration}</duration>"
    pitch = f"<pitch><step>{step}</step><octave>{octave}</octave></pitch>"
    return f"<note>{extra}{pitch}{length}<voice>{voice}</voice></note>"


def test_tied_notes(fixtures):
    piece = read_musicxml(fixtures / "tied_notes.musicxml")
    assert rows(piece.right) == [
        (60, 0.0, 0.5, 0.6, 0.5, None, 1, "1:0@60"),
        (64, 0.5, 1.5, 0.6, 0.5, None, 1, "1:1@64"),  # one quarter tied to another
        (67, 1.5, 3.5, 0.6, 0.0, None, 1, "1:3@67"),  # start, continue, staccato stop: liaison of the last
        (72, 3.5, 4.0, 0.6, 0.5, None, 2, "1:3@72"),
    ]
    assert piece.left == ()
    assert {t.source.part for t in piece.right} == {"P1"}
    assert piece.title == "Tied notes" and piece.format == "musicxml" and piece.tempo_source == "score"


def test_chords(fixtures):
    piece = read_musicxml(fixtures / "chords.musicxml")
    assert rows(piece.right) == [
        (60, 0.0, 1.0, 0.7, 0.5, None, 1, "1:0@60"),  # the accent lifts mf 0.6 by 0.1, for every member
        (64, 0.0, 1.0, 0.7, 0.5, None, 1, "1:0@64"),
        (67, 0.0, 1.0, 0.7, 0.5, None, 1, "1:0@67"),
        (62, 1.0, 1.5, 0.6, 0.0, None, 1, "1:2@62"),  # staccato dyad
        (65, 1.0, 1.5, 0.6, 0.0, None, 1, "1:2@65"),
        (59, 1.5, 2.0, 0.6, 0.5, None, 1, "1:3@59"),
    ]
    assert [t.group for t in piece.right] == [0, 0, 0, 1, 1, 2]


def test_grace_notes(fixtures):
    piece = read_musicxml(fixtures / "grace_notes.musicxml")
    assert rows(piece.right) == [
        (60, 0.0, 0.5, 0.6, 0.5, None, 1, "1:0@60"),
        (74, 0.44, 0.5, 0.6, 0.5, None, 1, "1:1g0@74"),  # 60 ms (a quarter of 0.5 s is longer)
        (76, 0.5, 1.0, 0.6, 0.5, None, 1, "1:1@76"),
        (77, 0.88, 0.94, 0.6, 0.5, None, 1, "1:2g0@77"),  # a run of two before an eighth (0.25 s)
        (79, 0.94, 1.0, 0.6, 0.5, None, 1, "1:2g1@79"),
        (81, 1.0, 1.25, 0.6, 0.5, None, 1, "1:2@81"),
        (69, 1.21875, 1.25, 0.6, 0.5, None, 1, "1:5/2g0@69"),  # a quarter of a 0.125 s sixteenth
        (71, 1.25, 1.375, 0.6, 0.5, None, 1, "1:5/2@71"),
    ]
    assert [t.group for t in piece.right] == list(range(8))  # no grace joins its main note's chord
    assert GRACE_MIN_S > ONSET_TOLERANCE_S


def test_grace_before_the_first_beat_delays_the_piece(tmp_path):
    path = tmp_path / "upbeat_grace.musicxml"
    path.write_text(single_staff(n("B", 4, None, "<grace/>") + n("C", 5, 4)))
    assert rows(read_musicxml(path).right) == [
        (71, 0.0, 0.06, 0.6, 0.5, None, 1, "1:0g0@71"),
        (72, 0.06, 2.06, 0.6, 0.5, None, 1, "1:0@72"),
    ]


def test_two_voices(fixtures):
    piece = read_musicxml(fixtures / "two_voices.musicxml")
    assert rows(piece.right) == [
        (67, 0.0, 1.0, 0.6, 0.5, None, 1, "1:0@67"),
        (76, 0.0, 0.5, 0.6, 0.5, None, 1, "1:0@76"),
        (74, 0.5, 1.0, 0.6, 0.5, None, 1, "1:1@74"),
        (72, 1.0, 2.0, 0.6, 0.5, None, 1, "1:2@72"),  # C5 in both voices: one touch, the half note
        (69, 1.5, 2.0, 0.6, 0.5, None, 1, "1:3@69"),
    ]


def test_a_key_struck_again_while_held_is_released_first(tmp_path):
    path = tmp_path / "restrike.musicxml"
    voices = n("C", 5, 4) + "<backup><duration>4</duration></backup><forward><duration>2</duration></forward>"
    path.write_text(single_staff(voices + n("C", 5, 2, voice=2)))
    assert [(t.pitch, t.start, t.end) for t in read_musicxml(path).right] == [(72, 0.0, 1.0), (72, 1.0, 2.0)]


def test_slur_and_staccato(fixtures):
    piece = read_musicxml(fixtures / "slur_staccato.musicxml")
    assert [(t.pitch, t.start, t.end, t.liaison, t.source.note) for t in piece.right] == [
        (60, 0.0, 0.25, 1.0, "1:0@60"),
        (62, 0.25, 0.5, 1.0, "1:1/2@62"),
        (64, 0.5, 0.75, 1.0, "1:1@64"),
        (65, 0.75, 1.0, 0.5, "1:3/2@65"),  # the slur's last note
        (67, 1.0, 1.5, 0.0, "1:2@67"),  # staccato
        (69, 1.5, 1.75, 0.0, "1:3@69"),  # staccatissimo
        (71, 1.75, 2.0, 0.5, "1:7/2@71"),
        (72, 2.0, 2.5, 1.0, "1:0@72"),
        (74, 2.5, 3.0, 0.0, "1:1@74"),  # staccato under a slur: still detached
        (76, 3.0, 3.5, 0.5, "1:2@76"),
        (77, 3.5, 4.0, 0.0, "1:3@77"),  # spiccato
    ]
    assert {t.intensity for t in piece.right} == {0.6}  # spiccato is no accent here


def test_dynamics(fixtures):
    piece = read_musicxml(fixtures / "dynamics.musicxml")
    assert [(t.pitch, t.start, round(t.intensity, 6), t.source.note) for t in piece.right] == [
        (72, 0.0, 0.4, "1:0@72"),  # p
        (74, 0.5, 0.5, "1:1@74"),  # p + accent
        (76, 1.0, 0.55, "1:2@76"),  # p + strong accent
        (77, 1.5, 0.4, "1:3@77"),
        (79, 2.0, 0.7, "1:0@79"),  # f
        (81, 2.5, 0.9, "1:1@81"),  # f + sfz
        (83, 3.0, 0.7, "1:2@83"),  # sfz was for one note
        (84, 3.5, 0.95, "1:3@84"),  # ff + strong accent
        (86, 4.0, 1.0, "1:0@86"),  # fff + sfz + accent, capped
    ]
    # staff 2 has no dynamics of its own: it follows staff 1
    assert [(t.pitch, t.start, t.end, round(t.intensity, 6), t.source.note) for t in piece.left] == [
        (48, 0.0, 2.0, 0.4, "2:0@48"),
        (48, 2.0, 4.0, 0.7, "2:0@48"),
        (48, 4.0, 6.0, 1.0, "2:0@48"),
    ]
    assert [t.source.measure for t in piece.left] == [1, 2, 3]


def test_dynamics_apply_per_staff(fixtures):
    piece = read_musicxml(fixtures / "dynamics_per_staff.musicxml")
    assert [t.intensity for t in piece.right] == [0.4, 0.5]  # p, then mp in staff 1 only
    assert [t.intensity for t in piece.left] == [0.7, 0.7]  # f


def test_tempo_change(fixtures):
    piece = read_musicxml(fixtures / "tempo_change.musicxml")
    assert [(t.pitch, round(t.start, 6), round(t.end, 6), t.source.measure) for t in piece.right] == [
        (60, 0.0, 0.5, 1), (62, 0.5, 1.0, 1), (64, 1.0, 1.5, 1), (65, 1.5, 2.0, 1),
        (67, 2.0, 3.5, 2), (69, 3.5, 5.0, 2),  # half = 40: a half lasts 1.5 s
        (71, 5.0, 6.0, 3), (72, 6.0, 7.0, 3),  # dotted quarter = 60: one second each
        (74, 7.0, 7.6, 4), (76, 7.6, 8.2, 4),  # <sound tempo="150"/>: 0.4 s a quarter
    ]  # fmt: skip
    assert piece.tempo_source == "score"


def test_tempo_override(fixtures):
    piece = load_piece(fixtures / "tempo_change.musicxml", tempo=60)
    assert [(t.start, t.end) for t in piece.right] == [
        (0.0, 1.0), (1.0, 2.0), (2.0, 3.0), (3.0, 4.0), (4.0, 6.0), (6.0, 8.0),
        (8.0, 9.5), (9.5, 11.0), (11.0, 12.5), (12.5, 14.0),
    ]  # fmt: skip
    assert piece.tempo_source == "override"


def test_no_tempo_uses_the_default_and_warns(fixtures, caplog):
    with caplog.at_level(logging.WARNING, logger="pianofinger"):
        piece = read_musicxml(fixtures / "no_tempo.musicxml")
    assert rows(piece.right) == [
        (60, 0.0, 0.6, 0.6, 0.5, None, 1, "1:0@60"),
        (62, 0.6, 1.8, 0.6, 0.5, None, 1, "1:1@62"),
    ]
    assert piece.tempo_source == "default"
    assert "no_tempo.musicxml" in caplog.text and "100" in caplog.text
    assert len(piece.warnings) == 1 and "no_tempo.musicxml" in piece.warnings[0]


def test_two_part_piano(fixtures):
    piece = read_musicxml(fixtures / "two_part_piano.musicxml")
    assert [(t.pitch, t.start, t.end, t.hand, t.source.part, t.source.note) for t in piece.right] == [
        (64, 0.0, 0.5, Hand.RIGHT, "P1", "1:0@64"),
        (67, 0.5, 1.0, Hand.RIGHT, "P1", "1:1@67"),
    ]
    assert [(t.pitch, t.start, t.end, t.hand, t.source.part, t.source.note) for t in piece.left] == [
        (48, 0.0, 1.0, Hand.LEFT, "P2", "1:0@48"),
    ]
    assert piece.warnings == ()


def test_printed_fingering(fixtures):
    piece = read_musicxml(fixtures / "printed_fingering.musicxml")
    assert [(t.pitch, t.finger, t.source.measure, t.source.note) for t in piece.right] == [
        (60, 1, 1, "1:0@60"),
        (62, 3, 1, "1:1@62"),  # substitution 3 -> 1: the first
        (64, 1, 1, "1:2@64"),  # text "1-2": the first digit
        (65, None, 1, "1:3@65"),  # 7 is no finger
        (67, None, 1, "1:4@67"),
        (60, 1, 2, "1:0@60"), (64, 3, 2, "1:0@64"), (67, 5, 2, "1:0@67"),  # written bottom-up
        (60, 1, 2, "1:2@60"), (64, 3, 2, "1:2@64"), (67, 5, 2, "1:2@67"),  # written top-down
    ]  # fmt: skip


def test_a_chord_with_a_tied_note_keeps_the_fingers_of_its_struck_notes(tmp_path):
    # E4 is struck with 1 and held by a tie into a chord whose new C#5 is printed with 5: the
    # tied note carries no finger, as fingerings are printed (and as annotate writes them)
    def note(step, alter="", chord="", tie="", finger=""):
        pitch = f"<step>{step}</step>{alter}<octave>{5 if step == 'C' else 4}</octave>"
        ties = f'<tie type="{tie}"/>' if tie else ""
        notations = (f'<tied type="{tie}"/>' if tie else "") + (
            f"<technical><fingering>{finger}</fingering></technical>" if finger else "")
        return (f"<note>{chord}<pitch>{pitch}</pitch><duration>1</duration>{ties}<type>quarter</type>"
                f"<notations>{notations}</notations></note>")
    measure = note("E", tie="start", finger="1") + note("E", tie="stop") + note("C", "<alter>1</alter>", "<chord/>",
                                                                               finger="5")
    path = tmp_path / "tied_chord.musicxml"
    path.write_text(
        '<?xml version="1.0" encoding="UTF-8"?><score-partwise version="4.0"><part-list><score-part id="P1">'
        '<part-name>Piano</part-name></score-part></part-list><part id="P1"><measure number="1"><attributes>'
        f"<divisions>1</divisions></attributes>{measure}</measure></part></score-partwise>", encoding="utf-8")
    piece = read_musicxml(path)
    assert [(t.pitch, t.finger, t.source.note) for t in piece.right] == [(64, 1, "1:0@64"), (73, 5, "1:1@73")]


def test_out_of_range_names_the_measure(fixtures):
    with pytest.raises(ScoreError, match=r"out_of_range\.musicxml, measure 2: expected a pitch in A0-C8 .*MIDI 19"):
        read_musicxml(fixtures / "out_of_range.musicxml")


def test_other_instruments_are_skipped(fixtures, caplog):
    with caplog.at_level(logging.WARNING, logger="pianofinger"):
        piece = read_musicxml(fixtures / "other_instruments.musicxml")
    assert [(t.pitch, t.start, t.source.part, t.source.note) for t in piece.right] == [
        (72, 0.0, "P2", "1:0@72"),
        (76, 0.5, "P2", "1:1@76"),
    ]
    assert [(t.pitch, t.end, t.source.part, t.source.note) for t in piece.left] == [(53, 1.0, "P2", "2:0@53")]
    assert "'Voice' (P1)" in caplog.text and "other_instruments.musicxml" in caplog.text
    assert piece.tempo_source == "score"  # the mark stands in the voice part and still counts


def test_single_staff_in_bass_clef_is_the_left_hand(tmp_path):
    path = tmp_path / "bass.musicxml"
    path.write_text(single_staff(n("C", 3, 4), clef="F4"))
    piece = read_musicxml(path)
    assert piece.right == () and [(t.pitch, t.hand) for t in piece.left] == [(48, Hand.LEFT)]


def test_demo_minuet(fixtures):
    piece = load_piece(fixtures / "demo_minuet.musicxml")
    assert (len(piece.right), len(piece.left)) == (64, 33)  # written notes: the repeat is not expanded
    assert piece.title == "Minuet in G major, BWV Anh. 114" and piece.tempo_source == "score"
    assert rows(piece.right[:5]) == [
        (74, 0.0, 0.5, 0.6, 0.5, None, 1, "1:0@74"),
        (67, 0.5, 0.75, 0.6, 1.0, None, 1, "1:1@67"),
        (69, 0.75, 1.0, 0.6, 1.0, None, 1, "1:3/2@69"),
        (71, 1.0, 1.25, 0.6, 1.0, None, 1, "1:2@71"),
        (72, 1.25, 1.5, 0.6, 0.5, None, 1, "1:5/2@72"),
    ]
    assert [t.pitch for t in piece.left if t.group == 0] == [55, 59, 62]  # G3 B3 D4
    assert piece.right[-1].end == piece.left[-1].end == 24.0  # 16 bars of 3/4 at quarter = 120
    assert piece.right[32].intensity == 0.4  # p in bar 9


def test_compressed_mxl_reads_like_the_plain_file(fixtures, tmp_path):
    path = tmp_path / "chords.mxl"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr(
            "META-INF/container.xml",
            '<container><rootfiles><rootfile full-path="score/chords.xml"/></rootfiles></container>',
        )
        archive.writestr("score/chords.xml", (fixtures / "chords.musicxml").read_text())
    assert rows(read_musicxml(path).right) == rows(read_musicxml(fixtures / "chords.musicxml").right)


def _archive_without_score(path):
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("readme.txt", "no score here")


def _damaged_archive(path):
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("score.musicxml", single_staff(n("C", 4, 4)))
    data = bytearray(path.read_bytes())
    data[60:80] = bytes(20)  # inside the compressed score
    path.write_bytes(bytes(data))


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("truncated.musicxml", '<?xml version="1.0"?><score-partwise version="4.0"><part-list>', "not well-formed XML"),
        ("text.musicxml", "C D E F G, not a score", r"not well-formed XML \(syntax error"),
        ("corrupt.mxl", "PK\x03\x04 broken", r"compressed MusicXML \(\.mxl\) file, a zip archive; it is not one"),
        ("empty_archive.mxl", _archive_without_score, "the .mxl archive holds no MusicXML file"),
        ("damaged.mxl", _damaged_archive, r"corrupt \.mxl archive"),
        ("page.xml", '<?xml version="1.0"?><html><body>hello</body></html>', "expected a MusicXML <score-partwise>"),
        ("rests.musicxml", single_staff("<note><rest/><duration>4</duration></note>"),
         "the score has no notes to play"),
        ("bad_step.musicxml", single_staff(n("H", 4, 4)),
         "cannot read the MusicXML: Cannot make a step out of 'H'"),
        ("violin.musicxml", single_staff(n("A", 4, 4)).replace(
            ">Piano<", ">Violin<"), "expected a piano"),
    ],
)  # fmt: skip
def test_bad_input_is_a_one_line_score_error(tmp_path, capsys, name, content, message):
    path = tmp_path / name
    if callable(content):
        content(path)
    else:
        path.write_text(content)
    with pytest.raises(ScoreError, match=message) as caught:
        load_piece(path)
    assert str(caught.value).startswith(f"{path}: ") and "\n" not in str(caught.value)
    assert capsys.readouterr().out == ""


def sounding_notes(path) -> int:
    """Count what music21 sees as struck keys, independently of the reader.

    Every note and chord member of every part-staff (one hand each here), except tied
    continuations, and counting once a key struck by two voices at the same offset (this
    merging lowers schumann_clara/polonaise_op1n1 from 852 to 844 and changes nothing in
    the other three). Grace notes are never merged: they sound before the beat.
    """
    count = 0
    for part in converter.parse(path, forceSource=True).parts:
        struck = set()
        for element in part.flatten().notes:
            if isinstance(element, harmony.Harmony):
                continue
            grace = element.duration.isGrace
            for member in element.notes if isinstance(element, chord.Chord) else [element]:
                if not grace and member.tie is not None and member.tie.type in ("stop", "continue"):
                    continue
                key = (member.pitch.midi, float(element.offset))
                if grace or key not in struck:
                    count += 1
                if not grace:
                    struck.add(key)
    return count


@pytest.mark.parametrize(
    ("work", "touches"),
    [
        ("joplin/maple_leaf_rag", 1489),
        ("mozart/k545/movement1_exposition", 191),
        ("schumann_clara/polonaise_op1n1", 844),
        ("cpebach/h186", 809),
    ],
)
def test_corpus_scores_have_one_touch_per_struck_note(work, touches, capsys):
    path = corpus.getWork(work)
    piece = load_piece(path)
    assert piece.note_count == sounding_notes(path) == touches
    assert piece.right and piece.left and piece.warnings == ()
    assert capsys.readouterr().out == ""
