"""Print a fingering into a MusicXML score by editing its XML, leaving everything else as it was.

Each touch's NoteRef is found again by working the key of docs/touches.md out from the raw
XML the way music21, and so the reader, counts: measure numbers as music21 reads them; the
onset in quarter notes (``<duration>`` of notes that are neither chord members nor graces,
``<backup>`` floored at 0, ``<forward>``); the ``<staff>`` (1 if none) of the note, or for a
chord member of the chord's first note, even when it is written on the other staff; the written pitch; and
for a grace note its place in the run of graces of its staff and voice before the next
pitched note. Every fingered note gets one ``<fingering>`` in ``<notations><technical>``
(above the staff for the right hand, below for the left), replacing any it had; other notes
keep theirs. The prolog (declaration, DOCTYPE, comments) and epilogue are kept verbatim.
"""

from __future__ import annotations

import codecs
import io
import logging
import re
import zipfile
from fractions import Fraction
from pathlib import Path
from xml.etree import ElementTree
from xml.sax.saxutils import escape

from pianofinger.errors import ScoreError, located
from pianofinger.fingering import Fingering
from pianofinger.touches import Hand, NoteRef
from pianofinger.writers import write_atomic

logger = logging.getLogger(__name__)

#: Where the finger is printed, by hand.
PLACEMENT = {Hand.RIGHT: "above", Hand.LEFT: "below"}

_STEPS = {"C": 0, "D": 2, "E": 4, "F": 5, "G": 7, "A": 9, "B": 11}
#: Children that come after <notations> in a <note> (MusicXML schema order).
_AFTER_NOTATIONS = frozenset({"lyric", "play", "listen"})
_PROLOG = re.compile(r"(?:\s+|<\?.*?\?>|<!--.*?-->|<!DOCTYPE(?:[^\[>]|\[.*?\])*>)*", re.DOTALL)
#: " />" outside comments and processing instructions: ElementTree escapes ">" in text and attributes.
_EMPTY_END = re.compile(r"<!--.*?-->|<\?.*?\?>| />", re.DOTALL)
_DECLARED = re.compile(rb"""<\?xml[^>]*?encoding\s*=\s*["']([A-Za-z0-9._-]+)["']""")
_BOMS = ((codecs.BOM_UTF8, "utf-8"), (codecs.BOM_UTF16_LE, "utf-16-le"), (codecs.BOM_UTF16_BE, "utf-16-be"))
_CONTAINER = (
    '<?xml version="1.0" encoding="UTF-8"?>\n<container>\n  <rootfiles>\n'
    '    <rootfile full-path="{name}" media-type="application/vnd.recordare.musicxml+xml"/>\n'
    "  </rootfiles>\n</container>\n"
)

_Located = tuple[ElementTree.Element, ElementTree.Element]  # a <note> and its <measure>


def annotate_musicxml(source: Path, fingering: Fingering, output: Path) -> int:
    """Write ``source`` to ``output`` with a ``<fingering>`` on every fingered note.

    Parameters
    ----------
    source : Path
        The score the fingering was found for (.musicxml, .xml or .mxl); never modified.
    fingering : Fingering
        A fingering of the piece read from ``source``.
    output : Path
        Written atomically: compressed if it ends in .mxl, plain XML otherwise.

    Returns
    -------
    int
        The number of ``<note>`` elements annotated.

    Raises
    ------
    ValueError
        If ``output`` is ``source`` or the fingering is not of a MusicXML piece.
    ScoreError
        If ``source`` cannot be read.
    """
    source, output = Path(source), Path(output)
    if output.resolve() == source.resolve() or (output.exists() and output.samefile(source)):
        raise ValueError(f"Expected an output other than the source, got {output}")
    if fingering.piece.format != "musicxml":
        raise ValueError(f"Expected the fingering of a MusicXML piece, got one of a {fingering.piece.format!r} piece")
    data, archive = _read_source(source)
    bom, codec = _encoding(data)
    try:
        text = data[len(bom):].decode(codec)
        root = parse_root(text)
    except (LookupError, UnicodeDecodeError, ElementTree.ParseError) as err:
        raise ScoreError(located(source, f"not readable MusicXML ({err})")) from None
    found = notes_by_ref(root)
    annotated: set[int] = set()
    missing = []
    taken: dict[NoteRef, int] = {}  # touches seen per key: the n-th touch of a key gets its n-th note
    fingers_of: dict[NoteRef, tuple[int, str]] = {}
    for touch, finger in fingering.fingered():
        if touch.source not in found:
            missing.append(touch.source)
            continue
        candidates = found[touch.source]
        note, measure = candidates[min(taken.get(touch.source, 0), len(candidates) - 1)]
        taken[touch.source] = taken.get(touch.source, 0) + 1
        if finger is not None:
            _set_fingering(note, measure, finger, PLACEMENT[touch.hand])
            annotated.add(id(note))
            fingers_of[touch.source] = (finger, PLACEMENT[touch.hand])
    for ref, (finger, placement) in fingers_of.items():
        if taken[ref] == 1:  # one touch, more notes: voices sounding the key together all show its finger
            for note, measure in found[ref][1:]:
                _set_fingering(note, measure, finger, placement)
                annotated.add(id(note))
    if missing:
        logger.warning("%s: %d touches name no note of the XML, first %s", source, len(missing), missing[0])
    document = bom + _serialise(root, text).encode(codec, "xmlcharrefreplace")
    if output.suffix.lower() == ".mxl":
        document = _archive(document, source, archive, f"{output.stem}.musicxml")
    write_atomic(output, document)
    return len(annotated)


