"""The Motion (pianofinger.evaluator.motion): the hand sampled at 60 fps while it plays three fixtures.

Every frame is checked against the plausibility goals of the reference sheet (section 7.2):
fingertips on their keys while the notes sound (G1, G2), no interpenetration of fingertips
(G7), joint limits and the DIP coupling (G5, G6) and smooth joints (G9).
"""

from __future__ import annotations

import functools
import json
import re
from pathlib import Path

import numpy as np
import pytest

from pianofinger import keyboard as kb
from pianofinger import load_piece
from pianofinger.evaluator import evaluate_fingering, fingers_from_groups
from pianofinger.evaluator.kinematics import wrist_rotation
from pianofinger.evaluator.params import DEFAULT_PARAMS
from pianofinger.evaluator.pose import PoseSolver
from pianofinger.evaluator.states import SOUND, STATE_NAMES
from pianofinger.hand import hand_model
from pianofinger.touches import Hand, Touch, check_touches

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "fixtures"
FPS = 60
MODEL = hand_model("M")

#: fixture, hand, fingers per onset group (low to high pitch)
PASSAGES = {
    "scale": ("c_major_scale_rh.musicxml", Hand.RIGHT, [1, 2, 3, 1, 2, 3, 4, 5, 4, 3, 2, 1, 3, 2, 1]),
    "bach_rh": (
        "bach_invention_opening.musicxml",
        Hand.RIGHT,
        [1, 2, 3, 4, 2, 3, 1, 2, 4, 3, 4, 5, 1, 2, 3, 4, 2, 3, 1, 2, 5, 4, 5],
    ),
    "bach_lh": ("bach_invention_opening.musicxml", Hand.LEFT, [5, 4, 3, 2, 4, 3, 5, 1, 5, 5, 4, 3, 2, 4, 3, 5]),
    "chords": ("chord_progression.musicxml", Hand.RIGHT, [(1, 3, 5), (1, 3, 5), (1, 2, 5), (1, 3, 5)]),
}

#: Distance (m) two fingertip points must keep.  The point is the end of the distal phalanx;
#: the finger is about 14-16 mm broad at the pad but rounds off to the nail's end, about 5 mm
#: in radius there, so two tips whose end points come within 10 mm would overlap.
TIP_DIAMETER = 0.010
#: Reference sheet G9: at most 15 degrees per frame at 60 fps for any finger joint.
MAX_JOINT_STEP = np.radians(15.0)
#: Our bound for the wrist's turn per frame (the same 15 degrees) and its translation per frame.
MAX_WRIST_TURN = np.radians(15.0)
MAX_WRIST_SHIFT = 0.015
#: Reference sheet G9's placeholder for the wrist: 40 mm per frame (2.4 m/s) at 60 fps.
G9_WRIST_SHIFT = 0.040


@functools.cache
def played(name: str):
    """(touches, Evaluation with its Motion at 60 fps) for one of PASSAGES."""
    path, hand, groups = PASSAGES[name]
    touches = load_piece(FIXTURES / path).touches(hand)
    groups = [g if isinstance(g, tuple) else (g,) for g in groups]
    evaluation = evaluate_fingering(touches, fingers_from_groups(touches, groups), motion_fps=FPS)
    assert evaluation.feasible, evaluation.reason
    return touches, evaluation


def motion(name):
    return played(name)[1].motion


def all_joints(m) -> np.ndarray:
    """Every joint angle of every frame, (n, 21) rad: thumb 5, then 4 per finger."""
    return np.array([np.concatenate(m.joints(i)) for i in range(len(m.times))])


JOINT_SLICES = [slice(0, 5), slice(5, 9), slice(9, 13), slice(13, 17), slice(17, 21)]


def sounding_pitch(m, frame: int, digit: int) -> int:
    """The key a finger holds down at a frame: its latest touch begun by then."""
    t = m.times[frame]
    started = [x for x in m.touches if x["finger"] == digit + 1 and x["start"] <= t + 1e-9]
    return max(started, key=lambda x: x["start"])["pitch"]


names = pytest.mark.parametrize("name", list(PASSAGES))


