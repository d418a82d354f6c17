"""The benchmark's pieces: piece ranges, finding the files, resuming, settings, the document."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pianofinger.benchmark import (
    SETTINGS_FILE,
    annotator_files,
    check_settings,
    estimate_file,
    fingering_folder,
    parse_pieces,
    plan_estimates,
    results_document,
    score_estimates,
    settings_record,
)
from pianofinger.errors import ScoreError
from pianofinger.evaluator.params import DEFAULT_PARAMS, ModelParams

HEADER = "//Version: PianoFingering_v170101\n"


def pig_text(fingers) -> str:
    """PIG text of right-hand notes C4, D4, E4, ... fingered ``fingers``."""
    names = ["C4", "D4", "E4", "F4", "G4"]
    return HEADER + "".join(f"{i}\t{i / 2}\t{i / 2 + 0.5}\t{names[i]}\t64\t80\t0\t{f}\n" for i, f in enumerate(fingers))


@pytest.fixture
def dataset(tmp_path) -> Path:
    """A made-up PIG folder: piece 1 by annotators 1, 2 and 10; piece 2 by annotator 1."""
    folder = tmp_path / "pig" / "FingeringFiles"
    folder.mkdir(parents=True)
    (folder / "001-1_fingering.txt").write_text(pig_text([1, 2, 3]), encoding="utf-8")
    (folder / "001-2_fingering.txt").write_text(pig_text([1, 2, 4]), encoding="utf-8")
    (folder / "001-10_fingering.txt").write_text(pig_text([2, 3, 4]), encoding="utf-8")
    (folder / "002-1_fingering.txt").write_text(pig_text([1, 3]), encoding="utf-8")
    return tmp_path / "pig"


@pytest.mark.parametrize(("text", "pieces"), [
    ("1-30", list(range(1, 31))), ("5", [5]), ("1-3,7", [1, 2, 3, 7]), (" 2 - 3 , 3 ", [2, 3]), ("150", [150]),
])  # fmt: skip
def test_piece_ranges(text, pieces):
    assert parse_pieces(text) == pieces


@pytest.mark.parametrize("text", ["", "0", "151", "3-2", "a", "1-", "1,,2", "1-30-40"])
def test_bad_piece_ranges(text):
    with pytest.raises(ValueError, match="expected"):
        parse_pieces(text)


def test_the_annotator_files_are_found_in_the_dataset_or_its_fingering_folder(dataset):
    assert fingering_folder(dataset) == dataset / "FingeringFiles"
    assert fingering_folder(dataset / "FingeringFiles") == dataset / "FingeringFiles"
    with pytest.raises(ScoreError, match="not the PIG dataset"):
        fingering_folder(dataset.parent)


def test_annotators_are_in_number_order(dataset):
    names = [p.name for p in annotator_files(dataset / "FingeringFiles", 1)]
    assert names == ["001-1_fingering.txt", "001-2_fingering.txt", "001-10_fingering.txt"]
    with pytest.raises(ScoreError, match="piece 003"):
        annotator_files(dataset / "FingeringFiles", 3)


def test_an_estimate_is_the_one_file_named_after_its_piece(tmp_path):
    (tmp_path / "0010_fingering.txt").write_text("", encoding="utf-8")  # piece 10, not 1
    with pytest.raises(ScoreError, match="no estimate for piece 001"):
        estimate_file(tmp_path, 1)
    (tmp_path / "001-1_fingering.txt").write_text("", encoding="utf-8")
    assert estimate_file(tmp_path, 1).name == "001-1_fingering.txt"
    (tmp_path / "001_pianoplayer.txt").write_text("", encoding="utf-8")
    with pytest.raises(ScoreError, match="more than one estimate for piece 001"):
        estimate_file(tmp_path, 1)


def test_pieces_already_estimated_are_not_planned_again(dataset, tmp_path):
    out = tmp_path / "out"
    todo, done = plan_estimates(dataset, [1, 2], out)
    assert [(p, s.name, o) for p, s, o in todo] == [
        (1, "001-1_fingering.txt", out / "001-1_fingering.txt"),
        (2, "002-1_fingering.txt", out / "002-1_fingering.txt"),
    ]
    assert done == []
    out.mkdir()
    (out / "002-1_fingering.txt").write_text(pig_text([1, 2]), encoding="utf-8")
    todo, done = plan_estimates(dataset, [1, 2], out)
    assert [p for p, _, _ in todo] == [1] and done == [2]


def test_the_settings_are_recorded_and_checked(tmp_path):
    record = settings_record("M", None)
    assert record["hand_size"] == "M" and record["params"]["tip_speed"] == DEFAULT_PARAMS.tip_speed
    assert settings_record("M", DEFAULT_PARAMS) == record
    assert settings_record("M", ModelParams()) != record  # the hand-set parameters are other settings
    check_settings(tmp_path, record, has_estimates=False)
    assert json.loads((tmp_path / SETTINGS_FILE).read_text(encoding="utf-8")) == record
    check_settings(tmp_path, record, has_estimates=True)  # the same settings: resume
    with pytest.raises(ScoreError, match="another hand size; choose another -o"):
        check_settings(tmp_path, settings_record(21.5, None), has_estimates=True)
    with pytest.raises(ScoreError, match="another params"):
        check_settings(tmp_path, settings_record("M", ModelParams(tip_speed=0.4)), has_estimates=True)


def test_estimates_of_unknown_settings_are_refused(tmp_path):
    with pytest.raises(ScoreError, match="no settings.json"):
        check_settings(tmp_path, settings_record("M", None), has_estimates=True)
    (tmp_path / SETTINGS_FILE).write_text("{", encoding="utf-8")
    with pytest.raises(ScoreError, match="not a readable settings file"):
        check_settings(tmp_path, settings_record("M", None), has_estimates=True)


def test_estimates_are_scored_against_every_annotator(dataset, tmp_path):
    (tmp_path / "est").mkdir()
    (tmp_path / "est" / "001-1_fingering.txt").write_text(pig_text([1, 2, 4]), encoding="utf-8")
    (tmp_path / "est" / "002.txt").write_text(pig_text([1, 3]), encoding="utf-8")
    scored = score_estimates(dataset, tmp_path / "est", [1, 2])
    first, second = (score for score, _ in scored)
    assert (first.name, first.annotators, first.notes) == ("001", 3, 3)
    assert first.rates["gen"] == pytest.approx((2 / 3 + 3 / 3 + 1 / 3) / 3)
    assert first.rates["high"] == 1.0 and second.rates["high"] == 1.0
    document = results_document(scored, seconds={1: 2.5})
    assert document["metrics"] == ["gen", "high", "soft", "rec"]
    assert [p["piece"] for p in document["pieces"]] == ["001", "002"]
    assert document["pieces"][0]["seconds"] == 2.5 and document["pieces"][1]["seconds"] is None
    assert document["pieces"][0]["hands"] == {"right": {"notes": 3, "rates": first.rates},
                                              "left": {"notes": 0, "rates": None}}
    assert document["mean"]["pieces"] == 2 and document["mean"]["notes"] == 5
    assert document["mean"]["rates"]["gen"] == pytest.approx((first.rates["gen"] + 1.0) / 2)
    assert document["mean"]["hands"]["left"] == {"notes": 0, "rates": None}
    assert document["failed"] == []
    json.dumps(document)  # JSON-ready


def test_a_missing_estimate_folder_is_a_score_error(dataset, tmp_path):
    with pytest.raises(ScoreError, match="not a folder"):
        score_estimates(dataset, tmp_path / "nowhere", [1])