def parse_root(text: str) -> ElementTree.Element:
    """Parse a MusicXML document into its root element, keeping comments and processing instructions."""
    parser = ElementTree.XMLParser(target=_Builder(insert_comments=True, insert_pis=True))
    parser.feed(text)
    return parser.close()


class _Builder(ElementTree.TreeBuilder):
    """A tree builder that keeps the document's namespace prefixes (xlink) rather than ns0, ns1."""

    def start_ns(self, prefix: str, uri: str) -> None:
        if prefix:
            ElementTree.register_namespace(prefix, uri)


def notes_by_ref(root: ElementTree.Element) -> dict[NoteRef, list[_Located]]:
    """Return the pitched ``<note>`` elements of a score under their NoteRef keys, in document order.

    A key usually names one note. Two voices striking the same key at once share a key (one
    touch: every such note is annotated with its finger), and so do notes of measures that music21 numbers
    alike, such as Finale's unnumbered ``X1`` after measure 1 (one touch each, in order).
    """
    found: dict[NoteRef, list[_Located]] = {}
    for part in root.iterfind("part"):
        divisions = Fraction(1)
        last_number = 0
        for measure in part.iterfind("measure"):
            number = _measure_number(measure.get("number"), last_number)
            last_number = number
            position = onset = Fraction(0)
            runs: dict[tuple[str, str | None], int] = {}  # (staff, voice) -> graces in the current run
            chord_staff = "1"
            for element in measure:
                if element.tag == "attributes":
                    divisions = _fraction(element.findtext("divisions")) or divisions
                elif element.tag == "backup":
                    position = max(position - _fraction(element.findtext("duration")) / divisions, Fraction(0))
                elif element.tag == "forward":
                    position += _fraction(element.findtext("duration")) / divisions
                elif element.tag == "note":
                    chord, grace = element.find("chord") is not None, element.find("grace") is not None
                    if not chord:
                        onset = position
                        if not grace:
                            position += _fraction(element.findtext("duration")) / divisions
                    # a chord's notes are on its first note's staff, as music21 reads them, even one
                    # written on the other staff
                    if not chord:
                        chord_staff = (element.findtext("staff") or "1").strip()
                    pitch = element.find("pitch")
                    if pitch is None:
                        continue  # rests and unpitched notes neither sound a key nor end a grace run
                    staff = chord_staff
                    run = (staff, (element.findtext("voice") or "").strip() or None)
                    if grace:
                        runs[run] = runs.get(run, 0) + (not chord)
                        suffix = f"g{runs[run] - 1}"
                    else:
                        runs[run] = 0
                        suffix = ""
                    offset = str(onset.limit_denominator(10000))
                    key = NoteRef(part.get("id", ""), number, f"{int(staff)}:{offset}{suffix}@{_midi(pitch)}")
                    found.setdefault(key, []).append((element, measure))
    return found


def _serialise(root: ElementTree.Element, text: str) -> str:
    """Return the document ``text`` with its root element replaced by ``root``, prolog and epilogue kept."""
    prolog = text[:_PROLOG.match(text).end()]
    closing = text.rfind(f"</{root.tag}")
    epilogue = text[text.index(">", closing) + 1:] if closing >= 0 else ""
    body = ElementTree.tostring(root, encoding="unicode")
    spaced = text.count(" />")
    if spaced < text.count("/>") - spaced:  # the source writes <chord/>, ElementTree <chord />
        body = _EMPTY_END.sub(lambda m: "/>" if m.group() == " />" else m.group(), body)
    return prolog + body + epilogue


def _measure_number(raw: str | None, last: int) -> int:
    """Return the measure number music21 reads from a ``number`` attribute ("12a" -> 12).

    Like music21, take the digits, and give Finale's unnumbered measures (``X1``, ``X2``)
    the number of the measure before them.
    """
    if raw is None:
        return 0
    digits = "".join(c for c in raw if c in "0123456789")
    number = int(digits) if digits else 0
    suffix = "".join(c for c in raw if c not in "0123456789")
    return last if suffix == "X" and number != last + 1 else number


def _fraction(text: str | None) -> Fraction:
    return Fraction(text.strip()) if text and text.strip() else Fraction(0)


def _midi(pitch: ElementTree.Element) -> int:
    step = (pitch.findtext("step") or "").strip()
    alter = float(pitch.findtext("alter") or 0)
    return round(12 * (int(pitch.findtext("octave")) + 1) + _STEPS[step] + alter)


