"""The right hand as a kinematic tree: segments, palm layout, joint limits, couplings, sizes.

Frame of the hand (at the wrist joint centre): x toward the little finger,
y toward the fingertips, z out of the back of the hand; metres and radians.
The left hand is this model reflected in its y-z plane (see docs/conventions.md);
the evaluator plays it on the mirrored keyboard, so only the right hand is modelled.

Every digit has three effective degrees of freedom ``q = (lateral, flex_a, flex_b)``:

- fingers 2-5: MCP lateral deviation (positive toward the little finger), MCP
  flexion, PIP flexion; the DIP follows the PIP, ``DIP = (2/3) PIP``
  (Rijpkema & Girard 1991, cited by Kim).
- thumb: CMC abduction (positive away from the index, radially), CMC flexion,
  MCP flexion; two couplings tie the other two joints: ``IP = k_ip * MCP`` and
  ``MCP abduction = k_mcp_abd * CMC abduction``.  Our sources lack the
  coefficients (Lee & Kunii 1995 were not retrievable), so they are chosen
  here (:data:`THUMB_IP_COUPLING`, :data:`THUMB_MCP_ABDUCTION_COUPLING`) and
  can be changed per model.

Segment lengths are Buchholz, Armstrong & Goldstein (1992) ratios times the
hand length (wrist crease to middle fingertip).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from pianofinger.arithmetic import matrix_product

#: Buchholz et al. 1992 segment lengths as fractions of hand length, per digit
#: (thumb: metacarpal, proximal, distal; fingers: proximal, middle, distal).
#: The finger metacarpals (index .374, middle .373, ring .336, little .295) set the palm below.
SEGMENT_RATIOS = np.array(
    [
        [0.251, 0.196, 0.158],
        [0.265, 0.143, 0.097],
        [0.277, 0.170, 0.108],
        [0.259, 0.165, 0.107],
        [0.206, 0.117, 0.093],
    ]
)

#: Joint centres in the hand frame, fractions of hand length: thumb CMC, then the
#: MCP of fingers 2-5.  Finger MCPs lie at a common CMC line (y = 0.07) plus the
#: Buchholz metacarpal length; their x spacing gives a metacarpal-head breadth of
#: about 0.31 L between joint centres (85 mm hand breadth at L = 185 mm, CityU
#: tables, less the flesh).  The heads form the palm's distal transverse arch, its
#: apex at the index and middle metacarpals, the ring and little heads lower
#: (toward the palm, -z) as their carpometacarpal joints let them descend (Tucker &
#: Titley 2002); the drops, 0.02 L and 0.05 L (3.7 and 9.3 mm at L = 185 mm), are our
#: choice: they let the short little finger reach the plane of the other
#: fingertips with a curved finger.  Buchholz's regressions were not retrievable.
BASE_RATIOS = np.array(
    [
        [-0.100, 0.080, -0.060],
        [-0.110, 0.440, 0.0],
        [0.000, 0.443, 0.0],
        [0.105, 0.403, -0.020],
        [0.200, 0.356, -0.050],
    ]
)

#: Fixed orientation of each digit's first joint frame in the hand frame, as
#: (about z, about x, about y) in degrees, applied in that order.  Fingers fan
#: out slightly; the thumb metacarpal points forward, toward the radial side and
#: down toward the palm, rolled so that its flexion carries the tip under the palm.
BASE_ORIENTATION_DEG = np.array(
    [
        [40.0, -30.0, -50.0],
        [4.0, 0.0, 0.0],
        [0.0, 0.0, 0.0],
        [-4.0, 0.0, 0.0],
        [-8.0, 0.0, 0.0],
    ]
)

#: Hard joint limits of the effective DOFs (lateral, flex_a, flex_b) in degrees,
#: [digit, dof, (min, max)].  From the reference sheet's suggested ranges
#: (Eaton Hand / AAOS norms): MCP flexion -30..90 (we allow -20 hyperextension),
#: PIP 0..100 (so DIP = 2/3 PIP stays within 0..80), lateral index/little about
#: +-20, middle/ring +-15 (ring-little abduction reaches 32 deg, Chatzioglou 2024);
#: thumb CMC abduction 0..60 plus our neutral offset, CMC flexion -20..45, MCP -10..55.
JOINT_LIMITS_DEG = np.array(
    [
        [[-20.0, 60.0], [-20.0, 45.0], [-10.0, 55.0]],
        [[-20.0, 20.0], [-20.0, 90.0], [0.0, 100.0]],
        [[-15.0, 15.0], [-20.0, 90.0], [0.0, 100.0]],
        [[-15.0, 20.0], [-20.0, 90.0], [0.0, 100.0]],
        [[-20.0, 30.0], [-20.0, 90.0], [0.0, 100.0]],
    ]
)

#: The relaxed curl of each digit (lateral, flex_a, flex_b) in degrees, before it is
#: brought onto the plane of the fingertips (:attr:`HandModel.neutral`).  Our choice.
RELAXED_CURL_DEG = np.array(
    [[10.0, 10.0, 20.0], [0.0, 35.0, 45.0], [0.0, 35.0, 45.0], [0.0, 35.0, 45.0], [0.0, 35.0, 45.0]]
)

#: DIP flexion per unit of PIP flexion (Rijpkema & Girard 1991).
DIP_PIP_COUPLING = 2.0 / 3.0
#: Thumb IP flexion per unit of MCP flexion (chosen; no source retrieved).
THUMB_IP_COUPLING = 0.8
#: Thumb MCP abduction per unit of CMC abduction (chosen; no source retrieved).
THUMB_MCP_ABDUCTION_COUPLING = 0.2

#: Hand length in metres of the presets: brackets the adult female (173 mm) and
#: male (193 mm) means; see the reference sheet section 2.2.
HAND_LENGTH_PRESETS = {"S": 0.170, "M": 0.185, "L": 0.200}


@dataclass(frozen=True, eq=False)
class HandModel:
    """Geometry and limits of a right hand (metres, radians).

    Attributes
    ----------
    length : float
        Hand length, wrist crease to middle fingertip (m).
    segments : ndarray, shape (5, 3)
        Segment lengths of each digit (m), thumb first.
    bases : ndarray, shape (5, 3)
        Thumb CMC and finger MCP joint centres in the hand frame (m).
    base_rotations : ndarray, shape (5, 3, 3)
        Orientation of each digit's first joint frame in the hand frame.
    limits : ndarray, shape (5, 3, 2)
        Hard limits (min, max) of each digit's effective DOFs (rad).
    couplings : ndarray, shape (3,)
        DIP/PIP ratio, thumb IP/MCP ratio, thumb MCP-abduction/CMC-abduction ratio.
    """

    length: float
    segments: np.ndarray
    bases: np.ndarray
    base_rotations: np.ndarray
    limits: np.ndarray
    couplings: np.ndarray

    @cached_property
    def neutral(self) -> np.ndarray:
        """The relaxed posture of every digit, shape (5, 3) in radians: the posture nearest
        the relaxed curl (:data:`RELAXED_CURL_DEG`) that puts every fingertip of a level hand
        on the plane of the curled little fingertip, as a hand resting on the keys holds
        them (computed once: the pose solver reads it for every solve)."""
        from pianofinger.evaluator.relaxed import postures_on_plane

        curl = np.clip(np.radians(RELAXED_CURL_DEG), self.limits[:, :, 0], self.limits[:, :, 1])
        return postures_on_plane(self, curl, plane_digit=4)


def rotation_zxy(angles_deg) -> np.ndarray:
    """Return Rz(a) @ Rx(b) @ Ry(c) for angles (a, b, c) in degrees, shape (3, 3)."""
    a, b, c = (math.radians(float(v)) for v in angles_deg)
    rz = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0.0, 0.0, 1.0]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(b), -math.sin(b)], [0.0, math.sin(b), math.cos(b)]])
    ry = np.array([[math.cos(c), 0.0, math.sin(c)], [0.0, 1.0, 0.0], [-math.sin(c), 0.0, math.cos(c)]])
    return matrix_product(matrix_product(rz, rx), ry)


def hand_from_length(length: float) -> HandModel:
    """Build the hand model for a hand length in metres (Buchholz ratios)."""
    if not 0.10 <= length <= 0.30:
        raise ValueError(f"Expected a hand length of 0.10-0.30 m, got {length}")
    return HandModel(
        length=length,
        segments=SEGMENT_RATIOS * length,
        bases=BASE_RATIOS * length,
        base_rotations=np.array([rotation_zxy(a) for a in BASE_ORIENTATION_DEG]),
        limits=np.radians(JOINT_LIMITS_DEG),
        couplings=np.array([DIP_PIP_COUPLING, THUMB_IP_COUPLING, THUMB_MCP_ABDUCTION_COUPLING]),
    )


def flat_span(model: HandModel) -> float:
    """Return the flat thumb-to-little-fingertip span in metres.

    Fingers straight (flexions at 0) on a table, thumb and little finger
    abducted to their limits: the quantity measured by Boyle et al. (2015),
    and the widest chord the evaluator lets them play.
    """
    from pianofinger.evaluator.spans import flat_pair_spans

    return float(flat_pair_spans(model)[0, 4])


def hand_model(size: str | float = "M") -> HandModel:
    """Return the hand for a preset ``"S"``, ``"M"``, ``"L"`` or a flat 1-5 span in cm.

    Raises
    ------
    ValueError
        If ``size`` is neither a preset nor a span of 14-30 cm.
    """
    if isinstance(size, str) and size.upper() in HAND_LENGTH_PRESETS:
        return hand_from_length(HAND_LENGTH_PRESETS[size.upper()])
    try:
        span_m = float(size) / 100.0
    except (TypeError, ValueError):
        raise ValueError(f"Expected a hand size S, M, L or a span in cm, got {size!r}") from None
    if not 0.14 <= span_m <= 0.30:
        raise ValueError(f"Expected a thumb-to-little span of 14-30 cm, got {size}")
    unit = flat_span(hand_from_length(HAND_LENGTH_PRESETS["M"])) / HAND_LENGTH_PRESETS["M"]
    return hand_from_length(span_m / unit)