def test_fixtures_hold_the_passages():
    scale = load_piece(FIXTURES / "c_major_scale_rh.musicxml")
    assert [t.pitch for t in scale.right] == [60, 62, 64, 65, 67, 69, 71, 72, 71, 69, 67, 65, 64, 62, 60]
    assert {t.liaison for t in scale.right[:-1]} == {1.0} and scale.right[-1].end == pytest.approx(4.0)
    assert all(t.duration == pytest.approx(0.25) for t in scale.right[:-1]) and not scale.left
    bach = load_piece(FIXTURES / "bach_invention_opening.musicxml")
    assert [t.pitch for t in bach.right[:11]] == [60, 62, 64, 65, 62, 64, 60, 67, 72, 71, 72]
    assert bach.right[0].start == pytest.approx(0.1875)  # after a sixteenth rest at quarter = 80
    assert [t.pitch for t in bach.left[:9]] == [48, 50, 52, 53, 50, 52, 48, 55, 43]
    chords = load_piece(FIXTURES / "chord_progression.musicxml")
    assert [tuple(t.pitch for t in chords.right if t.group == g) for g in range(4)] == [
        (60, 64, 67), (60, 65, 69), (59, 62, 67), (60, 64, 67)
    ]


@names
def test_sounding_fingertip_is_on_its_key_top_and_at_key_bottom(name):
    m = motion(name)
    tips = m.tips
    checked = 0
    worst_z = 0.0
    for frame, digit in zip(*np.nonzero(m.states == SOUND), strict=True):
        pitch = sounding_pitch(m, frame, digit)
        x, y, z = tips[frame, digit]
        assert kb.point_on_key_top(pitch, x, y, inset=0.001), (name, m.times[frame], digit + 1, pitch, x, y)
        worst_z = max(worst_z, abs(z - kb.key_top_z(pitch, 1.0)))
        checked += 1
    assert checked > 0.2 * len(m.times)
    assert worst_z <= 0.001, f"{name}: a sounding fingertip is {worst_z * 1000:.3f} mm off the key bottom"


@names
def test_every_touch_sounds(name):
    m = motion(name)
    for touch in m.touches:
        digit = touch["finger"] - 1
        frames = np.flatnonzero((m.times >= touch["start"]) & (m.times < touch["end"]))
        assert np.any(m.states[frames, digit] == SOUND), touch


@names
def test_fingertips_never_interpenetrate(name):
    tips = motion(name).tips
    pairs = [(a, b) for a in range(5) for b in range(a + 1, 5)]
    closest = min(np.linalg.norm(tips[:, a] - tips[:, b], axis=1).min() for a, b in pairs)
    assert closest >= TIP_DIAMETER, f"{name}: fingertips {closest * 1000:.1f} mm apart"


@names
def test_joint_limits_and_dip_coupling_hold_on_every_frame(name):
    m = motion(name)
    lower, upper = MODEL.limits[:, :, 0], MODEL.limits[:, :, 1]
    tolerance = np.radians(0.5)  # G5
    assert np.all(m.postures >= lower - tolerance) and np.all(m.postures <= upper + tolerance)
    for digit in range(1, 5):
        proximal, middle, distal = (m.points[:, digit, k + 1] - m.points[:, digit, k] for k in range(3))

        def angle(u, v):
            cos = np.sum(u * v, axis=1) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
            return np.arccos(np.clip(cos, -1.0, 1.0))

        deviation = angle(middle, distal) - 2.0 / 3.0 * angle(proximal, middle)
        assert np.degrees(np.abs(deviation)).max() < 0.5  # G6


def worst_steps(steps_of) -> tuple[float, str]:
    """The largest per-frame step (rad or m) over all passages, and a line per passage."""
    lines, worst = [], 0.0
    for name in PASSAGES:
        m = motion(name)
        steps = steps_of(m)
        frame = int(np.unravel_index(steps.argmax(), steps.shape)[0]) if steps.size else 0
        value = float(steps.max()) if steps.size else 0.0
        worst = max(worst, value)
        lines.append(f"{name}: {value:.4f} at t = {m.times[frame]:.3f} s, states "
                     f"{[STATE_NAMES[s] for s in m.states[frame]]} -> {[STATE_NAMES[s] for s in m.states[frame + 1]]}")
    return worst, "\n".join(lines)