def _set_fingering(note: ElementTree.Element, measure: ElementTree.Element, finger: int, placement: str) -> None:
    """Give ``note`` exactly one ``<fingering>``, ours, in place of any it had."""
    mark = ElementTree.Element("fingering", placement=placement)
    mark.text = str(finger)
    old = [
        (notations, technical, fingering)
        for notations in note.iterfind("notations")
        for technical in notations.iterfind("technical")
        for fingering in technical.iterfind("fingering")
    ]
    if old:
        (_, technical, first), rest = old[0], old[1:]
        mark.tail = first.tail
        technical[list(technical).index(first)] = mark
        for notations, technical, fingering in rest:  # and the <technical>, <notations> this empties
            for parent, child in ((technical, fingering), (notations, technical), (note, notations)):
                if child in list(parent) and (child is fingering or not (len(child) or (child.text or "").strip())):
                    _remove(parent, child)
        return
    unit = _unit(note, measure)
    notations = note.find("notations")
    technical = None if notations is None else notations.find("technical")
    if technical is not None:
        _insert(technical, len(technical), mark, unit, [])
    elif notations is not None:
        _insert(notations, len(notations), mark, unit, ["technical"])
    else:
        later = [i for i, child in enumerate(note) if child.tag in _AFTER_NOTATIONS]
        _insert(note, later[0] if later else len(note), mark, unit, ["notations", "technical"])


def _insert(parent, index: int, mark, unit: str, wrappers: list[str]) -> None:
    """Insert ``mark``, wrapped in new elements named ``wrappers`` (outermost first), indented like its siblings."""
    children = list(parent)
    indent = parent.text if children and parent.text and not parent.text.strip() and "\n" in parent.text else None
    element = mark
    for depth in reversed(range(len(wrappers))):
        wrapper = ElementTree.Element(wrappers[depth])
        if indent is not None:
            wrapper.text = indent + unit * (depth + 1)
            element.tail = indent + unit * depth
        wrapper.append(element)
        element = wrapper
    if indent is not None and index < len(children):
        element.tail = indent
    elif indent is not None:
        element.tail, children[-1].tail = children[-1].tail, indent
    parent.insert(index, element)


def _remove(parent, element) -> None:
    """Remove ``element``; if it was the last child, its tail becomes the indent of the closing tag."""
    children = list(parent)
    if element is children[-1] and len(children) > 1:
        children[-2].tail = element.tail
    elif element is children[-1]:
        parent.text = element.tail
    parent.remove(element)


def _unit(note, measure) -> str:
    """Guess one indentation step: how much deeper a note's children sit than the note."""
    inner, outer = note.text or "", measure.text or ""
    if inner.startswith(outer) and len(inner) > len(outer) and not inner.strip():
        return inner[len(outer):]
    return "  "


def _read_source(path: Path) -> tuple[bytes, str | None]:
    """Return the MusicXML document of a file and, for an .mxl archive, the name of the score in it.

    The score of an archive is the rootfile of META-INF/container.xml, else its first .xml file.
    """
    try:
        if not zipfile.is_zipfile(path):
            return path.read_bytes(), None
        with zipfile.ZipFile(path) as archive:
            names, name = archive.namelist(), None
            if "META-INF/container.xml" in names:
                container = ElementTree.fromstring(archive.read("META-INF/container.xml"))
                name = next((e.get("full-path") for e in container.iter() if str(e.tag).endswith("rootfile")), None)
            if name not in names:
                scores = [n for n in names if n.lower().endswith((".xml", ".musicxml"))]
                name = next((n for n in scores if not n.startswith("META-INF")), None)
            if name is None:
                raise ScoreError(located(path, "the .mxl archive holds no MusicXML file"))
            return archive.read(name), name
    except (zipfile.BadZipFile, OSError, ElementTree.ParseError) as err:
        raise ScoreError(located(path, f"cannot read the score ({err})")) from None


def _encoding(data: bytes) -> tuple[bytes, str]:
    """Return the byte-order mark (or b"") and the codec of a document."""
    for bom, codec in _BOMS:
        if data.startswith(bom):
            return bom, codec
    declared = _DECLARED.match(data)
    return b"", declared.group(1).decode("ascii") if declared else "utf-8"


def _archive(document: bytes, source: Path, archive: str | None, name: str) -> bytes:
    """Pack a score as .mxl: the source archive with its score replaced, or a new archive."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as packed:
        if archive is not None:
            with zipfile.ZipFile(source) as original:
                for info in original.infolist():
                    packed.writestr(info, document if info.filename == archive else original.read(info))
        else:
            packed.writestr("mimetype", "application/vnd.recordare.musicxml", zipfile.ZIP_STORED)
            packed.writestr("META-INF/container.xml", _CONTAINER.format(name=escape(name, {'"': "&quot;"})))
            packed.writestr(name, document)
    return buffer.getvalue()
