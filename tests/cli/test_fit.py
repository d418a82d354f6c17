"""``pianofinger fit``: learn from a fingered score, write TOML that loads; errors are one line."""

from __future__ import annotations

import shutil

from pianofinger import load_params
from pianofinger.cli import main


def test_fit_writes_parameters_that_load(runner, fixtures, tmp_path):
    scores = tmp_path / "scores"
    scores.mkdir()
    for name in ("031-1_fingering.txt", "035-1_fingering.txt"):
        shutil.copy(fixtures / "fingered_scales.txt", scores / name)
    shutil.copy(fixtures / "fingered_scales.txt", scores / "001-1_fingering.txt")  # test set: left out
    out = tmp_path / "learned.toml"
    result = runner.invoke(main, ["fit", str(scores), "-o", str(out), "--windows", "4",
                                  "--validation", "0.5", "--jobs", "1"])
    assert result.exit_code == 0, result.output + result.stderr
    assert "Left out 1 files of the PIG test set" in result.stderr
    assert "Learned from 1 scores, 1 held out" in result.stdout
    learned = load_params(out)
    assert learned.weight("weak_finger") == 1.0
    assert len(learned.weak_finger_penalty) == 5 and min(learned.weak_finger_penalty) > 0


def test_fit_without_fingered_scores_is_a_one_line_error(runner, tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    out = tmp_path / "learned.toml"
    result = runner.invoke(main, ["fit", str(empty), "-o", str(out)])
    assert result.exit_code == 1
    assert result.stderr.count("\n") == 1 and str(empty) in result.stderr
    assert not out.exists()


def test_fit_of_a_missing_path(runner, tmp_path):
    result = runner.invoke(main, ["fit", str(tmp_path / "nowhere"), "-o", str(tmp_path / "x.toml")])
    assert result.exit_code == 1
    assert "no such file or folder" in result.stderr


def test_fit_with_search_rounds(runner, fixtures, tmp_path):
    scores = tmp_path / "scores"
    scores.mkdir()
    shutil.copy(fixtures / "fingered_scales.txt", scores / "031-1_fingering.txt")
    out = tmp_path / "learned.toml"
    result = runner.invoke(main, ["fit", str(scores), "-o", str(out), "--windows", "3", "--search-pieces", "1",
                                  "--search-rounds", "2", "--validation", "0", "--jobs", "1"])
    assert result.exit_code == 0, result.output + result.stderr
    assert "runs where the search disagreed" in result.stdout
    load_params(out)



def test_defaults_in_the_help_are_the_library_defaults(runner):
    from pianofinger.learning.fit import SUCCESSION_SPREAD
    from pianofinger.learning.objective import ROBUST_SCALE

    result = runner.invoke(main, ["fit", "--help"])
    text = " ".join(result.output.split())
    assert f"(default {ROBUST_SCALE:g};" in text
    assert f"succession price (default {SUCCESSION_SPREAD:g})" in text


def test_fit_learns_succession_prices_unless_told_not_to(runner, fixtures, tmp_path):
    scores = tmp_path / "scores"
    scores.mkdir()
    shutil.copy(fixtures / "fingered_scales.txt", scores / "031-1_fingering.txt")
    for flag, priced in (("--successions", True), ("--no-successions", False)):
        out = tmp_path / f"learned{flag}.toml"
        result = runner.invoke(main, ["fit", str(scores), "-o", str(out), "--windows", "4", "--validation", "0",
                                      "--jobs", "1", flag])
        assert result.exit_code == 0, result.output + result.stderr
        prices = load_params(out).succession_prices
        assert bool(prices) is priced and min(prices.values(), default=0.0) >= 0.0


def test_fit_counts_chord_and_skip_prices_unless_told_not_to(runner, fixtures, tmp_path):
    scores = tmp_path / "scores"
    scores.mkdir()
    shutil.copy(fixtures / "fingered_chords.txt", scores / "031-1_fingering.txt")
    shutil.copy(fixtures / "fingered_scales.txt", scores / "032-1_fingering.txt")
    for flag, priced in (("--counted", True), ("--no-counted", False)):
        out = tmp_path / f"learned{flag}.toml"
        result = runner.invoke(main, ["fit", str(scores), "-o", str(out), "--windows", "2", "--validation", "0",
                                      "--jobs", "1", "--no-successions", flag])
        assert result.exit_code == 0, result.output + result.stderr
        learned = load_params(out)
        assert bool(learned.chord_prices) is priced and bool(learned.skip_prices) is priced
        if priced:  # the left hand played 14 on an octave once, 15 twice: 14 costs more than 15, which is free
            assert learned.chord_prices["14 chord 12 left"] > learned.chord_prices.get("15 chord 12 left", 0.0) == 0.0
