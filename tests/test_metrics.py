"""The PIG metrics: hand-computed tiny cases, and the authors' published HMM results."""

from __future__ import annotations

from pathlib import Path

import pytest

from pianofinger.errors import ScoreError
from pianofinger.metrics import (
    SWITCH_COSTS,
    PigFingers,
    confusion,
    mean_rates,
    read_fingers,
    score_files,
    score_piece,
    signed_finger,
    viterbi_cost,
)

HEADER = "//Version: PianoFingering_v170101\n"

#: Two annotators A and B of six right-hand notes.  A explains notes 0-2 and misses 3-5; B
#: misses 0-1 and explains 2-5.  Both give note 2 finger 3, so changing from A to B between
#: notes 2 and 3 costs ``soft``; any other change costs ``hard`` (they disagree elsewhere).
EST = [1, 2, 3, 4, 5, 4]
A = [1, 2, 3, 3, 3, 3]
B = [2, 3, 3, 4, 5, 4]


def pig_file(path: Path, rows) -> Path:
    """A PIG file of (pitch, channel, finger column) rows, 0.5 s apart."""
    lines = [f"{i}\t{i / 2}\t{i / 2 + 0.5}\t{pitch}\t64\t80\t{channel}\t{finger}\n"
             for i, (pitch, channel, finger) in enumerate(rows)]
    path.write_text(HEADER + "".join(lines), encoding="utf-8")
    return path


def fingers(values, channels=None) -> PigFingers:
    """PigFingers of integer fingers (pitches all C4; channel from the sign unless given)."""
    channels = channels or [0 if v >= 0 else 1 for v in values]
    return PigFingers(Path("mem"), (60,) * len(values), tuple(channels), tuple(values), tuple(map(str, values)))


@pytest.mark.parametrize(("text", "finger"), [
    ("3", 3), ("-3", -3), ("3_1", 3), ("-2_-1", -2), ("-2_1", -2), ("4_", 4), ("2_4_5", 2),
    ("0", 0), ("x", 0), ("6", 0), ("", 0),
])  # fmt: skip
def test_signed_finger_takes_the_first_finger_of_a_substitution(text, finger):
    assert signed_finger(text) == finger


def test_staying_with_one_annotator_costs_its_mismatches():
    assert viterbi_cost(EST, [A], 0.0, 0.0) == (3.0, [0] * 6)
    assert viterbi_cost(EST, [B], 0.0, 0.0) == (2.0, [0] * 6)


def test_m_high_never_switches_and_takes_the_closest_annotator():
    assert viterbi_cost(EST, [A, B], *SWITCH_COSTS["high"]) == (2.0, [1] * 6)


def test_m_soft_switches_for_free():
    # A for the notes it explains, then B: no mismatch, and no switch costs anything
    assert viterbi_cost(EST, [A, B], *SWITCH_COSTS["soft"])[0] == 0.0


def test_m_rec_pays_one_for_a_switch_where_the_annotators_agreed():
    # B alone: 2 mismatches; A for notes 0-2 then B: 0 mismatches + soft (1)
    assert viterbi_cost(EST, [A, B], *SWITCH_COSTS["rec"]) == (1.0, [0, 0, 0, 1, 1, 1])


def test_a_switch_where_the_annotators_disagreed_costs_hard():
    # soft 5 makes the switch after note 2 dearer than staying with B; with hard 0.5 the
    # change after note 1 (where A gave 2 and B 3) is the cheapest: 0 mismatches + 0.5
    assert viterbi_cost(EST, [A, B], 5.0, 0.5) == (0.5, [0, 0, 1, 1, 1, 1])
    assert viterbi_cost(EST, [A, B], 5.0, 10.0)[0] == 2.0  # both dear: stay with B


def test_ties_keep_the_annotator_of_the_previous_note_then_the_first():
    # A alone (1 mismatch), B alone (1), or A then B with a soft switch after note 1 (0 + 1):
    # the same cost; the path ends with the first annotator and keeps it
    assert viterbi_cost([1, 2, 3], [[1, 2, 5], [5, 2, 3]], 1.0, 1e4) == (1.0, [0, 0, 0])
    assert viterbi_cost([5, 2, 3], [[1, 2, 5], [5, 2, 3]], 1.0, 1e4) == (0.0, [1, 1, 1])


def test_no_notes_cost_nothing():
    assert viterbi_cost([], [[], []], 1.0, 1e4) == (0.0, [])


