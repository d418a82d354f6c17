"""``pianofinger annotate``: output names and formats, the summary, the report, and every way to fail.

The search is slow (about a second for ten notes), so every run here fingers a score of a
few notes, and the error cases fail before the search starts.
"""

from __future__ import annotations

import importlib
import json
import re
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from pianofinger import Hand, load_piece
from pianofinger.cli import main

ROOT = Path(__file__).resolve().parents[2]

#: A PIG file of both hands: a C major triad broken in the right hand over a held C3.
PIG_TEXT = (ROOT / "fixtures" / "broken_triad_over_bass.txt").read_text(encoding="utf-8")


def cli_runner() -> CliRunner:
    """A CliRunner with stdout and stderr apart (as the ``runner`` fixture, for module-scoped fixtures)."""
    try:
        return CliRunner(mix_stderr=False)
    except TypeError:
        return CliRunner()


def summary_pattern(score, output) -> re.Pattern:
    """The one line ``annotate`` prints: ``<score> -> <output>: F of N notes fingered, cost C, S s``."""
    return re.compile(
        rf"{re.escape(str(score))} -> {re.escape(str(output))}: (\d+) of (\d+) notes fingered, "
        r"cost \d+\.\d, \d+\.\d s"
    )


def fingers(path, hand: Hand | None = None) -> list:
    """The fingers of a score as ``load_piece`` reads them back (both hands, right first)."""
    piece = load_piece(path)
    hands = (hand,) if hand is not None else (Hand.RIGHT, Hand.LEFT)
    return [t.finger for side in hands for t in piece.touches(side)]


def documented_report_keys() -> set[str]:
    """Every key of the field table of docs/report.md, as written there (``totals.<hand>.cost``)."""
    text = (ROOT / "docs" / "report.md").read_text(encoding="utf-8")
    return set(re.findall(r"^\| `([^`]+)` \|", text, re.MULTILINE))


def one_error_line(result) -> str:
    """The single ``Error: ...`` line of a failed run (exit 1, nothing on stdout, no traceback)."""
    assert result.exit_code == 1, (result.stdout, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), result.stderr
    assert result.stdout == ""
    return lines[0]


@pytest.fixture(scope="module")
def chords_run(tmp_path_factory):
    """``annotate chords.musicxml -o <tmp>/out.musicxml --report <tmp>/report.json``, run once
    for the tests that only look at what it wrote; progress is on, as for a terminal."""
    folder = tmp_path_factory.mktemp("chords")
    score = shutil.copy(ROOT / "fixtures" / "chords.musicxml", folder / "chords.musicxml")
    output, report = folder / "out.musicxml", folder / "report.json"
    module = importlib.import_module("pianofinger.cli.annotate")
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(module, "show_progress", lambda: True)
        result = cli_runner().invoke(main, ["annotate", str(score), "-o", str(output), "--report", str(report)])
    return {"folder": folder, "score": Path(score), "output": output, "report": report, "result": result}


def test_explicit_output_summary_and_progress(chords_run):
    result = chords_run["result"]
    assert result.exit_code == 0, (result.stdout, result.stderr)
    lines = result.stdout.splitlines()
    assert len(lines) == 1
    match = summary_pattern(chords_run["score"], chords_run["output"]).fullmatch(lines[0])
    assert match and match.groups() == ("6", "6"), lines[0]
    # progress went to stderr (we told the command stderr is a terminal), and only there
    assert "onsets" in result.stderr and "onsets" not in result.stdout
    assert "Warning" not in result.stderr and "Error" not in result.stderr
    assert sorted(p.name for p in chords_run["folder"].iterdir()) == ["chords.musicxml", "out.musicxml", "report.json"]


def test_output_reads_back_with_a_finger_on_every_touch(chords_run):
    found = fingers(chords_run["output"])
    assert len(found) == 6 and all(f in (1, 2, 3, 4, 5) for f in found)
    assert chords_run["score"].read_bytes() == (ROOT / "fixtures" / "chords.musicxml").read_bytes()  # input untouched


