"""MusicXML writer: golden runs on every fixture and a real piece, read back by music21 and our reader."""

from __future__ import annotations

import collections
import copy
import functools
import hashlib
import logging
import os
import zipfile
from dataclasses import replace
from pathlib import Path
from xml.etree import ElementTree

import pytest
from music21 import articulations, converter, corpus

from pianofinger import NoteRef, ScoreError, load_piece
from pianofinger.writers.musicxml import PLACEMENT, annotate_musicxml, notes_by_ref

FIXTURES = Path(__file__).resolve().parents[2] / "fixtures"
#: Fixtures the reader rejects, so there is nothing to annotate.
UNREADABLE = {"out_of_range"}
#: Keys that name two <note> elements: two voices striking one key at once (docs/touches.md).
SHARED = {"two_voices": {NoteRef("P1", 1, "1:2@72")}}
MAPLE_LEAF = Path(str(corpus.getWork("joplin/maple_leaf_rag")))
SCORES = [
    path for path in sorted(FIXTURES.glob("*.musicxml"))
    if "<note" in path.read_text(encoding="utf-8") and path.stem not in UNREADABLE
] + [MAPLE_LEAF]


@functools.cache
def piece_of(path: Path):
    return load_piece(path)


def score_bytes(path: Path) -> bytes:
    """The MusicXML document of a plain or compressed file."""
    if not zipfile.is_zipfile(path):
        return path.read_bytes()
    with zipfile.ZipFile(path) as archive:
        container = ElementTree.fromstring(archive.read("META-INF/container.xml"))
        return archive.read(container.find(".//rootfile").get("full-path"))


def score_root(path: Path) -> ElementTree.Element:
    return ElementTree.fromstring(score_bytes(path))


def marks(note) -> list[tuple[str, dict]]:
    return [(m.text, m.attrib) for m in note.iterfind("notations/technical/fingering")]


def stripped(root) -> tuple:
    """The tree without <fingering> (nor the <technical>, <notations> left empty), whitespace ignored."""
    root = copy.deepcopy(root)
    for tag, inner in (("technical", "fingering"), ("notations", "technical"), ("note", "notations")):
        for parent in root.iter(tag):
            for child in parent.findall(inner):
                if inner == "fingering" or (len(child) == 0 and not (child.text or "").strip()):
                    parent.remove(child)

    def shape(e):
        return e.tag, e.attrib, (e.text or "").strip(), (e.tail or "").strip(), [shape(c) for c in e]

    return shape(root)


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def rows(piece):
    return [(t.hand, t.pitch, round(t.start, 6), round(t.end, 6), t.source) for t in piece.right + piece.left]


def music21_notes(path: Path):
    """(offset, pitches, length) of every note and chord music21 reads, and the fingers it sees."""
    score = converter.parse(path, forceSource=True, storePickle=False)
    notes, fingers = [], []
    for element in score.recurse().notes:
        notes.append((element.getOffsetInHierarchy(score), tuple(p.midi for p in element.pitches),
                      element.quarterLength))
        fingers += [str(a.fingerNumber) for a in element.articulations if isinstance(a, articulations.Fingering)]
    return notes, sorted(fingers)


def check_annotated(source: Path, output: Path, fingering, count: int) -> None:
    """Everything the issue asks of an annotated score."""
    ours = {t.source: (f, t.hand) for t, f in fingering.fingered() if f is not None}
    touches_of = collections.Counter(t.source for t, _ in fingering.fingered())
    # our reader: the same touches, each printed with our finger
    again = load_piece(output)
    assert rows(again) == rows(fingering.piece)
    assert [t.finger for t in again.right + again.left] == [ours[t.source][0] for t in again.right + again.left]
    # music21: the same notes, and every <fingering> of the file
    before, after = score_root(source), score_root(output)
    notes, fingers = music21_notes(output)
    assert notes == music21_notes(source)[0]
    assert fingers == sorted(m.text for m in after.iter("fingering"))
    # the XML: exactly our <fingering> on each fingered note; other notes keep theirs; nothing else changed
    found = notes_by_ref(after)
    annotated = set()
    for ref, (finger, hand) in ours.items():
        # a touch that is the only one of its key prints its finger on every note sounding it
        # (voices in unison), else on its own note
        for note, _ in found[ref] if touches_of[ref] == 1 else found[ref][:1]:
            assert marks(note) == [(str(finger), {"placement": PLACEMENT[hand]})], ref
            annotated.add(id(note))
    assert count == len(annotated)
    for old, new in zip(before.iter("note"), after.iter("note"), strict=True):
        if id(new) not in annotated:
            assert marks(new) == marks(old)
    assert stripped(after) == stripped(before)
    source_text, output_text = score_bytes(source), score_bytes(output)
    assert output_text.startswith(source_text[: source_text.index(b"<score-partwise")])