def angle_steps(m) -> np.ndarray:
    """Per-frame change of the 21 finger joints and the wrist's 3 angles (rad), (n - 1, 24)."""
    return np.abs(np.diff(np.concatenate([all_joints(m), m.wrist[:, 3:]], axis=1), axis=0))


def held_steps(m) -> np.ndarray:
    """Per-frame change of the joints of each digit that holds its key in both frames (rad)."""
    steps = np.abs(np.diff(all_joints(m), axis=0))
    held = (m.states[:-1] == SOUND) & (m.states[1:] == SOUND)
    out = np.zeros_like(steps)
    for digit, joints in enumerate(JOINT_SLICES):
        out[:, joints] = np.where(held[:, digit, None], steps[:, joints], 0.0)
    return out


def wrist_shifts(m) -> np.ndarray:
    return np.linalg.norm(np.diff(m.wrist[:, :3], axis=0), axis=1)


def test_no_joint_moves_more_than_15_degrees_per_frame():
    worst, text = worst_steps(angle_steps)
    assert worst <= MAX_JOINT_STEP, f"largest step {np.degrees(worst):.1f} deg (values in rad):\n{text}"


def test_a_finger_holding_its_key_moves_at_most_15_degrees_per_frame():
    worst, text = worst_steps(held_steps)
    assert worst <= MAX_JOINT_STEP, f"largest step {np.degrees(worst):.1f} deg (values in rad):\n{text}"


@names
def test_wrist_turns_at_most_15_degrees_per_frame(name):
    turns = np.abs(np.diff(motion(name).wrist[:, 3:], axis=0))
    assert turns.max() <= MAX_WRIST_TURN, f"{name}: {np.degrees(turns.max()):.1f} deg"


def test_wrist_moves_at_most_15_mm_per_frame():
    worst, text = worst_steps(wrist_shifts)
    assert worst <= MAX_WRIST_SHIFT, f"largest shift {worst * 1000:.1f} mm (values in m):\n{text}"


@names
def test_wrist_moves_within_the_reference_placeholder(name):
    shifts = wrist_shifts(motion(name))
    assert shifts.max() <= G9_WRIST_SHIFT, f"{name}: {shifts.max() * 1000:.1f} mm"


@names
def test_frames_are_evenly_spaced_and_cover_the_passage(name):
    m = motion(name)
    touches = played(name)[0]
    assert m.fps == FPS
    np.testing.assert_allclose(np.diff(m.times), 1.0 / FPS, atol=1e-9)
    assert m.times[0] < min(t.start for t in touches) and m.times[-1] > max(t.end for t in touches)
    n = len(m.times)
    assert m.wrist.shape == (n, 6) and m.postures.shape == (n, 5, 3) and m.points.shape == (n, 5, 4, 3)
    assert m.states.shape == (n, 5) and m.cost_rate.shape == (n,) and m.tips.shape == (n, 5, 3)
    assert np.all(np.isfinite(m.points)) and np.all(m.cost_rate >= 0)


@pytest.mark.parametrize("fps", [30, 60])
def test_an_n_second_passage_gives_about_n_times_fps_frames(fps):
    seconds = 2.0
    notes = [60, 64, 67, 72]
    touches = check_touches([Touch(0, p, 0.5 * i, 0.5 * (i + 1), 0.6, 0.5, Hand.RIGHT) for i, p in enumerate(notes)])
    m = evaluate_fingering(touches, [1, 2, 3, 5], motion_fps=fps).motion
    # the Motion adds the first flight, the last release and 0.1 s on each side
    assert seconds * fps <= len(m.times) <= (seconds + 0.5) * fps


