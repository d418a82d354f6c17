"""``pianofinger benchmark``: a made-up PIG folder of tiny pieces, fingered, resumed and scored.

The pieces have a handful of notes each, so the search takes about a second; ``--jobs 1``
keeps it in this process.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from pianofinger.cli import main
from pianofinger.errors import NoFingeringError

HEADER = "//Version: PianoFingering_v170101\n"
#: (pitch, channel) of the notes of each made-up piece: both hands, then the right alone.
NOTES = {1: [("C4", 0), ("C3", 1), ("E4", 0), ("G4", 0)], 2: [("G4", 0), ("E4", 0), ("C4", 0)]}
#: Each piece's annotators: their finger columns.
ANNOTATORS = {1: {1: ["1", "-5", "2", "3"], 2: ["1", "-5", "3", "5"]}, 2: {1: ["5", "3", "1"]}}


def pig_text(notes, fingers) -> str:
    return HEADER + "".join(f"{i}\t{i / 2}\t{i / 2 + 0.5}\t{pitch}\t64\t80\t{channel}\t{finger}\n"
                            for i, ((pitch, channel), finger) in enumerate(zip(notes, fingers, strict=True)))


@pytest.fixture
def dataset(tmp_path) -> Path:
    """A made-up PIG dataset folder (FingeringFiles/ of pieces 001 and 002)."""
    folder = tmp_path / "pig" / "FingeringFiles"
    folder.mkdir(parents=True)
    for piece, annotators in ANNOTATORS.items():
        for annotator, fingers in annotators.items():
            text = pig_text(NOTES[piece], fingers)
            (folder / f"{piece:03d}-{annotator}_fingering.txt").write_text(text, encoding="utf-8")
    return tmp_path / "pig"


def run(runner, *args):
    return runner.invoke(main, ["benchmark", *map(str, args)])


def test_fingers_the_pieces_writes_the_estimates_and_scores_them(runner, dataset, tmp_path):
    out = tmp_path / "out"
    result = run(runner, dataset, "--pieces", "1-2", "-o", out, "--jobs", "1", "--json")
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in out.iterdir()) == ["001-1_fingering.txt", "002-1_fingering.txt", "settings.json"]
    document = json.loads(result.stdout)
    assert [p["piece"] for p in document["pieces"]] == ["001", "002"]
    first = document["pieces"][0]
    assert first["notes"] == 4 and first["annotators"] == 2 and first["seconds"] > 0
    assert first["hands"]["right"]["notes"] == 3 and first["hands"]["left"]["notes"] == 1
    assert set(first["rates"]) == {"gen", "high", "soft", "rec"}
    assert all(0.0 <= r <= 1.0 for r in first["rates"].values())
    assert document["mean"]["pieces"] == 2 and document["failed"] == []
    # the estimate is the annotator file with the fingers of the search: the same notes
    source = (dataset / "FingeringFiles" / "001-1_fingering.txt").read_text(encoding="utf-8").splitlines()
    estimate = (out / "001-1_fingering.txt").read_text(encoding="utf-8").splitlines()
    assert [line.split()[:7] for line in estimate] == [line.split()[:7] for line in source]
    assert all(int(line.split()[7]) in (1, 2, 3, 4, 5) for line in estimate[1:] if line.split()[6] == "0")
    assert all(int(line.split()[7]) in (-1, -2, -3, -4, -5) for line in estimate[1:] if line.split()[6] == "1")


def test_a_second_run_resumes_without_searching_again(runner, dataset, tmp_path, monkeypatch):
    out = tmp_path / "out"
    assert run(runner, dataset, "--pieces", "2", "-o", out, "--jobs", "1").exit_code == 0
    written = (out / "002-1_fingering.txt").read_bytes()

    def no_search(*args, **kwargs):
        raise AssertionError("the search ran again")

    monkeypatch.setattr("pianofinger.annotate.annotate_file", no_search)
    result = run(runner, dataset, "--pieces", "2", "-o", out, "--jobs", "1")
    assert result.exit_code == 0, result.output
    assert (out / "002-1_fingering.txt").read_bytes() == written
    assert "Searched" not in result.stdout  # nothing was searched this time
    lines = result.stdout.splitlines()
    assert lines[1].split()[:6] == ["piece", "N", "M_gen", "M_high", "M_soft", "M_rec"]
    assert lines[2].split()[:2] == ["002", "3"] and lines[3].split()[:2] == ["mean", "3"]


def test_progress_goes_to_a_terminal_stderr(runner, dataset, tmp_path, monkeypatch):
    module = sys.modules["pianofinger.cli.benchmark"]  # the attribute of pianofinger.cli is the command
    monkeypatch.setattr(module, "show_progress", lambda: True)
    out = tmp_path / "out"
    result = run(runner, dataset, "--pieces", "2", "-o", out, "--jobs", "1")
    assert result.exit_code == 0, result.output
    assert "\rFingering: 1/1 pieces, 002 done in " in result.stderr
    assert "Fingering" not in result.stdout
    again = run(runner, dataset, "--pieces", "1-2", "-o", out, "--jobs", "1", "-q")
    assert again.exit_code == 0 and again.stderr == ""
    again = run(runner, dataset, "--pieces", "2", "-o", out, "--jobs", "1")
    assert again.stderr == f"1 of 1 pieces already estimated in {out}; not redone\n"


def test_an_output_of_other_settings_is_refused(runner, dataset, tmp_path):
    out = tmp_path / "out"
    assert run(runner, dataset, "--pieces", "2", "-o", out, "--jobs", "1").exit_code == 0
    result = run(runner, dataset, "--pieces", "2", "-o", out, "--hand-size", "L")
    assert result.exit_code == 1
    assert result.stderr.strip() == f"Error: {out}: holds estimates made with another hand size; " \
                                    "choose another -o or empty the folder"


def test_the_default_output_is_pig_estimates_here(runner, dataset, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run(runner, dataset, "--pieces", "2", "--jobs", "1")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "pig-estimates" / "002-1_fingering.txt").is_file()
    assert result.stdout.splitlines()[-2].startswith("Rates in %; mean = plain mean of the 1 per-piece rates")
    assert result.stdout.splitlines()[-1].startswith("Searched 1 pieces (3 notes) in ")


def test_a_piece_the_search_cannot_finger_is_reported_and_the_rest_scored(runner, dataset, tmp_path, monkeypatch):
    import pianofinger.annotate

    real = pianofinger.annotate.annotate_file

    def fail_on_piece_2(path, *args, **kwargs):
        if Path(path).name.startswith("002"):
            raise NoFingeringError(f"{path}: right hand: no feasible fingering")
        return real(path, *args, **kwargs)

    monkeypatch.setattr("pianofinger.annotate.annotate_file", fail_on_piece_2)
    out = tmp_path / "out"
    result = run(runner, dataset, "--pieces", "1-2", "-o", out, "--jobs", "1", "--json")
    assert result.exit_code == 1
    document = json.loads(result.stdout)
    assert [p["piece"] for p in document["pieces"]] == ["001"]
    assert document["failed"] == [{"piece": "002", "message": f"{dataset / 'FingeringFiles' / '002-1_fingering.txt'}:"
                                                               " right hand: no feasible fingering"}]
    assert "Error: piece 002: " in result.stderr
    assert not (out / "002-1_fingering.txt").exists()


def test_scores_existing_estimates_without_searching(runner, dataset, tmp_path, monkeypatch):
    monkeypatch.setattr("pianofinger.annotate.annotate_file", None)  # any search would fail
    estimates = tmp_path / "est"
    estimates.mkdir()
    (estimates / "001-1_fingering.txt").write_text(pig_text(NOTES[1], ["1", "-5", "3", "3"]), encoding="utf-8")
    (estimates / "002-1_fingering.txt").write_text(pig_text(NOTES[2], ["5", "3", "1"]), encoding="utf-8")
    result = run(runner, dataset / "FingeringFiles", "--pieces", "1-2", "--estimates", estimates, "--json")
    assert result.exit_code == 0, result.output
    document = json.loads(result.stdout)
    first, second = document["pieces"]
    # piece 1: annotator 1 misses note 2 ("2"), annotator 2 note 3 ("5")
    assert first["rates"]["gen"] == pytest.approx(3 / 4)
    # right hand C4 E4 G4 fingered 1 3 3: annotator 1 gave 1 2 3, annotator 2 1 3 5.  M_soft
    # takes 2 for E4 and 1 for G4 for free; M_rec may not (they disagreed on E4): 1 mismatch
    assert first["rates"]["soft"] == 1.0
    assert first["rates"]["rec"] == pytest.approx(3 / 4) and first["rates"]["high"] == pytest.approx(3 / 4)
    assert second["rates"] == {"gen": 1.0, "high": 1.0, "soft": 1.0, "rec": 1.0}
    assert document["mean"]["rates"]["gen"] == pytest.approx((3 / 4 + 1) / 2)
    assert first["seconds"] is None
    assert not (tmp_path / "pig-estimates").exists()


def test_confusion_matrices_of_existing_estimates(runner, dataset, tmp_path):
    estimates = tmp_path / "est"
    estimates.mkdir()
    (estimates / "001-1_fingering.txt").write_text(pig_text(NOTES[1], ["1", "-5", "3", "3"]), encoding="utf-8")
    result = run(runner, dataset, "--pieces", "1", "--estimates", estimates, "--confusion", "--json")
    assert result.exit_code == 0, result.output
    right, left = (json.loads(result.stdout)["confusion"][h] for h in ("right", "left"))
    # right hand C4 E4 G4 as 1 3 3 against 1 2 3 and 1 3 5; left C3 as 5 against 5 and 5
    assert right[1][1] == 2 and right[3][2] == 1 and right[3][3] == 2 and right[3][5] == 1
    assert left[5][5] == 2 and sum(map(sum, right)) + sum(map(sum, left)) == 8
    table = run(runner, dataset, "--pieces", "1", "--estimates", estimates, "--confusion")
    assert "right hand: % of (note, annotator) pairs" in table.stdout


@pytest.mark.parametrize("option", [["-o", "x"], ["--jobs", "2"], ["--hand-size", "L"], ["--params", "p.toml"]])
def test_search_options_are_bad_usage_with_estimates(runner, dataset, tmp_path, option):
    result = run(runner, dataset, "--estimates", tmp_path, *option)
    assert result.exit_code == 2
    assert "only when running the search, not with --estimates" in result.stderr


@pytest.mark.parametrize("pieces", ["0", "1-", "31-3", "x"])
def test_bad_pieces_are_bad_usage(runner, dataset, pieces):
    result = run(runner, dataset, "--pieces", pieces)
    assert result.exit_code == 2
    assert "--pieces" in result.stderr


def test_a_missing_estimate_is_an_error(runner, dataset, tmp_path):
    result = run(runner, dataset, "--pieces", "1", "--estimates", tmp_path)
    assert result.exit_code == 1
    expected = f"Error: {tmp_path}: no estimate for piece 001 (expected a file 001-1_fingering.txt)"
    assert result.stderr.strip() == expected


def test_a_folder_that_is_not_the_dataset_is_an_error(runner, tmp_path):
    result = run(runner, tmp_path, "--pieces", "1", "-o", tmp_path / "out")
    assert result.exit_code == 1
    assert "not the PIG dataset" in result.stderr
    assert not (tmp_path / "out").exists()


def test_the_published_hmm_estimates_score_as_published(runner, pig_folder):
    results = pig_folder.parent / "pig_baselines" / "Result_FHMM3"
    if not results.is_dir():
        pytest.skip(f"{results} not found")
    result = run(runner, pig_folder, "--estimates", results)
    assert result.exit_code == 0, result.output
    mean = next(line for line in result.stdout.splitlines() if line.startswith("mean"))
    assert mean.split()[1:6] == ["10225", "64.48", "71.00", "85.49", "77.78"]