def test_annotators_must_have_the_estimates_notes():
    with pytest.raises(ValueError, match="Expected annotators with 3 notes"):
        viterbi_cost([1, 2, 3], [[1, 2]], 0.0, 0.0)


def test_rates_of_one_hand_against_two_annotators():
    score = score_piece(fingers(EST), [fingers(A), fingers(B)])
    assert score.notes == 6 and score.annotators == 2
    assert score.rates["gen"] == pytest.approx((3 / 6 + 4 / 6) / 2)
    assert score.rates["high"] == pytest.approx(4 / 6)
    assert score.rates["soft"] == 1.0
    assert score.rates["rec"] == pytest.approx(5 / 6)
    assert score.hand_notes == {"right": 6, "left": 0}
    assert score.hand_rates["right"] == score.rates and score.hand_rates["left"] is None


@pytest.fixture
def two_hands(tmp_path):
    """An estimate and two annotators of four notes, two a hand.

    note  pitch  estimate  A            B
    0     C4     1         1            1
    1     C3     -5        -4           -5
    2     D4     2         2_1          3
    3     D3     -4        3 (right!)   -4

    Right hand (notes 0, 2): A's first fingers are the estimate's; B misses note 2.
    Left hand (notes 1, 3): B explains both; A misses both.
    """
    estimate = pig_file(tmp_path / "001-1_est.txt", [("C4", 0, 1), ("C3", 1, -5), ("D4", 0, 2), ("D3", 1, -4)])
    a = pig_file(tmp_path / "001-1.txt", [("C4", 0, 1), ("C3", 1, -4), ("D4", 0, "2_1"), ("D3", 0, 3)])
    b = pig_file(tmp_path / "001-2.txt", [("C4", 0, 1), ("C3", 1, -5), ("D4", 0, 3), ("D3", 1, -4)])
    return estimate, [a, b]


def test_each_hand_chooses_its_own_annotator(two_hands):
    score = score_files(*two_hands, name="001")
    assert score.name == "001" and score.notes == 4
    assert score.hand_notes == {"right": 2, "left": 2}
    # M_high: A for the right hand, B for the left; no mismatch at all.  One Viterbi over
    # both hands would have to keep one annotator for the piece: 3/4.
    for metric in ("high", "soft", "rec"):
        assert score.rates[metric] == 1.0
        assert score.hand_rates["right"][metric] == 1.0 and score.hand_rates["left"][metric] == 1.0


def test_m_gen_compares_whole_finger_columns(two_hands):
    score = score_files(*two_hands)
    # A matches note 0 only ("2" is not "2_1"), B notes 0, 1 and 3
    assert score.rates["gen"] == pytest.approx((1 / 4 + 3 / 4) / 2)
    assert score.hand_rates["right"]["gen"] == pytest.approx((1 / 2 + 1 / 2) / 2)
    assert score.hand_rates["left"]["gen"] == pytest.approx((0 / 2 + 2 / 2) / 2)


def test_the_hand_is_the_sign_of_the_estimated_finger(tmp_path):
    # the estimate puts note 1 (channel 0) in the left hand; note 2 has no finger and
    # goes by its channel (1, left); it matches nobody
    estimate = pig_file(tmp_path / "e.txt", [("C4", 0, 1), ("E4", 0, -2), ("C3", 1, 0)])
    truth = pig_file(tmp_path / "t.txt", [("C4", 0, 1), ("E4", 0, 2), ("C3", 1, -1)])
    score = score_files(estimate, [truth])
    assert score.hand_notes == {"right": 1, "left": 2}
    assert score.rates == {"gen": pytest.approx(1 / 3), "high": pytest.approx(1 / 3),
                           "soft": pytest.approx(1 / 3), "rec": pytest.approx(1 / 3)}
    assert score.hand_rates["left"]["high"] == 0.0


def test_an_unfingered_estimate_never_matches(tmp_path):
    estimate = pig_file(tmp_path / "e.txt", [("C4", 0, 0)])
    truth = pig_file(tmp_path / "t.txt", [("C4", 0, 0)])
    assert score_files(estimate, [truth]).rates == {"gen": 0.0, "high": 0.0, "soft": 0.0, "rec": 0.0}