def test_left_hand_motion_is_in_the_keyboard_frame():
    # The left hand's Motion is in true keyboard coordinates: its thumb lies on the treble side
    # of its little finger.  Its wrist pose places the mirrored model (docs/motion.md): the
    # points are wrist + R(azimuth, pitch, roll) p, with p the right-hand model's points in
    # its own frame reflected in x (so the left hand's own x runs toward its thumb).
    m = motion("bach_lh")
    assert m.hand is Hand.LEFT
    assert np.all(m.tips[:, 0, 0] > m.tips[:, 4, 0])
    mirror = np.diag([-1.0, 1.0, 1.0])
    solver_points = PoseSolver(MODEL, DEFAULT_PARAMS).hand_points
    for frame in range(0, len(m.times), 10):
        rotation = wrist_rotation(m.wrist[frame])
        local = (m.points[frame].reshape(-1, 3) - m.wrist[frame, :3]) @ rotation  # R^T (p - w), row-wise
        in_model = (local @ mirror).reshape(5, 4, 3)
        np.testing.assert_allclose(in_model, solver_points(np.zeros(6), m.postures[frame]), atol=1e-9)


def test_right_hand_motion_points_follow_from_wrist_and_postures():
    m = motion("scale")
    solver_points = PoseSolver(MODEL, DEFAULT_PARAMS).hand_points
    for frame in range(0, len(m.times), 10):
        np.testing.assert_allclose(m.points[frame], solver_points(m.wrist[frame], m.postures[frame]), atol=1e-12)


# --- the JSON document (docs/motion.md) ----------------------------------------------------------

MOTION_MD = (ROOT / "docs" / "motion.md").read_text(encoding="utf-8")


@pytest.mark.parametrize("name", ["scale", "bach_lh"])
def test_to_json_follows_the_documented_schema(name, tmp_path):
    m = motion(name)
    doc = m.to_json()
    text = json.dumps(doc, allow_nan=False)  # plain JSON, no NaN or infinities
    assert set(doc) == {"fps", "hand", "touches", "frames"}
    assert doc["fps"] == FPS and doc["hand"] == m.hand.value
    for touch in doc["touches"]:
        assert set(touch) == {"index", "pitch", "finger", "start", "end"}
        assert 21 <= touch["pitch"] <= 108 and touch["finger"] in range(1, 6) and touch["end"] > touch["start"]
    assert [t["index"] for t in doc["touches"]] == sorted(t.index for t in played(name)[0])
    assert len(doc["frames"]) == len(m.times)
    for i, frame in enumerate(doc["frames"]):
        assert set(frame) == {"t", "wrist", "joints", "tips", "states", "cost"}
        assert frame["t"] == pytest.approx(m.times[i], abs=1e-6)
        assert len(frame["wrist"]) == 6
        assert [len(j) for j in frame["joints"]] == [5, 4, 4, 4, 4]
        assert np.shape(frame["tips"]) == (5, 3)
        assert set(frame["states"]) <= {"idle", "prefly", "push", "sound-generate", "pull", "postfly"}
        assert len(frame["states"]) == 5
        assert frame["cost"] >= 0.0
    np.testing.assert_allclose([f["tips"] for f in doc["frames"]], m.tips, atol=1e-6)
    np.testing.assert_allclose([f["wrist"] for f in doc["frames"]], m.wrist, atol=1e-6)
    joints = doc["frames"][0]["joints"]
    q = m.postures[0]
    dip, ip, mcp_abd = MODEL.couplings
    np.testing.assert_allclose(joints[0], [q[0, 0], q[0, 1], mcp_abd * q[0, 0], q[0, 2], ip * q[0, 2]], atol=1e-6)
    np.testing.assert_allclose(joints[2], [q[2, 0], q[2, 1], q[2, 2], dip * q[2, 2]], atol=1e-6)
    path = tmp_path / "motion.json"
    m.write_json(path)
    assert json.loads(path.read_text(encoding="utf-8")) == json.loads(text)


def test_docs_name_every_key_and_state():
    keys = re.findall(r"^\| `(\w+)` \|", MOTION_MD, re.MULTILINE)
    assert {"fps", "hand", "touches", "frames", "index", "pitch", "finger", "start", "end", "t", "wrist",
            "joints", "tips", "states", "cost"} <= set(keys)
    for state in STATE_NAMES:
        assert f"`{state}`" in MOTION_MD, state
    for unit in ("m", "rad", "s"):
        assert re.search(rf"\b{unit}\b", MOTION_MD)
