"""The hands in 3D (pianofinger.animation): keys pressed by the right fingers, frames, writers, snapshots.

Assertions are on the artists and on frame counts; pictures are compared only to tell two apart.
"""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import functools
import io

import numpy as np
import pytest

from pianofinger import Hand, Touch
from pianofinger.errors import MissingDependencyError
from pianofinger.evaluator import evaluate_fingering
from pianofinger.evaluator.states import STATE_NAMES
from pianofinger.keyboard import BLACK_KEY_HEIGHT, key_dip
from pianofinger.touches import check_touches

SOUND = STATE_NAMES.index("sound-generate")
#: Kim's piece A, right hand, (14)(25)(14)(25); 0.8 s of music.
CHOPIN = [(53, 61), (54, 62), (55, 63), (56, 64)]
CHOPIN_FINGERS = [1, 4, 2, 5, 1, 4, 2, 5]


@functools.cache
def motion(fps: float = 10.0, hand: Hand = Hand.RIGHT):
    if hand is Hand.RIGHT:
        touches = check_touches([Touch(0, p, 0.2 * i, 0.2 * (i + 1), 0.6, 1.0, Hand.RIGHT)
                                 for i, pair in enumerate(CHOPIN) for p in pair])
        return evaluate_fingering(touches, CHOPIN_FINGERS, motion_fps=fps).motion
    touches = check_touches([Touch(0, p, 0.25 * i, 0.25 * (i + 1), 0.6, 0.5, Hand.LEFT)
                             for i, p in enumerate((48, 52, 55))])
    return evaluate_fingering(touches, [5, 3, 1], motion_fps=fps).motion


def both(fps: float = 10.0) -> dict:
    return {Hand.RIGHT: motion(fps), Hand.LEFT: motion(fps, Hand.LEFT)}


def scene(motions=None, **kwargs):
    from pianofinger.animation import HandsScene

    return HandsScene(motions or {Hand.RIGHT: motion()}, [(32, 0.0)], "piece A", width=5.0, dpi=50, **kwargs)


def pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=int)


# -- frames ------------------------------------------------------------------------------------


@pytest.mark.parametrize("fps", [5.0, 12.0, 30.0])
def test_an_n_second_passage_at_f_fps_has_about_n_times_f_frames(fps):
    from pianofinger.animation import frame_times

    m = motion()
    times = frame_times({Hand.RIGHT: m}, fps)
    span = m.times[-1] - m.times[0]  # the music (0.8 s) and the margins before and after it
    assert span == pytest.approx(0.8 + 0.2 + 0.14, abs=0.1)
    assert abs(len(times) - span * fps) <= 1
    assert times[0] == m.times[0] and times[-1] <= m.times[-1] + 1e-9
    np.testing.assert_allclose(np.diff(times), 1.0 / fps)


def test_two_hands_share_one_timeline():
    from pianofinger.animation import frame_times

    times = frame_times(both(), 10.0)
    assert times[0] == pytest.approx(min(m.times[0] for m in both().values()))
    assert times[-1] == pytest.approx(max(m.times[-1] for m in both().values()), abs=0.1)


# -- the scene ---------------------------------------------------------------------------------


def test_keys_go_down_under_the_fingers_that_hold_them():
    from pianofinger.animation import key_depressions

    m = motion()
    for i, t in enumerate(m.times):
        down = key_depressions(m, i)
        held = {tc["pitch"] for tc in m.touches for f in range(5)
                if m.states[i, f] == SOUND and tc["finger"] == f + 1 and tc["start"] <= t < tc["end"] + 0.05}
        assert held <= set(down)
        for pitch in held:
            assert down[pitch] == pytest.approx(key_dip(pitch), abs=1.5e-3)  # at the bottom of its travel
        assert all(0.0 <= d <= key_dip(p) for p, d in down.items())
    first = int(np.argmin(abs(m.times - 0.1)))  # F3 and Db4 sound
    assert set(key_depressions(m, first)) == {53, 61}
    assert key_depressions(m, 0) == {}  # before anything is played


def test_the_scene_shows_the_pressed_keys_down():
    s = scene()
    s.show(0.1)  # F3 (thumb) and Db4 (ring) sound
    assert set(s.pressed) == {53, 61}
    assert s.key_top(53) == pytest.approx(-key_dip(53), abs=1.5e-3)
    assert s.key_top(61) == pytest.approx(BLACK_KEY_HEIGHT - key_dip(61), abs=1.5e-3)
    assert s.key_top(55) == 0.0 and s.key_top(63) == BLACK_KEY_HEIGHT
    s.show(0.5)  # G3 and Eb4
    assert set(s.pressed) == {55, 63} and s.key_top(53) == 0.0
    s.show(-0.1)
    assert s.pressed == {}


def test_artists_are_reused_from_frame_to_frame():
    s = scene(both())
    before = (list(s.axes.lines), list(s.axes.collections), list(s.figure.texts))
    for t in (0.0, 0.1, 0.35, 0.6, 0.9):
        s.show(t)
    after = (list(s.axes.lines), list(s.axes.collections), list(s.figure.texts))
    assert all(len(a) == len(b) and all(x is y for x, y in zip(a, b, strict=True))
               for a, b in zip(before, after, strict=True))
    # per hand: 5 digits, 5 metacarpals, 5 fingertips
    assert len(s.axes.lines) == 2 * 15


