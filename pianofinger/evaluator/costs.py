"""The pose cost G of Kim's Sec. 4.1 as a declared table of terms, compiled and in plain numpy.

Each term is a continuous function of the hand's posture at one instant; G is
their weighted sum and the cost of a fingering is the time integral of the
minimised G.  ``term_kernel`` (numba) is what the pose optimiser calls;
``cost_terms`` is the readable numpy reference the tests compare it with.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from pianofinger.keyboard import BLACK_KEY_HEIGHT, BLACK_KEY_SETBACK

#: Scale of the reach term: IK errors are counted in millimetres.
_REACH_SCALE = 1e-3


@dataclass(frozen=True)
class CostTerm:
    """One term of G: its default weight, the unit of its raw value and what it measures."""

    index: int
    default_weight: float
    unit: str
    summary: str


#: The terms of G, in the order of the kernel's output vector.
COST_TERMS: dict[str, CostTerm] = {
    "thumb_crossing": CostTerm(
        0, 40.0, "m", "thumb passing under/over a playing finger: horizontal overlap of the tips (Kim 4.1.1, moderate)"
    ),
    "finger_crossing": CostTerm(
        1, 400.0, "m", "crossings among playing fingers 2-5: summed horizontal overlap of the tips (Kim 4.1.1, heavy)"
    ),
    "weak_finger": CostTerm(2, 1.0, "1", "use of the weak fingers 4 and 5 while they touch a key (Kim 4.1.1)"),
    "wrist_azimuth": CostTerm(3, 2.0, "1", "sin^2 of the wrist azimuth: the hand square to the keyboard (Kim 4.1.2)"),
    "tip_orientation": CostTerm(
        4, 1.0, "1", "sum of w_f sin^2(phi_f) over touching fingers: distal phalanx off the vertical (Kim 4.1.3)"
    ),
    "tip_collision": CostTerm(
        5, 3.0, "1", "potential (1 - d/d0)^2 between fingertips closer than d0 (Kim 4.1.4)"
    ),
    "key_collision": CostTerm(
        6, 3.0, "1", "potential (1 - h/h0)^2 of idle fingertips lower than h0 above the keys (Kim 4.1.4)"
    ),
    "posture": CostTerm(
        7, 0.5, "rad^2", "squared distance of joints and wrist tilt from a relaxed curved hand (ours, see docs)"
    ),
    "reach": CostTerm(
        8, 10000.0, "mm^2", "squared IK error of fingertips in push or sound-generate; zero when feasible (ours)"
    ),
    "path": CostTerm(
        9, 0.5, "mm^2", "squared IK error of fingertips in prefly, pull or postfly: leaving the path early (ours)"
    ),
    "legato_break": CostTerm(
        10, 100.0, "s", "liaison x time a single note is cut short so the same finger can play the next one (ours)"
    ),
    "hand_motion": CostTerm(
        11, 100.0, "m^2/s", "integral of the squared wrist speed (rotations at a 5 cm lever) between instants (ours)"
    ),
    "succession": CostTerm(
        12, 1.0, "1", "learned price of each finger succession between consecutive single notes (ours; 0 in Kim's)"
    ),
    "chord_shape": CostTerm(
        13, 1.0, "1", "counted price of the fingers on each pair of neighbouring chord notes (ours; 0 in Kim's)"
    ),
    "skip_succession": CostTerm(
        14, 1.0, "1", "counted price of the fingers on two single notes with one between (ours; 0 in Kim's)"
    ),
    "range_position": CostTerm(
        15, 1.0, "1", "counted price of each note's finger by its place among the notes around it (ours; 0 in Kim's)"
    ),
    "chord_legato_break": CostTerm(
        16, 100.0, "s", "legato_break where the note cut short or the finger's next touch is in a chord (ours)"
    ),
}

#: Terms the pose kernel computes (the rest come from the touch plans, the path of the wrist, the
#: finger successions, the chord fingerings and the notes' places in their ranges).
N_POSE_TERMS = 10

TERM_NAMES = tuple(COST_TERMS)


def default_weights() -> np.ndarray:
    """Default weights of the terms, in kernel order."""
    return np.array([term.default_weight for term in COST_TERMS.values()])


@numba.njit(cache=True)
def _smoothstep(u):
    u = min(max(u, 0.0), 1.0)
    return u * u * (3.0 - 2.0 * u)


@numba.njit(cache=True)
def key_surface_height(y):
    """Height (m) of the keyboard surface an idle fingertip must clear, at distance y (m).

    0 over the front of the white keys and in front of them (the key slip, the
    rail before the keys, is about as high as the white key tops), the black-key
    top behind the setback, blended smoothly over 10 mm so the cost stays continuous.
    """
    return BLACK_KEY_HEIGHT * _smoothstep((y - (BLACK_KEY_SETBACK - 0.005)) / 0.01)


@numba.njit(cache=True)
def term_kernel(points, tip_dirs, touching, nonidle, hard, wrist, postures, neutral, residuals, orient_w, weak_w,
                tip_clear, key_clear):
    """Raw values of the pose terms (kernel order, the first N_POSE_TERMS) for one posture of the hand.

    Parameters: points (5, 4, 3) joint points, tip_dirs (5, 3) distal directions,
    touching / nonidle / hard (5,) masks (hard: must be on target), wrist (6,),
    postures and neutral (5, 3) rad, residuals (5,) IK errors in m, orient_w
    and weak_w (5,), clearances in m.
    """
    out = np.zeros(N_POSE_TERMS)
    tips = points[:, 3, :]
    # crossings count between fingers that are playing: idle ones move out of the way
    for j in range(1, 5):
        if nonidle[0] and nonidle[j]:
            out[0] += max(0.0, tips[0, 0] - tips[j, 0])
    for i in range(1, 5):
        for j in range(i + 1, 5):
            if nonidle[i] and nonidle[j]:
                out[1] += max(0.0, tips[i, 0] - tips[j, 0])
    for d in range(5):
        if touching[d]:
            out[2] += weak_w[d]
            down = -tip_dirs[d, 2]
            out[4] += orient_w[d] * (1.0 - down * down)
    out[3] = np.sin(wrist[3]) ** 2
    for i in range(5):
        for j in range(i + 1, 5):
            dist = np.sqrt((tips[i, 0] - tips[j, 0]) ** 2 + (tips[i, 1] - tips[j, 1]) ** 2 + (tips[i, 2] - tips[j, 2]) ** 2)
            if dist < tip_clear:
                out[5] += (1.0 - dist / tip_clear) ** 2
    for d in range(5):
        if not nonidle[d]:
            height = tips[d, 2] - key_surface_height(tips[d, 1])
            if height < key_clear:
                out[6] += (1.0 - height / key_clear) ** 2
    for d in range(5):
        for k in range(3):
            out[7] += (postures[d, k] - neutral[d, k]) ** 2
        if hard[d]:
            out[8] += (residuals[d] / _REACH_SCALE) ** 2
        else:
            out[9] += (residuals[d] / _REACH_SCALE) ** 2
    out[7] += wrist[4] ** 2 + wrist[5] ** 2
    return out


def cost_terms(points, tip_dirs, touching, nonidle, hard, wrist, postures, neutral, residuals, params) -> dict[str, float]:
    """Plain numpy reference of :func:`term_kernel`: raw pose-term values by name."""
    tips = np.asarray(points)[:, 3, :]
    x = tips[:, 0]
    touching = np.asarray(touching, dtype=bool)
    nonidle = np.asarray(nonidle, dtype=bool)
    upper = np.triu_indices(5, k=1)
    gaps = np.linalg.norm(tips[:, None, :] - tips[None, :, :], axis=2)[upper]
    sin2 = 1.0 - np.asarray(tip_dirs)[:, 2] ** 2
    y = tips[:, 1]
    surface = np.array([key_surface_height(v) for v in y])
    height = tips[:, 2] - surface
    key_pen = np.where(height < params.key_clearance, (1.0 - height / params.key_clearance) ** 2, 0.0)
    playing = nonidle[:, None] & nonidle[None, :]
    pair_cross = np.where(playing, np.maximum(0.0, x[:, None] - x[None, :]), 0.0)[upper]
    thumb_pairs = upper[0] == 0
    values = {
        "thumb_crossing": pair_cross[thumb_pairs].sum(),
        "finger_crossing": pair_cross[~thumb_pairs].sum(),
        "weak_finger": np.asarray(params.weak_finger_penalty)[touching].sum(),
        "wrist_azimuth": np.sin(wrist[3]) ** 2,
        "tip_orientation": (np.asarray(params.orientation_weights) * sin2)[touching].sum(),
        "tip_collision": (np.clip(1.0 - gaps / params.tip_clearance, 0.0, None) ** 2).sum(),
        "key_collision": key_pen[~nonidle].sum(),
        "posture": ((np.asarray(postures) - neutral) ** 2).sum() + wrist[4] ** 2 + wrist[5] ** 2,
        "reach": ((np.asarray(residuals) / _REACH_SCALE) ** 2)[np.asarray(hard, dtype=bool)].sum(),
        "path": ((np.asarray(residuals) / _REACH_SCALE) ** 2)[~np.asarray(hard, dtype=bool)].sum(),
    }
    return {name: float(v) for name, v in values.items()}