DIVISIONS = "<attributes><divisions>1</divisions></attributes>"
TEMPO = (
    "<direction><direction-type><metronome><beat-unit>quarter</beat-unit><per-minute>120</per-minute>"
    "</metronome></direction-type></direction>"
)


def score(measures: str, head: str = "", attributes: str = "", encoding: str = "UTF-8") -> str:
    """A one-part piano score holding ``measures``, with a prolog and an epilogue."""
    return (
        f'<?xml version="1.0" encoding="{encoding}"?>\n'
        '<!DOCTYPE score-partwise PUBLIC "-//Recordare//DTD MusicXML 4.0 Partwise//EN"'
        ' "http://www.musicxml.org/dtds/partwise.dtd">\n'
        f"<!-- before the root -->\n<score-partwise version=\"4.0\"{attributes}>{head}<part-list>"
        '<score-part id="P1"><part-name>Piano</part-name></score-part></part-list>'
        f'<part id="P1">{measures}</part></score-partwise>\n<!-- after -->\n'
    )


def one_measure(notes: str, **kwargs) -> str:
    """A score of one measure (divisions 1, quarter = 120) holding ``notes``."""
    return score(f'<measure number="1">{DIVISIONS}{TEMPO}{notes}</measure>', **kwargs)


QUARTER = "<note><pitch><step>{}</step><octave>4</octave></pitch><duration>1</duration><type>quarter</type>{}</note>"


@pytest.mark.parametrize("source", SCORES, ids=[p.stem for p in SCORES])
def test_every_touch_names_one_note(source):
    found = notes_by_ref(score_root(source))
    piece = piece_of(source)
    for touch in piece.right + piece.left:
        expected = 2 if touch.source in SHARED.get(source.stem, ()) else 1
        assert len(found.get(touch.source, [])) == expected, touch.source


@pytest.mark.parametrize("name", sorted(UNREADABLE))
def test_unreadable_fixtures_are_unreadable(name):
    with pytest.raises(ScoreError):
        load_piece(FIXTURES / f"{name}.musicxml")


@pytest.mark.parametrize("source", SCORES, ids=[p.stem for p in SCORES])
def test_golden(source, tmp_path, fingering_of):
    before = digest(source)
    fingering = fingering_of(piece_of(source))
    output = tmp_path / f"{source.stem}.musicxml"
    count = annotate_musicxml(source, fingering, output)
    assert digest(source) == before
    check_annotated(source, output, fingering, count)
    assert [p.name for p in tmp_path.iterdir()] == [output.name]  # no temporary file left behind


def test_mxl_to_mxl_keeps_the_archive(tmp_path, fingering_of):
    fingering = fingering_of(piece_of(MAPLE_LEAF))
    output = tmp_path / "maple.mxl"
    count = annotate_musicxml(MAPLE_LEAF, fingering, output)
    check_annotated(MAPLE_LEAF, output, fingering, count)
    with zipfile.ZipFile(MAPLE_LEAF) as original, zipfile.ZipFile(output) as written:
        assert written.namelist() == original.namelist()
        assert written.read("META-INF/container.xml") == original.read("META-INF/container.xml")


def test_plain_to_mxl(tmp_path, fingering_of):
    source = FIXTURES / "demo_minuet.musicxml"
    fingering = fingering_of(piece_of(source))
    output = tmp_path / "minuet.mxl"
    count = annotate_musicxml(source, fingering, output)
    check_annotated(source, output, fingering, count)
    with zipfile.ZipFile(output) as archive:
        assert archive.namelist() == ["mimetype", "META-INF/container.xml", "minuet.musicxml"]
        assert archive.getinfo("mimetype").compress_type == zipfile.ZIP_STORED
        assert archive.read("minuet.musicxml") == score_bytes(output)


def test_placement_by_hand(tmp_path, fingering_of):
    source = FIXTURES / "two_part_piano.musicxml"
    annotate_musicxml(source, fingering_of(piece_of(source)), tmp_path / "out.musicxml")
    placements = {part.get("id"): {m.get("placement") for m in part.iter("fingering")}
                  for part in score_root(tmp_path / "out.musicxml").iterfind("part")}
    assert placements == {"P1": {"above"}, "P2": {"below"}}


def test_output_never_overwrites_the_source(tmp_path, fingering_of):
    source = tmp_path / "score.musicxml"
    source.write_bytes((FIXTURES / "chords.musicxml").read_bytes())
    fingering = fingering_of(load_piece(source))
    (tmp_path / "sub").mkdir()
    os.symlink(source, tmp_path / "link.musicxml")
    for same in (source, tmp_path / "sub" / ".." / "score.musicxml", tmp_path / "link.musicxml"):
        with pytest.raises(ValueError, match="other than the source"):
            annotate_musicxml(source, fingering, same)
    assert source.read_bytes() == (FIXTURES / "chords.musicxml").read_bytes()