def test_the_mean_over_pieces_is_the_plain_mean_of_their_rates():
    perfect = score_piece(fingers([1]), [fingers([1])])
    wrong = score_piece(fingers([1, 2, -3]), [fingers([2, 3, -4])])
    means = mean_rates([perfect, wrong])
    assert means["rates"] == {"gen": 0.5, "high": 0.5, "soft": 0.5, "rec": 0.5}  # pooled would be 1/4
    assert means["hand_rates"]["right"]["high"] == 0.5
    assert means["hand_rates"]["left"]["high"] == 0.0  # only the second piece has a left hand
    assert mean_rates([]) == {"rates": None, "hand_rates": {"right": None, "left": None}}


def test_files_of_other_notes_are_refused(tmp_path):
    estimate = pig_file(tmp_path / "e.txt", [("C4", 0, 1), ("D4", 0, 2)])
    shorter = pig_file(tmp_path / "short.txt", [("C4", 0, 1)])
    other = pig_file(tmp_path / "other.txt", [("C4", 0, 1), ("Eb4", 0, 2)])
    with pytest.raises(ScoreError, match=r"short\.txt: holds 1 notes, but .*e\.txt holds 2"):
        score_files(estimate, [shorter])
    with pytest.raises(ScoreError, match=r"other\.txt: note 1 \(in file order\) is MIDI 63, but MIDI 62"):
        score_files(estimate, [other])
    with pytest.raises(ScoreError, match="no annotator files"):
        score_files(estimate, [])


def test_enharmonic_spellings_align(tmp_path):
    estimate = pig_file(tmp_path / "e.txt", [("C#4", 0, 2)])
    truth = pig_file(tmp_path / "t.txt", [("Db4", 0, 2)])
    assert score_files(estimate, [truth]).rates["gen"] == 1.0


@pytest.mark.parametrize("text", ["", HEADER, HEADER + "0\t0\t1\tC4\t64\t80\t0\n0\t0\t1\n",
                                  HEADER + "0\t0\t1\tC4\t64\t80\t2\t1\n", HEADER + "0\t0\t1\tH4\t64\t80\t0\t1\n"])
def test_unreadable_files_are_score_errors(tmp_path, text):
    path = tmp_path / "bad.txt"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ScoreError, match="bad.txt"):
        read_fingers(path)


def test_a_missing_finger_column_names_no_finger(tmp_path):
    path = tmp_path / "p.txt"
    path.write_text(HEADER + "0\t0\t1\tC4\t64\t80\t0\n", encoding="utf-8")
    assert read_fingers(path).fingers == (0,) and read_fingers(path).columns == ("0",)


#: Published (Nakamura et al. 2020, Table 4) and, for FHMM3, the two-decimal values of the
#: data README: M_gen, M_high, M_soft, M_rec in % over pieces 001-030.
PUBLISHED = {
    "Result_FHMM1": ((61.7, 68.3, 82.8, 74.0), 1),
    "Result_FHMM2": ((64.3, 70.8, 85.3, 77.6), 1),
    "Result_FHMM3": ((64.48, 71.00, 85.49, 77.78), 2),
}


@pytest.mark.parametrize("method", sorted(PUBLISHED))
def test_the_published_hmm_results_are_reproduced(pig_folder, method):
    results = pig_folder.parent / "pig_baselines" / method
    if not results.is_dir():
        pytest.skip(f"{results} not found")
    annotators = pig_folder / "FingeringFiles"
    scores = [score_files(results / f"{piece:03d}-1_fingering.txt",
                          sorted(annotators.glob(f"{piece:03d}-*_fingering.txt")), f"{piece:03d}")
              for piece in range(1, 31)]
    expected, digits = PUBLISHED[method]
    means = mean_rates(scores)["rates"]
    assert tuple(round(100 * means[m], digits) for m in ("gen", "high", "soft", "rec")) == expected


def test_confusion_counts_each_note_once_per_annotator_by_the_annotators_hand():
    estimate = fingers([1, 2, -5, 3, 0])
    first = fingers([1, 3, -5, -1, 2])
    second = fingers([2, 2, -4, 3, 2])
    counts = confusion(estimate, [first, second])
    assert counts["right"].sum() + counts["left"].sum() == 10
    right, left = counts["right"], counts["left"]
    assert right[1, 1] == 1 and right[1, 2] == 1  # note 0: estimated 1, annotated 1 and 2
    assert right[2, 3] == 1 and right[2, 2] == 1
    assert left[5, 5] == 1 and left[5, 4] == 1
    assert left[0, 1] == 1  # note 3: the estimate's finger is of the other hand
    assert right[3, 3] == 1 and right[0, 2] == 2  # note 4 unfingered

