"""The fingertip-height plot (pianofinger.plotting) and what it draws from (pianofinger.drawing).

Assertions are on the artists (lines, colours, labels), never on pixels.
"""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import functools
from collections import Counter
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from pianofinger import FingeringError, Hand, NoFingeringError, ScoreError, Touch, load_piece
from pianofinger.drawing import (
    GIVEN,
    PRINTED,
    SEARCHED,
    choose_fingers,
    measure_at,
    measure_starts,
    parse_measures,
    prepare,
    restrict_to_measures,
)
from pianofinger.evaluator import evaluate_fingering
from pianofinger.evaluator.states import STATE_NAMES
from pianofinger.touches import check_touches

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"
#: Kim's piece A, right hand: (F3,Db4) (F#3,D4) (G3,Eb4) (G#3,E4), legato, 0.2 s each, fingered (14)(25)(14)(25).
CHOPIN = [(53, 61), (54, 62), (55, 63), (56, 64)]
CHOPIN_FINGERS = [1, 4, 2, 5, 1, 4, 2, 5]


def chopin_touches():
    return check_touches([Touch(0, p, 0.2 * i, 0.2 * (i + 1), 0.6, 1.0, Hand.RIGHT)
                          for i, pair in enumerate(CHOPIN) for p in pair])


@functools.cache
def motions(fps: float = 30.0) -> dict:
    """The right hand playing piece A, the left hand a short line under it."""
    right = evaluate_fingering(chopin_touches(), CHOPIN_FINGERS, motion_fps=fps).motion
    left_touches = check_touches([Touch(0, p, 0.25 * i, 0.25 * (i + 1), 0.6, 0.5, Hand.LEFT)
                                  for i, p in enumerate((48, 52, 55))])
    left = evaluate_fingering(left_touches, [5, 3, 1], motion_fps=fps).motion
    return {Hand.RIGHT: right, Hand.LEFT: left}


def figure(hands=(Hand.RIGHT, Hand.LEFT), measures=((32, 0.0), (33, 0.4))):
    from pianofinger.plotting import plot_fingertip_heights

    return plot_fingertip_heights({h: motions()[h] for h in hands}, list(measures), "piece A")


def finger_lines(fig) -> dict:
    from matplotlib.collections import LineCollection

    return {c.get_gid(): c for ax in fig.axes for c in ax.collections
            if isinstance(c, LineCollection) and (c.get_gid() or "").count("-finger-")}


# -- the figure ----------------------------------------------------------------------------------


def test_one_line_per_finger_per_hand():
    lines = finger_lines(figure())
    assert sorted(lines) == sorted(f"{h}-finger-{f}" for h in ("right", "left") for f in range(1, 6))
    fig = figure(hands=(Hand.LEFT,))
    assert sorted(finger_lines(fig)) == [f"left-finger-{f}" for f in range(1, 6)]
    assert len(fig.axes) == 5


def test_each_line_follows_its_fingertip_in_mm_against_seconds():
    lines = finger_lines(figure())
    for hand, motion in motions().items():
        for finger in range(1, 6):
            segments = np.asarray(lines[f"{hand.value}-finger-{finger}"].get_segments())
            assert segments.shape == (len(motion.times) - 1, 2, 2)
            np.testing.assert_allclose(segments[:, 0, 0], motion.times[:-1])
            np.testing.assert_allclose(segments[:, 0, 1], motion.tips[:-1, finger - 1, 2] * 1000.0)


def test_state_colours_are_in_proportion_to_the_states():
    from matplotlib.colors import to_hex

    from pianofinger.plotting import STATE_COLORS

    lines = finger_lines(figure())
    seen = set()
    for hand, motion in motions().items():
        for finger in range(1, 6):
            colours = Counter(to_hex(c) for c in lines[f"{hand.value}-finger-{finger}"].get_colors())
            states = Counter(to_hex(STATE_COLORS[STATE_NAMES[s]]) for s in motion.states[:-1, finger - 1])
            assert colours == states
            seen |= set(colours)
    # the paper's four colours: idle green, prefly/postfly red, push/pull cyan, sound-generate blue
    assert seen == {to_hex(c) for c in STATE_COLORS.values()}
    assert len(seen) == 4


def test_the_state_colours_are_the_papers():
    from matplotlib.colors import to_rgb

    from pianofinger.plotting import STATE_COLORS

    def dominant(name):
        return "rgb"[int(np.argmax(to_rgb(STATE_COLORS[name])))]

    assert dominant("idle") == "g" and dominant("prefly") == "r" and dominant("sound-generate") == "b"
    r, g, b = to_rgb(STATE_COLORS["push"])
    assert g > 0.5 and b > 0.5 and r < 0.3  # cyan
    assert STATE_COLORS["prefly"] == STATE_COLORS["postfly"] and STATE_COLORS["push"] == STATE_COLORS["pull"]


