"""The one-line progress display: it says why the first onsets are slow when the kernels compile."""

from pianofinger.cli import _common
from pianofinger.evaluator import evaluate_fingering
from pianofinger.evaluator.powell import compiled_on_disk
from pianofinger.touches import Hand, Touch


def shown(capsys) -> list[str]:
    return capsys.readouterr().err.split("\r")[1:]


def test_the_first_onsets_say_the_kernels_are_compiling_until_they_are(monkeypatch, capsys):
    compiled = []
    monkeypatch.setattr(_common, "_kernels_on_disk", lambda: False)
    monkeypatch.setattr(_common, "_kernels_compiled", lambda: bool(compiled))
    progress = _common.Progress("piece.musicxml", enabled=True)
    progress(Hand.RIGHT, 0, 40)
    progress(Hand.RIGHT, 1, 40)
    compiled.append(True)
    progress(Hand.RIGHT, 2, 40)
    first, second, third = shown(capsys)
    assert "compiling the hand model's kernels" in first and "compiling" in second
    assert third.rstrip() == "piece.musicxml: right hand 2/40 onsets"
    assert len(third) == len(second)  # padded over the longer line before


def test_no_compiling_notice_when_the_kernels_are_on_disk(monkeypatch, capsys):
    monkeypatch.setattr(_common, "_kernels_on_disk", lambda: True)
    progress = _common.Progress("piece.musicxml", enabled=True)
    progress(Hand.LEFT, 0, 10)
    assert shown(capsys) == ["piece.musicxml: left hand 0/10 onsets"]


def test_once_a_pose_is_solved_the_kernels_are_on_disk():
    touches = [Touch(0, 60, 0.0, 0.5, 0.6, 0.5, Hand.RIGHT), Touch(1, 62, 0.5, 1.0, 0.6, 0.5, Hand.RIGHT)]
    assert evaluate_fingering(touches, [1, 2]).feasible
    assert compiled_on_disk()
