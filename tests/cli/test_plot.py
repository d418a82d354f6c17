"""``pianofinger plot`` and ``pianofinger animate``: outputs, where the fingering comes from, and every way to fail."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import shutil
from pathlib import Path

from pianofinger.cli import main

FIXTURES = Path(__file__).resolve().parents[2] / "fixtures"

#: Two measures of quarter notes at 240 a minute (2 s), every note fingered: C D E F | G F E D.
FINGERED = [("C", 4, 1), ("D", 4, 2), ("E", 4, 3), ("F", 4, 4), ("G", 4, 5), ("F", 4, 4), ("E", 4, 3), ("D", 4, 2)]


def fingered_score(folder: Path, fingered: bool = True) -> Path:
    """A small right-hand score, as ``pianofinger annotate`` would leave it (a finger on every note)."""
    measures = []
    for m in range(2):
        notes = []
        for step, octave, finger in FINGERED[4 * m:4 * m + 4]:
            mark = f"<notations><technical><fingering>{finger}</fingering></technical></notations>" if fingered else ""
            notes.append(f"<note><pitch><step>{step}</step><octave>{octave}</octave></pitch><duration>1</duration>"
                         f"<voice>1</voice><type>quarter</type>{mark}</note>")
        head = ("<attributes><divisions>1</divisions><time><beats>4</beats><beat-type>4</beat-type></time>"
                "<clef><sign>G</sign><line>2</line></clef></attributes><direction><direction-type><metronome>"
                "<beat-unit>quarter</beat-unit><per-minute>240</per-minute></metronome></direction-type>"
                '<sound tempo="240"/></direction>') if m == 0 else ""
        measures.append(f'<measure number="{m + 1}">{head}{"".join(notes)}</measure>')
    text = ('<?xml version="1.0" encoding="UTF-8"?><score-partwise version="4.0"><work><work-title>Five fingers'
            '</work-title></work><part-list><score-part id="P1"><part-name>Piano</part-name></score-part>'
            f'</part-list><part id="P1">{"".join(measures)}</part></score-partwise>')
    path = folder / ("five.fingered.musicxml" if fingered else "five.musicxml")
    path.write_text(text, encoding="utf-8")
    return path


def no_search(*args, **kwargs):
    raise AssertionError("find_fingering was called")


# -- plot --------------------------------------------------------------------------------------


def test_plot_draws_a_fingered_score_with_its_own_fingering_beside_it(runner, tmp_path, monkeypatch):
    monkeypatch.setattr("pianofinger.search.find_fingering", no_search)
    score = fingered_score(tmp_path)
    result = runner.invoke(main, ["plot", str(score)])
    assert result.exit_code == 0, result.output
    output = tmp_path / "five.fingered.heights.png"
    assert output.read_bytes()[:4] == b"\x89PNG"
    assert result.stdout.startswith(f"{score} -> {output}: right hand (printed fingering), ")
    assert result.stderr == ""


def test_plot_to_svg_and_pdf(runner, tmp_path):
    score = fingered_score(tmp_path)
    for name, magic in (("h.svg", b"<?xml"), ("h.pdf", b"%PDF")):
        result = runner.invoke(main, ["plot", str(score), "-o", str(tmp_path / name), "-q"])
        assert result.exit_code == 0, result.output
        assert (tmp_path / name).read_bytes()[:5].startswith(magic)


def test_plot_searches_when_the_score_has_no_fingering(runner, tmp_path):
    score = tmp_path / "two_part_piano.musicxml"
    shutil.copy(FIXTURES / "two_part_piano.musicxml", score)
    result = runner.invoke(main, ["plot", str(score), "-o", str(tmp_path / "h.png")])
    assert result.exit_code == 0, result.output
    assert "right hand (searched fingering), left hand (searched fingering)" in result.stdout


def test_plot_a_given_fingering_of_some_measures(runner, tmp_path, monkeypatch):
    monkeypatch.setattr("pianofinger.search.find_fingering", no_search)
    score = fingered_score(tmp_path, fingered=False)
    out = tmp_path / "h.png"
    result = runner.invoke(main, ["plot", str(score), "--hand", "right", "--measures", "2", "--fingering", "5 4 3 2",
                                  "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "right hand (given fingering)" in result.stdout
    begin = float(result.stdout.rsplit(", ", 1)[1].split(" s to ")[0])
    assert 0.8 < begin < 1.0  # measure 2 starts at 1 s; the hand leaves for it a little earlier


def test_plot_usage_errors(runner, tmp_path):
    score = fingered_score(tmp_path)
    cases = [
        (["-o", str(tmp_path / "h.jpg")], "expected a file ending in .png, .svg, .pdf"),
        (["--measures", "4-1"], "expected the first measure before the last"),
        (["--measures", "one"], "expected a measure or a range"),
        (["--fingering", "1 2 3 4 5 4 3 2"], "--fingering is for one hand"),
        (["--hand", "right", "--fingering", "1 2 3"], "Expected 8 finger groups"),
        (["--hand", "right", "--fingering", "1 2 x"], "expected fingers 1-5"),
    ]
    for args, message in cases:
        result = runner.invoke(main, ["plot", str(score), *args])
        assert result.exit_code == 2, (args, result.output)
        assert message in result.stderr, (args, result.stderr)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["five.fingered.musicxml"]


def test_plot_errors(runner, tmp_path):
    score = fingered_score(tmp_path)
    cases = [
        (["--measures", "3-4"], "no notes in measures 3-4 (the score has measures 1-2)"),
        (["--hand", "left"], "the left hand has no notes"),
    ]
    for args, message in cases:
        result = runner.invoke(main, ["plot", str(score), *args])
        assert result.exit_code == 1, (args, result.output)
        assert result.stderr.startswith("Error: ") and message in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
    chords = tmp_path / "chords.musicxml"
    shutil.copy(FIXTURES / "chords.musicxml", chords)
    result = runner.invoke(main, ["plot", str(chords), "--hand", "right", "--fingering", "135 22 1"])
    assert result.exit_code == 1, result.output
    assert result.stderr == ("Error: " + str(chords) + ": the right hand cannot play this fingering: one finger on "
                             "two simultaneous keys at measure 1, D4 at 1.000 s\n")
    missing = runner.invoke(main, ["plot", str(tmp_path / "nothing.musicxml")])
    assert missing.exit_code == 1 and "no such file" in missing.stderr


# -- animate -----------------------------------------------------------------------------------


def test_animate_writes_a_gif_beside_the_score_by_default(runner, tmp_path, monkeypatch):
    monkeypatch.setattr("pianofinger.search.find_fingering", no_search)
    score = fingered_score(tmp_path)
    result = runner.invoke(main, ["animate", str(score), "--fps", "4", "--measures", "1"])
    assert result.exit_code == 0, result.output
    output = tmp_path / "five.fingered.animation.gif"
    from PIL import Image

    with Image.open(output) as gif:
        frames = gif.n_frames
    assert f"-> {output}: right hand (printed fingering), {frames} frames at 4 fps" in result.stdout
    assert 4 <= frames <= 7  # one measure is 1 s, plus the margins
    assert result.stderr == ""  # no progress bar when stderr is not a terminal


def test_animate_html_player(runner, tmp_path):
    score = fingered_score(tmp_path)
    out = tmp_path / "hands.html"
    result = runner.invoke(main, ["animate", str(score), "--fps", "3", "--measures", "2", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert out.stat().st_size > 1000 and "<script" in out.read_text(encoding="utf-8")


def test_animate_snapshot(runner, tmp_path):
    score = fingered_score(tmp_path)
    result = runner.invoke(main, ["animate", str(score), "--snapshot", "0.6"])
    assert result.exit_code == 0, result.output
    output = tmp_path / "five.fingered.snapshot.png"
    assert output.read_bytes()[:4] == b"\x89PNG"
    assert result.stdout.strip().endswith("at 0.6 s")
    late = runner.invoke(main, ["animate", str(score), "--snapshot", "9"])
    assert late.exit_code == 2 and "outside the passage drawn" in late.stderr
    wrong = runner.invoke(main, ["animate", str(score), "--snapshot", "1", "-o", str(tmp_path / "x.gif")])
    assert wrong.exit_code == 2 and "expected a file ending in .png" in wrong.stderr


def test_animate_usage_errors(runner, tmp_path):
    score = fingered_score(tmp_path)
    for args, message in [(["-o", str(tmp_path / "h.avi")], "expected a file ending in .mp4, .gif, .html"),
                          (["--fps", "0"], "--fps"), (["--measures", "2-1"], "first measure before the last")]:
        result = runner.invoke(main, ["animate", str(score), *args])
        assert result.exit_code == 2, (args, result.output)
        assert message in result.stderr


def test_animate_mp4_without_ffmpeg_is_one_error_before_any_work(runner, tmp_path, monkeypatch):
    monkeypatch.setattr("pianofinger.animation.find_ffmpeg", lambda: None)
    monkeypatch.setattr("pianofinger.drawing.prepare", no_search)
    score = fingered_score(tmp_path)
    result = runner.invoke(main, ["animate", str(score), "-o", str(tmp_path / "h.mp4")])
    assert result.exit_code == 1
    assert result.stderr.startswith("Error: writing MP4 needs ffmpeg") and len(result.stderr.splitlines()) == 1