def test_measure_lines_in_every_row():
    fig = figure()
    for ax in fig.axes:
        lines = [line for line in ax.get_lines() if line.get_gid() == "measure"]
        assert [line.get_xdata()[0] for line in lines] == [0.0, 0.4]
        assert all(line.get_linestyle() == "--" for line in lines)
    labels = [t.get_text() for ax in fig.axes for t in ax.texts if t.get_text().startswith("m. ")]
    assert labels == ["m. 32", "m. 33"] * 2  # above the top row of each hand


def test_touches_are_labelled_with_their_pitch_on_their_fingers_row():
    fig = figure()
    for hand, motion in motions().items():
        for ax in fig.axes:
            gids = {c.get_gid() for c in ax.collections}
            finger = next((int(g.rsplit("-", 1)[1]) for g in gids if g and g.startswith(f"{hand.value}-finger-")),
                          None)
            if finger is None:
                continue
            labels = [(t.get_text(), t.xy[0]) for t in ax.texts if t.get_gid() == "touch"]
            expected = [(_name(t["pitch"]), t["start"]) for t in motion.touches if t["finger"] == finger]
            assert sorted(labels) == sorted(expected)
    names = [t.get_text() for ax in fig.axes for t in ax.texts if t.get_gid() == "touch"]
    assert sorted(names) == sorted(["F3", "C#4", "F#3", "D4", "G3", "D#4", "G#3", "E4", "C3", "E3", "G3"])


def _name(pitch):
    from pianofinger import pitch_name

    return pitch_name(pitch)


def test_rows_are_labelled_axes_in_seconds_and_mm_right_hand_on_top_and_a_legend():
    fig = figure()
    rows = [ax.get_ylabel() for ax in fig.axes]
    assert rows == ["5 little", "4 ring", "3 middle", "2 index", "1 thumb",
                    "1 thumb", "2 index", "3 middle", "4 ring", "5 little"]  # fmt: skip
    assert [ax.get_xlabel() for ax in fig.axes].count("time (s)") == 2
    captions = [ax.get_title(loc="left") for ax in fig.axes if ax.get_title(loc="left")]
    assert captions[0].startswith("Right hand") and captions[1].startswith("Left hand")
    assert all("(mm)" in c for c in captions)
    fig.canvas.draw()
    assert fig.axes[0].get_window_extent().y0 > fig.axes[5].get_window_extent().y0
    (legend,) = fig.legends
    assert [t.get_text() for t in legend.get_texts()] == ["idle", "prefly / postfly", "push / pull",
                                                          "sound-generate"]
    lo, hi = fig.axes[0].get_xlim()
    assert lo == pytest.approx(min(m.times[0] for m in motions().values()))
    assert hi == pytest.approx(max(m.times[-1] for m in motions().values()))


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_save_figure_writes_the_format_of_the_suffix_atomically(tmp_path, suffix):
    from pianofinger.plotting import save_figure

    path = tmp_path / f"heights{suffix}"
    save_figure(figure(hands=(Hand.RIGHT,)), path)
    head = path.read_bytes()[:16]
    assert {".png": b"\x89PNG", ".svg": b"<?xml", ".pdf": b"%PDF"}[suffix] in head
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary file left
    umask = os.umask(0)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask  # as any new file, not mkstemp's 0600


# -- what is drawn: measures, fingering ---------------------------------------------------------


def test_parse_measures():
    assert parse_measures("3") == (3, 3)
    assert parse_measures("1-4") == (1, 4)
    assert parse_measures(" 2 - 5 ") == (2, 5)
    assert parse_measures("0-1") == (0, 1)
    for bad in ("", "a", "4-1", "1-", "-2", "1-2-3", "1.5"):
        with pytest.raises(ValueError):
            parse_measures(bad)


def test_measure_starts_are_the_first_touch_of_each_measure():
    piece = load_piece(FIXTURES / "bach_invention_opening.musicxml")
    assert measure_starts(piece) == [(1, 0.1875), (2, 3.0)]
    assert measure_starts(piece, (Hand.LEFT,)) == [(1, 1.6875), (2, 3.0)]
    assert measure_at([(1, 0.1875), (2, 3.0)], 0.0) == 1
    assert measure_at([(1, 0.1875), (2, 3.0)], 2.99) == 1
    assert measure_at([(1, 0.1875), (2, 3.0)], 3.0) == 2
    assert measure_at([], 1.0) is None


def test_restrict_to_measures():
    piece = load_piece(FIXTURES / "bach_invention_opening.musicxml")
    second = restrict_to_measures(piece, 2, 2)
    assert {t.measure for t in second.right + second.left} == {2}
    assert len(second.right) == 12 and [t.index for t in second.right] == list(range(12))
    assert second.right[0].start == 3.0  # times are kept
    assert restrict_to_measures(piece, 1, 2).right == piece.right
    with pytest.raises(ScoreError, match="no notes in measures 5-6 .*measures 1-2"):
        restrict_to_measures(piece, 5, 6)
    pig = replace(piece, right=tuple(replace(t, source=None) for t in piece.right),
                  left=tuple(replace(t, source=None) for t in piece.left))
    with pytest.raises(ScoreError, match="no measures"):
        restrict_to_measures(pig, 1, 1)