def test_unfingered_touches_keep_printed_fingers(tmp_path, fingering_of):
    source = FIXTURES / "printed_fingering.musicxml"
    piece = piece_of(source)
    output = tmp_path / "out.musicxml"
    assert annotate_musicxml(source, fingering_of(piece, lambda t: None), output) == 0
    assert ElementTree.tostring(score_root(output)) == ElementTree.tostring(score_root(source))
    first = piece.right[0]
    assert annotate_musicxml(source, fingering_of(piece, lambda t: 5 if t is first else None), output) == 1
    pairs = zip(score_root(source).iter("note"), score_root(output).iter("note"), strict=True)
    changed = [(marks(old), marks(new)) for old, new in pairs if marks(old) != marks(new)]
    assert changed == [([("1", {})], [("5", {"placement": "above"})])]


def test_replaces_every_printed_finger_of_a_note(tmp_path, fingering_of):
    source = FIXTURES / "printed_fingering.musicxml"  # one note has "3" and a substitution "1"
    output = tmp_path / "out.musicxml"
    annotate_musicxml(source, fingering_of(piece_of(source), lambda t: 2), output)
    pitched = [note for note in score_root(output).iter("note") if note.find("pitch") is not None]
    assert all(marks(note) == [("2", {"placement": "above"})] for note in pitched)


def test_tied_continuations_get_no_finger(tmp_path, fingering_of):
    source = FIXTURES / "tied_notes.musicxml"
    output = tmp_path / "out.musicxml"
    annotate_musicxml(source, fingering_of(piece_of(source)), output)
    for note in score_root(output).iter("note"):
        continued = any(tie.get("type") == "stop" for tie in note.iterfind("tie"))
        assert (marks(note) == []) == continued


def test_a_chord_written_across_the_staves_is_fingered_on_every_note(tmp_path, fingering_of):
    # a left-hand chord whose upper note is written on the treble staff (Aloha Oe, bar 14):
    # music21 reads the chord on the staff of its first note, and so must the writer
    two_staves = "<attributes><divisions>1</divisions><staves>2</staves><clef number=\"1\"><sign>G</sign>" \
                 "<line>2</line></clef><clef number=\"2\"><sign>F</sign><line>4</line></clef></attributes>"
    note = ("<note>{chord}<pitch><step>{step}</step><octave>{octave}</octave></pitch><duration>2</duration>"
            "<voice>{voice}</voice><type>half</type><staff>{staff}</staff></note>")
    measure = (
        note.format(chord="", step="G", octave=4, voice=1, staff=1) + note.format(chord="", step="A", octave=4,
                                                                                 voice=1, staff=1)
        + "<backup><duration>4</duration></backup>"
        + note.format(chord="", step="B", octave=3, voice=2, staff=2)
        + note.format(chord="<chord/>", step="D", octave=4, voice=2, staff=1)
        + note.format(chord="", step="G", octave=2, voice=2, staff=2)
    )
    source = tmp_path / "cross.musicxml"
    source.write_text(score(f'<measure number="1">{two_staves}{TEMPO}{measure}</measure>'), encoding="utf-8")
    piece = piece_of(source)
    assert [t.pitch for t in piece.left] == [59, 62, 43]  # the chord B3-D4 is the left hand's
    output = tmp_path / "out.musicxml"
    fingering = fingering_of(piece)
    count = annotate_musicxml(source, fingering, output)
    check_annotated(source, output, fingering, count)
    assert count == piece.note_count == 5


def test_a_touch_without_its_note_is_logged(tmp_path, fingering_of, caplog):
    source = FIXTURES / "chords.musicxml"
    piece = piece_of(source)
    lost = replace(piece.right[0], source=NoteRef("P1", 99, "1:0@60"))
    fingering = fingering_of(replace(piece, right=(lost, *piece.right[1:])))
    with caplog.at_level(logging.WARNING, logger="pianofinger"):
        count = annotate_musicxml(source, fingering, tmp_path / "out.musicxml")
    assert count == piece.note_count - 1
    assert "1 touches name no note" in caplog.text and "measure=99" in caplog.text


