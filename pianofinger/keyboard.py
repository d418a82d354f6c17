"""Geometry of the 88-key piano keyboard, A0 (MIDI 21) to C8 (MIDI 108).

One frame for everything (docs/conventions.md): x in metres to the right from
the left edge of A0, y away from the player from the front edge of the white
keys, z up from the top of the white keys at rest.  The dimensions are those
of a standard grand; the tag after each constant names its kind of source in
the project's reference sheet (hand_and_keyboard.md, section 1): [S] standard
or paper, [W] secondary web source, [C] value used in a public simulator,
[D] derived there by arithmetic.
"""

from __future__ import annotations

import operator
from types import MappingProxyType

import numpy as np

from pianofinger.touches import HIGHEST_PITCH, LOWEST_PITCH

#: Distance between the centres of neighbouring white keys (key + gap), m; octave 7x. [W] [C]
WHITE_KEY_PITCH = 0.0235
#: Width of a white key's top face at the front, m; leaves a 1 mm gap. [C] RoboPianist
WHITE_KEY_TOP_WIDTH = 0.0225
#: Visible length of a white key, front edge to fallboard, m. [W] PTG archive, [C]
WHITE_KEY_LENGTH = 0.150
#: Height of the visible front of a white key's body, m. [W]
WHITE_KEY_BODY_HEIGHT = 0.022
#: Travel of a white key at the playing point, m. [W] makers' regulation specs
WHITE_KEY_DIP = 0.010
#: Distance from the white keys' front edge back to the front of a black key, m. [W] PTG archive
BLACK_KEY_SETBACK = 0.050
#: Visible length of a black key, m. [C] RoboPianist, MUSIC
BLACK_KEY_LENGTH = 0.095
#: Width of a black key's top face, m. [W] [C]
BLACK_KEY_TOP_WIDTH = 0.010
#: Width of a black key at its base (where it meets the white keys' level), m. [W] [C]
BLACK_KEY_BASE_WIDTH = 0.0115
#: Height of a black key's top above the white keys' top, m. [W] European/Asian spec
BLACK_KEY_HEIGHT = 0.012
#: Travel of a black key at the playing point, m (model choice). [C] RoboPianist, MUSIC
BLACK_KEY_DIP = 0.008
#: Clearance between a black key's base and the narrow back part of a white key, m (model choice).
NOTCH_CLEARANCE = 0.0005

# Where a fingertip strikes a key, in y (m).  These are model choices, not
# measurements; a later issue may make them parameters.
#: White keys: in the full-width front part, 10 mm in front of the black keys.
WHITE_PLAY_Y = 0.040
#: Black keys: 30 mm behind their front end.
BLACK_PLAY_Y = BLACK_KEY_SETBACK + 0.030

#: MIDI numbers of the 88 keys, A0 to C8.
PITCHES = np.arange(LOWEST_PITCH, HIGHEST_PITCH + 1)

_BLACK_PITCH_CLASSES = (1, 3, 6, 8, 10)
_WHITE_STEP = (0, 0, 1, 1, 2, 3, 3, 4, 4, 5, 5, 6)  # white keys from C up to each pitch class
_C0_WHITE_INDEX = -5  # C0 lies 5 white keys left of A0


def _back_slot_offset(pitch_class: int) -> float:
    """Centre of a pitch class's slot at the back of the keys, m from the centre of C.

    Model (b) of the reference, "equal back spacing": the C-E region (3 white
    keys) is split into 5 equal slots, F-B (4 white keys) into 7. [D]
    """
    c_left = -WHITE_KEY_PITCH / 2
    if pitch_class < 5:
        return c_left + (pitch_class + 0.5) * 3 * WHITE_KEY_PITCH / 5
    return c_left + 3 * WHITE_KEY_PITCH + (pitch_class - 4.5) * 4 * WHITE_KEY_PITCH / 7


#: x of a black key's centre from the centre of the C below it, m, by pitch class. [D] model (b)
BLACK_KEY_OFFSETS = MappingProxyType({pc: _back_slot_offset(pc) for pc in _BLACK_PITCH_CLASSES})

