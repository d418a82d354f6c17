"""``pianofinger touches``: the table, the JSON document, the options, and every way to fail."""

from __future__ import annotations

import json
import logging
import random
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from pianofinger.cli import main

#: Keys every touch of ``touches --json`` carries (docs/cli.md documents each one).
TOUCH_KEYS = {"index", "group", "pitch", "name", "start", "end", "intensity", "liaison",
              "measure", "finger", "part", "note"}  # fmt: skip

RESTS_ONLY = (
    '<?xml version="1.0" encoding="UTF-8"?><score-partwise version="4.0"><part-list>'
    '<score-part id="P1"><part-name>Piano</part-name></score-part></part-list><part id="P1">'
    '<measure number="1"><attributes><divisions>1</divisions><time><beats>4</beats>'
    "<beat-type>4</beat-type></time><clef><sign>G</sign><line>2</line></clef></attributes>"
    "<direction><direction-type><metronome><beat-unit>quarter</beat-unit><per-minute>120</per-minute>"
    "</metronome></direction-type></direction>"
    "<note><rest/><duration>4</duration><voice>1</voice></note></measure></part></score-partwise>"
)


def run_json(runner, *args):
    """Run ``touches ... --json`` and return the parsed document (the run must succeed)."""
    result = runner.invoke(main, ["touches", *map(str, args), "--json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_table_for_the_demo_score(runner, fixtures):
    result = runner.invoke(main, ["touches", str(fixtures / "demo_minuet.musicxml")])
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert lines[0] == (
        f"{fixtures / 'demo_minuet.musicxml'}: Minuet in G major, BWV Anh. 114, musicxml, tempo from score"
    )
    assert "right hand: 64 touches" in lines and "left hand: 33 touches" in lines
    header = lines[lines.index("right hand: 64 touches") + 1].split()
    assert header == ["index", "group", "pitch", "name", "start", "s", "end", "s",
                      "inten.", "liais.", "meas.", "finger"]  # fmt: skip
    first = lines[lines.index("right hand: 64 touches") + 2].split()
    assert first == ["0", "0", "74", "D5", "0.000", "0.500", "0.60", "0.50", "1"]  # no finger: blank
    assert lines[-1].split() == ["32", "30", "43", "G2", "23.500", "24.000", "0.60", "0.50", "16"]
    assert len(lines) == 1 + 2 * 2 + 64 + 33 + 2  # title, per hand a blank line + title + header
    assert result.stderr == ""


def test_json_document_for_the_demo_score(runner, fixtures):
    document = run_json(runner, fixtures / "demo_minuet.musicxml")
    assert set(document) == {"hands"} and set(document["hands"]) == {"right", "left"}
    right, left = document["hands"]["right"], document["hands"]["left"]
    assert (len(right), len(left)) == (64, 33)
    for hand in (right, left):
        assert [t["index"] for t in hand] == list(range(len(hand)))
        for touch in hand:
            assert set(touch) == TOUCH_KEYS
            assert 21 <= touch["pitch"] <= 108 and touch["end"] > touch["start"] >= 0
            assert 0 < touch["intensity"] <= 1 and 0 <= touch["liaison"] <= 1
            assert touch["finger"] is None  # nothing printed in the demo
    assert right[0] == {
        "index": 0, "group": 0, "pitch": 74, "name": "D5", "start": 0.0, "end": 0.5,
        "intensity": 0.6, "liaison": 0.5, "measure": 1, "finger": None, "part": "P1", "note": "1:0@74",
    }  # fmt: skip
    assert [t["pitch"] for t in left if t["group"] == 0] == [55, 59, 62]  # the opening chord
    assert right[-1]["end"] == left[-1]["end"] == 24.0


def test_json_carries_printed_fingers(runner, fixtures):
    document = run_json(runner, fixtures / "printed_fingering.musicxml")
    fingers = [t["finger"] for hand in document["hands"].values() for t in hand]
    assert None in fingers and set(fingers) - {None} <= {1, 2, 3, 4, 5}
    assert any(isinstance(f, int) for f in fingers)


def test_tempo_option_rescales_every_time(runner, fixtures):
    score = fixtures / "demo_minuet.musicxml"
    at_120 = run_json(runner, score)  # the score's own quarter = 120
    at_60 = run_json(runner, score, "--tempo", "60")
    for hand in ("right", "left"):
        for fast, slow in zip(at_120["hands"][hand], at_60["hands"][hand], strict=True):
            assert slow["start"] == pytest.approx(2 * fast["start"], abs=1e-5)
            assert slow["end"] == pytest.approx(2 * fast["end"], abs=1e-5)
            assert {k: v for k, v in slow.items() if k not in ("start", "end")} == {
                k: v for k, v in fast.items() if k not in ("start", "end")
            }
    table = runner.invoke(main, ["touches", str(score), "--tempo", "60"])
    assert table.stdout.splitlines()[0].endswith("tempo from override")


def test_format_option_overrides_the_suffix(runner, fixtures, tmp_path):
    score = tmp_path / "minuet.dat"
    shutil.copyfile(fixtures / "demo_minuet.musicxml", score)
    document = run_json(runner, score, "--format", "musicxml")
    assert document == run_json(runner, fixtures / "demo_minuet.musicxml")
    # the other way round: a MusicXML file forced through the MIDI reader fails cleanly
    result = runner.invoke(main, ["touches", str(fixtures / "demo_minuet.musicxml"), "--format", "midi"])
    assert result.exit_code == 1
    assert result.stderr.startswith(f"Error: {fixtures / 'demo_minuet.musicxml'}: not a readable MIDI file")


def test_quiet_silences_warnings(runner, fixtures):
    result = runner.invoke(main, ["touches", str(fixtures / "no_tempo.musicxml"), "--json", "-q"])
    assert result.exit_code == 0 and result.stderr == ""
    loud = runner.invoke(main, ["touches", str(fixtures / "no_tempo.musicxml"), "--json"])
    assert loud.exit_code == 0 and loud.stdout == result.stdout
    assert loud.stderr.splitlines() == [
        f"Warning: {fixtures / 'no_tempo.musicxml'}: no tempo mark; using 100 quarter notes a minute"
    ]


def _random_bytes(size: int, seed: int) -> bytes:
    return random.Random(seed).randbytes(size)


def _demo_head(size: int):
    def content(fixtures: Path) -> bytes:
        return (fixtures / "demo_minuet.musicxml").read_bytes()[:size]

    return content


# name, bytes of the file (or a function of the fixtures folder, or a fixture's name), what the
# message says after "Error: <file>"
BAD_INPUTS = [
    ("empty.musicxml", b"", ": the file is empty"),
    ("truncated.musicxml", _demo_head(1000), ": not well-formed XML"),
    ("prose.musicxml", b"Allegro, then a little slower.\n", ": not well-formed XML"),
    ("corrupt.mxl", _random_bytes(2048, seed=1), r": expected a compressed MusicXML \(.mxl\) file"),
    ("garbage.mid", _random_bytes(512, seed=2), ": not a readable MIDI file"),
    ("letter.doc", b"Dear Sir,\n", ": unknown file type '.doc'"),
    ("rests.musicxml", RESTS_ONLY.encode(), ": the score has no notes to play"),
    ("out_of_range.musicxml", "fixture", r", measure 2: expected a pitch in A0-C8 \(MIDI 21-108\), got MIDI 19"),
]  # fmt: skip


@pytest.mark.parametrize(("name", "content", "message"), BAD_INPUTS, ids=[b[0] for b in BAD_INPUTS])
def test_bad_input_is_one_error_line_and_exit_1(runner, fixtures, tmp_path, name, content, message):
    if content == "fixture":
        path = fixtures / name
    else:
        path = tmp_path / name
        path.write_bytes(content(fixtures) if callable(content) else content)
    before = path.read_bytes()
    neighbours = sorted(path.parent.iterdir())
    result = runner.invoke(main, ["touches", str(path), "--json"])
    assert result.exit_code == 1, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)  # no crash, no traceback
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert re.match(rf"Error: {re.escape(str(path))}{message}", lines[0]), lines[0]
    assert "Traceback" not in result.output
    assert path.read_bytes() == before  # the input is never touched
    assert sorted(path.parent.iterdir()) == neighbours  # and nothing is written beside it


def test_missing_file_is_one_error_line_and_exit_1(runner, tmp_path):
    path = tmp_path / "nowhere.musicxml"
    result = runner.invoke(main, ["touches", str(path)])
    assert result.exit_code == 1
    assert result.stdout == ""
    assert result.stderr == f"Error: {path}: no such file\n"
    assert not path.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "args",
    [
        ["touches", "{score}", "--no-such-option"],
        ["touches", "{score}", "--tempo", "-5"],
        ["touches", "{score}", "--tempo", "fast"],
        ["touches", "{score}", "--format", "abc"],
        ["touches", "{score}", "--split", "200"],
        ["touches"],
        ["no-such-command"],
    ],
    ids=["unknown option", "negative tempo", "tempo not a number", "unknown format", "split off the keyboard",
         "no score", "unknown command"],
)  # fmt: skip
def test_bad_usage_exits_2(runner, fixtures, args):
    score = fixtures / "demo_minuet.musicxml"
    result = runner.invoke(main, [arg.format(score=score) for arg in args])
    assert result.exit_code == 2, result.output
    assert result.stdout == ""
    assert "Error: " in result.stderr and "Traceback" not in result.stderr