def test_report_has_the_documented_keys(chords_run):
    document = json.loads(chords_run["report"].read_text(encoding="utf-8"))
    documented = documented_report_keys()
    top = {key for key in documented if "." not in key}
    assert set(document) == top  # hand_size and seconds too: the command always gives them
    note_keys = {key.removeprefix("notes[].") for key in documented if key.startswith("notes[].")}
    assert len(document["notes"]) == 6
    for note in document["notes"]:
        assert set(note) == note_keys
        assert note["finger"] in (1, 2, 3, 4, 5)
    assert [n["finger"] for n in document["notes"]] == fingers(chords_run["output"])
    assert document["totals"]["notes"] == document["totals"]["fingered"] == 6
    for hand in ("right", "left"):
        assert set(document["totals"][hand]) == {"notes", "fingered", "cost"}
        stats = {key.removeprefix("search.<hand>.") for key in documented if key.startswith("search.<hand>.")}
        assert set(document["search"][hand]) == stats
        assert document["alternatives"][hand] == []
    assert document["hand_size"] == "M" and document["format"] == "musicxml"
    assert document["file"] == str(chords_run["score"])


def test_output_gets_the_usual_file_mode(chords_run):
    # the output is written to a temporary file (mode 0600) and renamed: it must not stay private
    plain = chords_run["folder"] / "plain.txt"
    plain.write_text("", encoding="utf-8")  # a file created the ordinary way, under the same umask
    try:
        assert (chords_run["output"].stat().st_mode & 0o777) == (plain.stat().st_mode & 0o777)
    finally:
        plain.unlink()


def test_default_output_name_beside_a_musicxml_score(runner, fixtures, tmp_path):
    score = Path(shutil.copy(fixtures / "two_voices.musicxml", tmp_path / "two_voices.musicxml"))
    result = runner.invoke(main, ["annotate", str(score)])
    assert result.exit_code == 0, (result.stdout, result.stderr)
    output = tmp_path / "two_voices.fingered.musicxml"
    assert summary_pattern(score, output).fullmatch(result.stdout.strip())
    assert result.stderr == ""  # no terminal under CliRunner: no progress
    assert sorted(p.name for p in tmp_path.iterdir()) == ["two_voices.fingered.musicxml", "two_voices.musicxml"]
    assert all(f in (1, 2, 3, 4, 5) for f in fingers(output)) and len(fingers(output)) == 5


def test_hands_right_leaves_the_left_hand_unfingered(runner, fixtures, tmp_path):
    output = tmp_path / "right.musicxml"
    result = runner.invoke(main, ["annotate", str(fixtures / "two_part_piano.musicxml"), "-o", str(output),
                                  "--hands", "right"])
    assert result.exit_code == 0, (result.stdout, result.stderr)
    match = summary_pattern(fixtures / "two_part_piano.musicxml", output).fullmatch(result.stdout.strip())
    assert match and match.groups() == ("2", "3")
    assert all(f in (1, 2, 3, 4, 5) for f in fingers(output, Hand.RIGHT)) and len(fingers(output, Hand.RIGHT)) == 2
    assert fingers(output, Hand.LEFT) == [None]


def test_pig_input_gives_pig_output(runner, tmp_path):
    score = tmp_path / "both.txt"
    score.write_text(PIG_TEXT, encoding="utf-8")
    result = runner.invoke(main, ["annotate", str(score)])
    assert result.exit_code == 0, (result.stdout, result.stderr)
    output = tmp_path / "both.fingered.txt"
    assert summary_pattern(score, output).fullmatch(result.stdout.strip())
    assert score.read_text(encoding="utf-8") == PIG_TEXT  # untouched
    written = output.read_text(encoding="utf-8").splitlines()
    original = PIG_TEXT.splitlines()
    assert written[0] == original[0] and len(written) == len(original)
    for old, new in zip(original[1:], written[1:], strict=True):
        *columns, finger = new.split("\t")
        assert columns == old.split("\t")[:-1]  # only the finger column changes
        channel = int(columns[6])
        assert int(finger) in ((1, 2, 3, 4, 5) if channel == 0 else (-1, -2, -3, -4, -5))
    piece = load_piece(output)
    assert piece.format == "pig" and len(piece.right) == 3 and len(piece.left) == 1
    assert all(t.finger in (1, 2, 3, 4, 5) for t in piece.right + piece.left)