def _no_search(*args, **kwargs):
    raise AssertionError("find_fingering was called")


def test_the_fingering_comes_from_the_text_then_the_score_then_a_search(monkeypatch):
    piece = load_piece(FIXTURES / "bach_invention_opening.musicxml")
    monkeypatch.setattr("pianofinger.search.find_fingering", _no_search)
    given = "1 2 3 4 2 3 1 2 4 3 4 5 1 2 3 4 2 3 1 2 5 4 5"
    fingers, sources = choose_fingers(piece, (Hand.RIGHT,), given)
    assert fingers[Hand.RIGHT] == tuple(int(f) for f in given.split()) and sources == {Hand.RIGHT: GIVEN}
    printed = replace(piece, right=tuple(replace(t, finger=3) for t in piece.right))
    fingers, sources = choose_fingers(printed, (Hand.RIGHT,))
    assert fingers[Hand.RIGHT] == (3,) * 23 and sources == {Hand.RIGHT: PRINTED}
    with pytest.raises(AssertionError, match="find_fingering was called"):
        choose_fingers(printed, (Hand.RIGHT, Hand.LEFT))  # the left hand has no printed fingers
    monkeypatch.undo()
    two_part = load_piece(FIXTURES / "two_part_piano.musicxml")
    fingers, sources = choose_fingers(two_part, (Hand.RIGHT, Hand.LEFT))
    assert sources == {Hand.RIGHT: SEARCHED, Hand.LEFT: SEARCHED}
    assert len(fingers[Hand.RIGHT]) == 2 and len(fingers[Hand.LEFT]) == 1


def test_a_given_fingering_may_be_for_the_measures_drawn_or_the_whole_hand():
    piece = load_piece(FIXTURES / "bach_invention_opening.musicxml")
    whole = "1 2 3 4 2 3 1 2 4 3 4 5 1 2 3 4 2 3 1 2 5 4 5"
    second = restrict_to_measures(piece, 2, 2)
    expected = tuple(int(f) for f in whole.split()[11:])
    assert choose_fingers(second, (Hand.RIGHT,), whole, whole=piece)[0][Hand.RIGHT] == expected
    assert choose_fingers(second, (Hand.RIGHT,), " ".join(map(str, expected)), whole=piece)[0][Hand.RIGHT] == expected
    with pytest.raises(FingeringError, match="Expected 12 finger groups"):
        choose_fingers(second, (Hand.RIGHT,), "1 2 3", whole=piece)
    with pytest.raises(FingeringError):
        choose_fingers(second, (Hand.RIGHT,), "1 2 x")


def test_prepare_a_drawing_of_some_measures(monkeypatch):
    monkeypatch.setattr("pianofinger.search.find_fingering", _no_search)
    piece = load_piece(FIXTURES / "bach_invention_opening.musicxml")
    drawing = prepare(piece, (Hand.RIGHT,), measures=(2, 2), fingering="4 1 2 3 4 2 3 1 2 5 4 5", fps=20)
    assert list(drawing.motions) == [Hand.RIGHT]
    motion = drawing.motions[Hand.RIGHT]
    assert [t["pitch"] for t in motion.touches] == [t.pitch for t in piece.right if t.measure == 2]
    assert drawing.measures == ((2, 3.0),)
    assert drawing.title.endswith(", measure 2")
    assert drawing.sources == {Hand.RIGHT: GIVEN}
    begin, end = drawing.span
    assert 2.5 < begin < 3.0 and 6.0 < end < 6.5
    with pytest.raises(ScoreError, match="left hand has no notes"):
        prepare(load_piece(FIXTURES / "c_major_scale_rh.musicxml"), (Hand.LEFT,))


def test_printed_fingers_the_hand_cannot_play_are_left_out_of_the_drawing(caplog):
    # C4-F5 (an eleventh) fingered 1-5, as the search fingers it for a large hand: the medium
    # hand draws the notes around it and says what it left out
    touches = check_touches([Touch(0, p, t, t + 0.4, 0.6, 0.5, Hand.RIGHT, finger=f)
                             for p, t, f in ((64, 0.0, 3), (60, 0.4, 1), (77, 0.4, 5), (62, 0.8, 2))])
    piece = replace(load_piece(FIXTURES / "c_major_scale_rh.musicxml"), right=touches, left=())
    with caplog.at_level("WARNING", logger="pianofinger"):
        drawing = prepare(piece, (Hand.RIGHT,), fps=20)
    assert [t["pitch"] for t in drawing.motions[Hand.RIGHT].touches] == [64, 62]
    assert drawing.fingers[Hand.RIGHT] == (3, 2)
    assert "2 notes the hand cannot play with their fingers are not drawn" in caplog.text
    with pytest.raises(NoFingeringError, match="span"):
        prepare(piece, (Hand.RIGHT,), fingering="3 15 2", fps=20)