def test_measures_numbered_alike_get_one_note_each(tmp_path, fingering_of):
    """music21 reads "0" as 0 and "2a" as 2, and numbers Finale's "X1" after measure 1 as 1 again."""
    measures = "".join(
        f'<measure number="{number}">{QUARTER.format(step, "")}</measure>'
        for number, step in [("0", "C"), ("1", "D"), ("X1", "D"), ("2a", "E")]
    )
    source = tmp_path / "numbers.musicxml"
    source.write_text(score(measures.replace("<note>", f"{DIVISIONS}{TEMPO}<note>", 1)), encoding="utf-8")
    piece = load_piece(source)
    assert [t.source.measure for t in piece.right] == [0, 1, 1, 2]
    assert len(notes_by_ref(score_root(source))[piece.right[1].source]) == 2
    output = tmp_path / "out.musicxml"
    assert annotate_musicxml(source, fingering_of(piece, lambda t: t.index + 1), output) == 4
    assert [marks(note)[0][0] for note in score_root(output).iter("note")] == ["1", "2", "3", "4"]
    assert [t.finger for t in load_piece(output).right] == [1, 2, 3, 4]
    assert stripped(score_root(output)) == stripped(score_root(source))


def test_only_musicxml_pieces(tmp_path, fingering_of):
    pig = tmp_path / "001-1_fingering.txt"
    pig.write_text("//Version: PianoFingering_v170101\n0\t0.0\t0.5\tC4\t64\t80\t0\t1\n", encoding="utf-8")
    with pytest.raises(ValueError, match="MusicXML piece"):
        annotate_musicxml(FIXTURES / "chords.musicxml", fingering_of(load_piece(pig)), tmp_path / "out.musicxml")


def test_prolog_comments_namespaces_and_style_are_kept(tmp_path, fingering_of):
    text = one_measure(
        QUARTER.format("C", "") + "<!-- a comment /> -->" + '<?editor keep="me"?>'
        + QUARTER.format("E", "<lyric><text>la</text></lyric>")
        + QUARTER.format("G", "<notations><fermata/></notations>"),
        head='<work><opus xlink:href="opus.xml"/><work-title>Étude</work-title></work>',
        attributes=' xmlns:xlink="http://www.w3.org/1999/xlink"',
    )
    source = tmp_path / "in.musicxml"
    source.write_text(text, encoding="utf-8")
    output = tmp_path / "out.musicxml"
    fingering = fingering_of(load_piece(source))
    check_annotated(source, output, fingering, annotate_musicxml(source, fingering, output))
    written = output.read_text(encoding="utf-8")
    assert written.startswith(text[: text.index("<score-partwise")]) and written.endswith("\n<!-- after -->\n")
    assert '<opus xlink:href="opus.xml"/>' in written and "ns0" not in written and "Étude" in written
    assert "<!-- a comment /> -->" in written and '<?editor keep="me"?>' in written
    assert "<fermata/><technical>" in written  # an existing <notations> is reused, <x/> stays <x/>
    lyric_note = score_root(output).findall(".//note")[1]
    assert [child.tag for child in lyric_note][-2:] == ["notations", "lyric"]  # schema order


def test_keeps_the_declared_encoding(tmp_path, fingering_of):
    source = tmp_path / "latin1.musicxml"
    source.write_bytes(one_measure(QUARTER.format("D", ""), head="<work><work-title>Café</work-title></work>",
                                   encoding="ISO-8859-1").encode("latin-1"))
    output = tmp_path / "out.musicxml"
    assert annotate_musicxml(source, fingering_of(load_piece(source)), output) == 1
    assert "<work-title>Café</work-title>" in output.read_bytes().decode("latin-1")
    assert load_piece(output).title == "Café"


INDENTED = """\
<?xml version="1.0" encoding="UTF-8"?>
<score-partwise version="4.0">
  <part-list>
    <score-part id="P1"><part-name>Piano</part-name></score-part>
  </part-list>
  <part id="P1">
    <measure number="1">
      <attributes><divisions>1</divisions></attributes>
      <note>
        <pitch><step>C</step><octave>4</octave></pitch>
        <duration>1</duration>
        <type>quarter</type>
      </note>
      <note>
        <pitch><step>D</step><octave>4</octave></pitch>
        <duration>1</duration>
        <type>quarter</type>
        <notations>
          <fermata/>
        </notations>
      </note>
    </measure>
  </part>
</score-partwise>
"""


def test_indents_new_elements_like_their_neighbours(tmp_path, fingering_of):
    source = tmp_path / "in.musicxml"
    source.write_text(INDENTED, encoding="utf-8")
    output = tmp_path / "out.musicxml"
    annotate_musicxml(source, fingering_of(load_piece(source), lambda t: t.index + 1), output)
    first = "        <type>quarter</type>\n      </note>"
    second = "          <fermata/>\n        </notations>"
    assert output.read_text(encoding="utf-8") == INDENTED.replace(first, (
        "        <type>quarter</type>\n"
        "        <notations>\n"
        "          <technical>\n"
        '            <fingering placement="above">1</fingering>\n'
        "          </technical>\n"
        "        </notations>\n"
        "      </note>"
    ), 1).replace(second, (
        "          <fermata/>\n"
        "          <technical>\n"
        '            <fingering placement="above">2</fingering>\n'
        "          </technical>\n"
        "        </notations>"
    ))