def test_midi_input_gives_pig_output(runner, tmp_path, write_midi):
    score = write_midi(tmp_path / "melody.mid")
    result = runner.invoke(main, ["annotate", str(score)])
    assert result.exit_code == 0, (result.stdout, result.stderr)
    output = tmp_path / "melody.fingered.txt"  # MIDI cannot carry fingers
    assert summary_pattern(score, output).fullmatch(result.stdout.strip())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["melody.fingered.txt", "melody.mid"]
    piece = load_piece(output)
    assert piece.format == "pig" and [t.pitch for t in piece.right] == [60, 62, 64]
    assert all(t.finger in (1, 2, 3, 4, 5) for t in piece.right)


def test_printed_fingers_are_kept_unless_ignored(runner, fixtures, tmp_path):
    source = fixtures / "printed_fingering.musicxml"
    printed = fingers(source)
    assert 0 < sum(f is not None for f in printed) < len(printed)  # some printed, some not
    kept, ignored = tmp_path / "kept.musicxml", tmp_path / "ignored.musicxml"
    assert runner.invoke(main, ["annotate", str(source), "-o", str(kept)]).exit_code == 0
    result = fingers(kept)
    assert all(f in (1, 2, 3, 4, 5) for f in result)
    assert [f for f, p in zip(result, printed, strict=True) if p is not None] == [p for p in printed if p is not None]
    assert runner.invoke(main, ["annotate", str(source), "-o", str(ignored), "--ignore-existing"]).exit_code == 0
    free = fingers(ignored)
    assert all(f in (1, 2, 3, 4, 5) for f in free)
    # the printed fingering of this fixture is far from the model's best, so the free search moves some of it
    assert [f for f, p in zip(free, printed, strict=True) if p is not None] != [p for p in printed if p is not None]


def test_alternatives_go_into_the_report(runner, fixtures, tmp_path):
    output, report = tmp_path / "out.musicxml", tmp_path / "report.json"
    result = runner.invoke(main, ["annotate", str(fixtures / "two_part_piano.musicxml"), "-o", str(output),
                                  "--alternatives", "2", "--report", str(report)])
    assert result.exit_code == 0, (result.stdout, result.stderr)
    document = json.loads(report.read_text(encoding="utf-8"))
    best = {hand: [n["finger"] for n in document["notes"] if n["hand"] == hand] for hand in ("right", "left")}
    for hand, count in (("right", 2), ("left", 1)):
        alternatives = document["alternatives"][hand]
        assert len(alternatives) == 2
        costs = [a["cost"] for a in alternatives]
        assert costs == sorted(costs) and costs[0] >= document["totals"][hand]["cost"]
        for alternative in alternatives:
            assert len(alternative["fingers"]) == count
            assert all(f in (1, 2, 3, 4, 5) for f in alternative["fingers"])
            assert alternative["fingers"] != best[hand]


# --- errors: one line on stderr, exit 1, the input untouched and nothing left behind ---


@pytest.fixture
def workspace(fixtures, tmp_path, write_midi):
    """A folder holding a copy of chords.musicxml, a tiny MIDI file and a PIG file."""
    shutil.copy(fixtures / "chords.musicxml", tmp_path / "chords.musicxml")
    write_midi(tmp_path / "melody.mid")
    (tmp_path / "both.txt").write_text(PIG_TEXT, encoding="utf-8")
    return tmp_path