def test_digits_are_chains_from_the_wrist_to_the_tip_and_tips_take_the_state_colour():
    from matplotlib.colors import to_hex

    from pianofinger.plotting import STATE_COLORS

    m = motion()
    s = scene()
    t = 0.1
    s.show(t)
    i = int(round((t - m.times[0]) * m.fps))
    for d in range(5):
        x, y, z = s._digits[Hand.RIGHT][d].get_data_3d()
        np.testing.assert_allclose(np.column_stack([x, y, z]), m.points[i, d])
        bx, by, bz = s._bones[Hand.RIGHT][d].get_data_3d()
        np.testing.assert_allclose([bx[0], by[0], bz[0]], m.wrist[i, :3])
        np.testing.assert_allclose([bx[1], by[1], bz[1]], m.points[i, d, 0])
        tip = s._tips[Hand.RIGHT][d]
        assert to_hex(tip.get_markerfacecolor()) == to_hex(STATE_COLORS[STATE_NAMES[m.states[i, d]]])
    assert s.readout == "t =   0.10 s   measure 32"


def test_the_view_is_from_the_players_side_above_cropped_to_the_hands():
    from pianofinger.keyboard import key_center_x

    s = scene()
    assert 25 <= s.axes.elev <= 50
    assert -120 < s.axes.azim < -60  # the viewer on the side of negative y, the player's
    x0, x1 = s.axes.get_xlim()
    assert x0 < key_center_x(53) and key_center_x(64) < x1
    assert x1 - x0 < 0.5  # a few keys either side, not the whole keyboard (1.22 m)
    assert {53, 61, 64} <= set(s.pitches.tolist()) and 21 not in s.pitches


def test_snapshots_at_two_instants_where_the_fingers_moved_differ(tmp_path):
    from PIL import Image

    from pianofinger.animation import snapshot

    m = motion()
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    snapshot({Hand.RIGHT: m}, 0.1, a, dpi=40, width=5.0)
    snapshot({Hand.RIGHT: m}, 0.5, b, dpi=40, width=5.0)
    first, second = (np.asarray(Image.open(p).convert("RGB"), dtype=int) for p in (a, b))
    assert first.shape == second.shape
    assert (np.abs(first - second).sum(axis=2) > 60).mean() > 0.005  # the hand and the keys moved
    s = scene()
    s.show(0.1)
    again = pixels(s.png())
    s.show(0.1)
    assert np.array_equal(again, pixels(s.png()))  # the same instant draws the same picture


# -- writers -----------------------------------------------------------------------------------


def test_gif_has_one_frame_per_time_and_reports_progress(tmp_path):
    from PIL import Image

    from pianofinger.animation import frame_times, render

    calls = []
    path = tmp_path / "hands.gif"
    frames = render(both(5.0), path, fps=5.0, dpi=40, width=5.0, progress=lambda done, total: calls.append(
        (done, total)))
    assert frames == len(frame_times(both(5.0), 5.0))
    assert calls == [(k, frames) for k in range(1, frames + 1)]
    with Image.open(path) as gif:
        assert gif.n_frames == frames
        assert gif.info["loop"] == 0
        durations = []
        for k in range(gif.n_frames):
            gif.seek(k)
            durations.append(gif.info["duration"])
    assert sum(durations) == pytest.approx(1000.0 * frames / 5.0, abs=10)
    assert [p.name for p in tmp_path.iterdir()] == ["hands.gif"]


def test_html_player_is_self_contained(tmp_path):
    from pianofinger.animation import render

    path = tmp_path / "hands.html"
    frames = render({Hand.RIGHT: motion(5.0)}, path, fps=5.0, dpi=30, width=4.0)
    text = path.read_text(encoding="utf-8")
    assert text.count("data:image/png;base64") == frames
    assert "<script" in text and "_frames" not in os.listdir(tmp_path)


def test_mp4_needs_ffmpeg(tmp_path, monkeypatch):
    from pianofinger import animation

    monkeypatch.setattr(animation, "find_ffmpeg", lambda: None)
    with pytest.raises(MissingDependencyError, match="ffmpeg"):
        animation.render({Hand.RIGHT: motion(5.0)}, tmp_path / "hands.mp4", fps=5.0)
    assert list(tmp_path.iterdir()) == []


def test_mp4_when_ffmpeg_is_there(tmp_path):
    from pianofinger import animation

    if animation.find_ffmpeg() is None:
        pytest.skip("no ffmpeg (system or imageio-ffmpeg)")
    path = tmp_path / "hands.mp4"
    animation.render({Hand.RIGHT: motion(5.0)}, path, fps=5.0, dpi=40, width=5.0)
    assert path.read_bytes()[4:8] == b"ftyp"


def test_unknown_suffix():
    from pianofinger.animation import render

    with pytest.raises(ValueError, match=r"\.mp4, \.gif, \.html"):
        render({Hand.RIGHT: motion()}, "hands.avi")