_PITCH_CLASS = PITCHES % 12
_C_WHITE_INDEX = 7 * (PITCHES // 12 - 1) + _C0_WHITE_INDEX  # of the C at or below each key
_IS_BLACK = np.isin(_PITCH_CLASS, _BLACK_PITCH_CLASSES)
_WHITE_INDEX = _C_WHITE_INDEX + np.take(_WHITE_STEP, _PITCH_CLASS)
_OFFSET_FROM_C = np.array(
    [BLACK_KEY_OFFSETS.get(pc, _WHITE_STEP[pc] * WHITE_KEY_PITCH) for pc in range(12)]
)
_CENTER_X = (_C_WHITE_INDEX + 0.5) * WHITE_KEY_PITCH + _OFFSET_FROM_C[_PITCH_CLASS]


def _key_index(pitch) -> int:
    """Return ``pitch - 21`` after checking that ``pitch`` is an integer key of the piano."""
    p = operator.index(pitch)
    if not LOWEST_PITCH <= p <= HIGHEST_PITCH:
        raise ValueError(f"expected a pitch in MIDI {LOWEST_PITCH}-{HIGHEST_PITCH}, got {pitch}")
    return p - LOWEST_PITCH


def is_black(pitch: int) -> bool:
    """Return True if the key of MIDI number ``pitch`` is a black key."""
    return bool(_IS_BLACK[_key_index(pitch)])


def white_index(pitch: int) -> int:
    """Return the position of a white key among the white keys, A0 -> 0 ... C8 -> 51.

    Raises
    ------
    ValueError
        If ``pitch`` is a black key or not on the piano.
    """
    if is_black(pitch):
        raise ValueError(f"expected a white key, got black key MIDI {pitch}")
    return int(_WHITE_INDEX[_key_index(pitch)])


def key_center_x(pitch: int) -> float:
    """Return the x (m) of the centre of a key's top face.

    White keys sit on a 23.5 mm grid; black keys at :data:`BLACK_KEY_OFFSETS`
    from the centre of the C below them.
    """
    return float(_CENTER_X[_key_index(pitch)])


def key_centers_x(pitches) -> np.ndarray:
    """Vectorised :func:`key_center_x`: x (m) for an array of MIDI numbers, same shape."""
    p = np.asarray(pitches)
    if p.size and not (
        np.issubdtype(p.dtype, np.integer) and LOWEST_PITCH <= p.min() and p.max() <= HIGHEST_PITCH
    ):
        raise ValueError(f"expected integer pitches in MIDI {LOWEST_PITCH}-{HIGHEST_PITCH}")
    return _CENTER_X[p.astype(int) - LOWEST_PITCH]


def key_dip(pitch: int) -> float:
    """Return the full travel (m) of a key at its playing point."""
    return BLACK_KEY_DIP if is_black(pitch) else WHITE_KEY_DIP


def key_top_z(pitch: int, depressed: float = 0.0) -> float:
    """Return the z (m) of a key's top at the playing point.

    Parameters
    ----------
    pitch : int
        MIDI number of the key.
    depressed : float
        How far the key is down, as a fraction of its dip in [0, 1].
    """
    if not 0.0 <= depressed <= 1.0:
        raise ValueError(f"expected depressed in [0, 1], got {depressed}")
    rest = BLACK_KEY_HEIGHT if is_black(pitch) else 0.0
    return rest - depressed * key_dip(pitch)


def playing_point(pitch: int) -> np.ndarray:
    """Return the point (x, y, z) in m, shape (3,), where a fingertip strikes the key at rest."""
    y = BLACK_PLAY_Y if is_black(pitch) else WHITE_PLAY_Y
    return np.array([key_center_x(pitch), y, key_top_z(pitch)])


def _black_at(index: int) -> bool:
    return 0 <= index < len(PITCHES) and bool(_IS_BLACK[index])


def key_top_polygon(pitch: int) -> np.ndarray:
    """Return the outline of a key's top face in (x, y), m, counter-clockwise, shape (n, 2).

    A black key is a rectangle of :data:`BLACK_KEY_TOP_WIDTH` from the setback
    to the setback plus its length.  A white key is its full-width front part
    (y from 0 to :data:`BLACK_KEY_SETBACK`) plus a narrow back part up to
    :data:`WHITE_KEY_LENGTH`, notched on each side that has a black neighbour
    by that key's base half-width plus :data:`NOTCH_CLEARANCE`.
    """
    i = _key_index(pitch)
    cx = _CENTER_X[i]
    if _IS_BLACK[i]:
        h, y0 = BLACK_KEY_TOP_WIDTH / 2, BLACK_KEY_SETBACK
        y1 = y0 + BLACK_KEY_LENGTH
        return np.array([(cx - h, y0), (cx + h, y0), (cx + h, y1), (cx - h, y1)])
    x0, x1 = cx - WHITE_KEY_TOP_WIDTH / 2, cx + WHITE_KEY_TOP_WIDTH / 2
    s, notch = BLACK_KEY_SETBACK, BLACK_KEY_BASE_WIDTH / 2 + NOTCH_CLEARANCE
    points = [(x0, 0.0), (x1, 0.0)]
    xr = x1
    if _black_at(i + 1):
        xr = _CENTER_X[i + 1] - notch
        points += [(x1, s), (xr, s)]
    xl = x0
    left = []
    if _black_at(i - 1):
        xl = _CENTER_X[i - 1] + notch
        left = [(xl, s), (x0, s)]
    return np.array(points + [(xr, WHITE_KEY_LENGTH), (xl, WHITE_KEY_LENGTH)] + left)


def point_on_key_top(pitch: int, x, y, inset: float = 0.0):
    """Tell whether (x, y) lies on a key's top face, at least ``inset`` m from its edge.

    Parameters
    ----------
    pitch : int
        MIDI number of the key.
    x, y : float or array_like
        Point(s) in m; arrays broadcast against each other.
    inset : float
        Required distance to the outline, m.  A negative inset also accepts
        points up to ``-inset`` outside; points on the outline itself may fall
        either way by rounding.

    Returns
    -------
    bool or ndarray of bool
        A bool for scalar x and y, else an array of their broadcast shape.
    """
    poly = key_top_polygon(pitch)
    px = np.asarray(x, dtype=float)[..., None]
    py = np.asarray(y, dtype=float)[..., None]
    ax, ay = poly[:, 0], poly[:, 1]
    dx, dy = np.roll(ax, -1) - ax, np.roll(ay, -1) - ay
    t = np.clip(((px - ax) * dx + (py - ay) * dy) / (dx**2 + dy**2), 0.0, 1.0)
    distance = np.hypot(px - ax - t * dx, py - ay - t * dy).min(axis=-1)
    # Even-odd rule on a ray towards +x; horizontal edges never straddle py.
    straddles = (ay > py) != (ay + dy > py)
    crossing_x = ax + (py - ay) * dx / np.where(dy == 0.0, 1.0, dy)
    inside = np.sum(straddles & (px < crossing_x), axis=-1) % 2 == 1
    result = np.where(inside, distance, -distance) >= inset
    return bool(result) if result.ndim == 0 else result


def key_boxes() -> np.ndarray:
    """Return one box per key for drawing, shape (88, 7), rows in pitch order.

    Columns: pitch, x0, x1, y0, y1, z0, z1 (m, pitch as a float).  A white key
    is its full-width body, y from 0 to :data:`WHITE_KEY_LENGTH`, z from
    ``-WHITE_KEY_BODY_HEIGHT`` to 0; a black key is the box above the white
    tops, :data:`BLACK_KEY_BASE_WIDTH` wide, from the setback over its length,
    z from 0 to :data:`BLACK_KEY_HEIGHT`.  Keys at rest; the notches are not drawn.
    """
    black = _IS_BLACK
    half = np.where(black, BLACK_KEY_BASE_WIDTH, WHITE_KEY_TOP_WIDTH) / 2
    return np.column_stack([
        PITCHES.astype(float),
        _CENTER_X - half,
        _CENTER_X + half,
        np.where(black, BLACK_KEY_SETBACK, 0.0),
        np.where(black, BLACK_KEY_SETBACK + BLACK_KEY_LENGTH, WHITE_KEY_LENGTH),
        np.where(black, 0.0, -WHITE_KEY_BODY_HEIGHT),
        np.where(black, BLACK_KEY_HEIGHT, 0.0),
    ])