def test_folder_as_score_is_an_input_error(runner, tmp_path):
    folder = tmp_path / "scores.musicxml"
    folder.mkdir()
    result = runner.invoke(main, ["touches", str(folder)])
    assert result.exit_code == 1
    assert result.stderr == f"Error: {folder}: is a folder, not a score file\n"


def test_warnings_do_not_outlive_the_command(runner, fixtures):
    logger = logging.getLogger("pianofinger")
    before = (logger.level, logger.propagate, list(logger.handlers))
    runner.invoke(main, ["touches", str(fixtures / "no_tempo.musicxml")])
    assert (logger.level, logger.propagate, list(logger.handlers)) == before


def test_python_dash_m_runs_the_command_and_warns_on_stderr(fixtures, tmp_path):
    """The real interpreter, outside the repository: ``python -m pianofinger`` works."""
    score = fixtures / "no_tempo.musicxml"
    done = subprocess.run(
        [sys.executable, "-m", "pianofinger", "touches", str(score), "--json"],
        cwd=tmp_path, capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    document = json.loads(done.stdout)  # stdout is the JSON document and nothing else
    assert [t["start"] for t in document["hands"]["right"]] == [0.0, 0.6]  # 100 quarters a minute
    assert done.stderr.splitlines() == [
        f"Warning: {score}: no tempo mark; using 100 quarter notes a minute"
    ]
    assert "Warning" not in done.stdout


def test_console_script_is_installed(tmp_path):
    script = shutil.which("pianofinger", path=str(Path(sys.executable).parent))
    if script is None:
        pytest.skip("no pianofinger script beside this interpreter (not installed in this environment)")
    done = subprocess.run([script, "--version"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=60, check=False)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("pianofinger, version ")