def snapshot(folder: Path) -> dict:
    """Every file under ``folder`` (hidden temporary files too) with its bytes."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["chords.musicxml", "-o", "chords.musicxml"], "Error: chords.musicxml: the output would overwrite the input"),
        (["chords.musicxml", "-o", "./chords.musicxml"], "Error: chords.musicxml: the output would overwrite"),
        (["melody.mid", "-o", "melody.mid"], "Error: melody.mid: the output would overwrite the input"),
        (["both.txt", "-o", "both.txt"], "Error: both.txt: the output would overwrite the input"),
        (["chords.musicxml", "-o", "out.docx"], "Error: out.docx: unknown output type '.docx'"),
        (["chords.musicxml", "-o", "out"], "Error: out: unknown output type '(no suffix)'"),
        (["melody.mid", "-o", "melody.mid.musicxml"], "Error: melody.mid.musicxml: a midi score can only be written"),
        (["both.txt", "-o", "both.musicxml"], "Error: both.musicxml: a pig score can only be written"),
        (["chords.musicxml", "-o", "nowhere/out.musicxml"], "Error: nowhere/out.musicxml: the output folder does not"),
        (["missing.musicxml"], "Error: missing.musicxml: no such file"),
        (["missing.musicxml", "-o", "out.musicxml"], "Error: missing.musicxml: no such file"),
        (["chords.musicxml", "--report", "chords.musicxml"], "Error: chords.musicxml: the report would overwrite"),
        (["chords.musicxml", "--report", "chords.fingered.musicxml"], "Error: chords.fingered.musicxml: the report wo"),
        (["chords.musicxml", "-o", "o.xml", "--report", "o.xml"], "Error: o.xml: the report would overwrite the finge"),
        (["chords.musicxml", "--report", "nowhere/r.json"], "Error: nowhere/r.json: the report folder does not exist"),
    ],
    ids=lambda v: " ".join(v) if isinstance(v, list) else None,
)
def test_errors_are_one_line_and_leave_the_folder_as_it_was(runner, workspace, monkeypatch, args, message):
    monkeypatch.chdir(workspace)
    before = snapshot(workspace)
    line = one_error_line(runner.invoke(main, ["annotate", *args]))
    assert line.startswith(message), line
    assert snapshot(workspace) == before  # the input untouched, no output, no temporary file


@pytest.mark.parametrize(
    ("content", "message"),
    [("weights = [\n", "not a TOML file"), ("no_such_parameter = 1\n", "unknown parameters: no_such_parameter")],
    ids=["not TOML", "unknown key"],
)
def test_bad_params_file_is_one_error_line(runner, workspace, monkeypatch, content, message):
    monkeypatch.chdir(workspace)
    (workspace / "bad.toml").write_text(content, encoding="utf-8")
    before = snapshot(workspace)
    line = one_error_line(runner.invoke(main, ["annotate", "chords.musicxml", "--params", "bad.toml"]))
    assert line.startswith("Error: bad.toml: ") and message in line, line
    assert snapshot(workspace) == before


def test_unreadable_score_is_one_error_line(runner, workspace, monkeypatch):
    monkeypatch.chdir(workspace)
    (workspace / "noise.mid").write_bytes(b"not a midi file")
    before = snapshot(workspace)
    line = one_error_line(runner.invoke(main, ["annotate", "noise.mid"]))
    assert line.startswith("Error: noise.mid: not a readable MIDI file"), line
    assert snapshot(workspace) == before


@pytest.mark.parametrize("args", [["--hands", "both-ish"], ["--alternatives", "-1"], ["--hand-size", "XL"]])
def test_bad_usage_exits_2(runner, workspace, monkeypatch, args):
    monkeypatch.chdir(workspace)
    result = runner.invoke(main, ["annotate", "chords.musicxml", *args])
    assert result.exit_code == 2
    assert "Error: " in result.stderr and "Traceback" not in result.stderr
    assert not (workspace / "chords.fingered.musicxml").exists()
