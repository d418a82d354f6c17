"""Finger states per key touch and the fingertip paths they imply (Kim Sec. 3, Table 1, Fig. 1).

A finger playing a touch goes idle -> prefly -> push -> sound-generate -> pull
-> postfly -> idle.  With Delta_push = c / intensity (at most 200 ms: our
bound, for the softest notes) and Delta_pull = Delta_push:

- prefly starts when the time left, times the fingertip speed, just covers the
  distance to the key, and flies a parabola (higher when crossing a finger);
- push starts at the onset and goes straight down by the key dip;
- sound-generate holds the key down from onset + Delta_push;
- pull starts at end - (1 - liaison) Delta_push and goes straight up;
- postfly follows for a short fixed time, straight up; then idle.

Our choices where the paper is silent (docs/cost-terms.md repeats them):

- Where a prefly starts.  Kim measures from the fingertip's current position,
  which for an idle finger the pose optimisation decides.  A finger that comes
  straight from its previous key (no time to rest) flies from where its postfly
  ended; a finger that rested hovers above its next key (``fly_height``) and
  flies down from there.  No prefly starts before the previous onset of its hand.
- Successive touches of one finger (Kim's footnote 4): the finger lifts in
  between; if it must leave before the pull of the previous touch is over,
  that pull is moved earlier: to leave in time to fly at the fingertip speed,
  or, when even that comes before the key has sounded, to right after it
  sounds (the finger then flies faster, at most ``max_tip_speed``).  The
  fingering is infeasible only when the two onsets are closer than push + pull
  of the first plus the flight at ``max_tip_speed``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from pianofinger.evaluator.params import ModelParams
from pianofinger.keyboard import is_black, key_center_x, key_dip, key_top_z
from pianofinger.touches import Touch, pitch_name

STATE_NAMES = ("idle", "prefly", "push", "sound-generate", "pull", "postfly")
IDLE, PREFLY, PUSH, SOUND, PULL, POSTFLY = range(6)
#: States in which the fingertip is on its key ("touch state", Kim 4.1.3).
TOUCH_STATES = (PUSH, SOUND, PULL)


class InfeasibleTouch(Exception):
    """A finger cannot play a touch in time; the message says why (not a user error)."""


@dataclass(frozen=True, slots=True)
class TouchPlan:
    """When and where one finger plays one touch: the state timeline of Table 1.

    Times in seconds; points ``(x, y, z)`` in metres, keyboard frame (right-hand
    coordinates: the left hand's plans are made on the mirrored keyboard).
    ``rested`` is True when the finger rests before the touch, so its prefly is
    the descent from ``fly_height`` above the key.
    """

    index: int
    finger: int
    pitch: int
    key_point: tuple[float, float, float]
    dip: float
    start_point: tuple[float, float, float]
    arc_height: float
    t_prefly: float
    t_push: float
    t_sound: float
    t_pull: float
    t_postfly: float
    t_idle: float
    liaison: float = 0.5
    postfly_rise: float = 0.0
    rested: bool = True

    @property
    def postfly_end(self) -> tuple[float, float, float]:
        """Where the fingertip is when the postfly ends (m)."""
        x, y, z = self.key_point
        return (x, y, z + self.postfly_rise)

    def state_at(self, t: float) -> int:
        """The finger's state for this touch at time ``t`` (IDLE outside [t_prefly, t_idle))."""
        if t < self.t_prefly or t >= self.t_idle:
            return IDLE
        if t < self.t_push:
            return PREFLY
        if t < self.t_sound:
            return PUSH
        if t < self.t_pull:
            return SOUND
        if t < self.t_postfly:
            return PULL
        return POSTFLY

    def tip_at(self, t: float) -> np.ndarray:
        """Fingertip position (3,) at time ``t`` in a non-idle state of this touch."""
        state = self.state_at(t)
        if state == IDLE:
            raise ValueError(f"finger {self.finger} is idle at t = {t} s for touch {self.index}")
        return np.array(self.tip_in(state, t))

    def tip_in(self, state: int, t: float) -> tuple[float, float, float]:
        """Fingertip position (m) at time ``t``, whose state ``state`` (not idle) is known."""
        x, y, z = self.key_point
        if state == PREFLY:
            tau = (t - self.t_prefly) / (self.t_push - self.t_prefly)
            sx, sy, sz = self.start_point
            lift = 4.0 * self.arc_height * tau * (1.0 - tau)
            return (sx + tau * (x - sx), sy + tau * (y - sy), sz + tau * (z - sz) + lift)
        if state == PUSH:
            return (x, y, z - self.dip * (t - self.t_push) / (self.t_sound - self.t_push))
        if state == SOUND:
            return (x, y, z - self.dip)
        if state == PULL:
            return (x, y, z - self.dip * (1.0 - (t - self.t_pull) / (self.t_postfly - self.t_pull)))
        return (x, y, z + self.postfly_rise * (t - self.t_postfly) / (self.t_idle - self.t_postfly))


def contact_point(pitch: int, finger: int, params: ModelParams, mirrored: bool) -> tuple[float, float, float]:
    """Where ``finger`` touches key ``pitch`` at rest (m); x negated for the left hand."""
    contact_y = params.black_contact_y if is_black(pitch) else params.white_contact_y
    x = key_center_x(pitch)
    return (-x if mirrored else x, contact_y[finger - 1], key_top_z(pitch))


def push_duration(intensity: float, params: ModelParams) -> float:
    """Delta_push = c / intensity (s), at most ``params.max_push``."""
    return min(params.push_constant / intensity, params.max_push)


def plan_touch(
    touch: Touch,
    finger: int,
    previous: TouchPlan | None,
    earliest_prefly: float,
    crossing: bool,
    params: ModelParams,
    mirrored: bool = False,
) -> tuple[TouchPlan, TouchPlan | None]:
    """Plan ``touch`` played by ``finger``, after that finger's ``previous`` plan.

    ``earliest_prefly`` is the previous onset of the hand (s); ``crossing``
    whether the finger passes another on its way (a higher arc).

    Returns
    -------
    plan : TouchPlan
    previous : TouchPlan or None
        The previous plan of the finger, its pull or postfly cut short if the
        new touch needs the finger earlier (None if unchanged).

    Raises
    ------
    InfeasibleTouch
        If the finger cannot lift from its previous key in time.
    """
    key = contact_point(touch.pitch, finger, params, mirrored)
    dt_push = push_duration(touch.intensity, params)
    t_sound = touch.start + dt_push
    t_pull = max(t_sound, touch.end - (1.0 - touch.liaison) * dt_push)
    t_postfly = t_pull + dt_push
    hover = (key[0], key[1], key[2] + params.fly_height)
    changed = None
    rested = True
    start_point, t_prefly = hover, touch.start - params.fly_height / params.tip_speed
    if previous is not None:
        previous, changed = _free_finger(previous, touch, key, finger, params)
        origin = previous.postfly_end
        distance = math.dist(key, origin)
        direct = touch.start - distance / params.tip_speed
        if direct < previous.t_idle + params.postfly_duration:
            # no time to rest: fly straight from the previous key, cutting the postfly short
            t_prefly = max(direct, previous.t_postfly)
            if t_prefly < previous.t_idle:
                # the flight starts where the rising tip has got to, not where its postfly would end
                previous = _cut_postfly(previous, t_prefly)
                changed = previous
                origin = previous.postfly_end
                distance = math.dist(key, origin)
            start_point = origin
            rested = False
            flight = touch.start - t_prefly
            if distance > 0 and (flight <= 0 or not _can_fly(distance, flight, params)):
                raise InfeasibleTouch(
                    f"finger {finger} cannot fly from {pitch_name(previous.pitch)} to {pitch_name(touch.pitch)} "
                    f"in {max(flight, 0) * 1000:.0f} ms"
                )
    t_prefly = min(max(t_prefly, earliest_prefly), touch.start)
    plan = TouchPlan(
        index=touch.index,
        finger=finger,
        pitch=touch.pitch,
        key_point=key,
        dip=key_dip(touch.pitch),
        start_point=start_point,
        arc_height=params.cross_fly_height if crossing else params.fly_height,
        t_prefly=t_prefly,
        t_push=touch.start,
        t_sound=t_sound,
        t_pull=t_pull,
        t_postfly=t_postfly,
        t_idle=t_postfly + params.postfly_duration,
        liaison=touch.liaison,
        postfly_rise=params.postfly_height,
        rested=rested,
    )
    return plan, changed


def _free_finger(previous: TouchPlan, touch: Touch, key, finger: int, params: ModelParams):
    """Move the previous touch's pull earlier if the finger must leave for ``key`` before it ends.

    The finger leaves in time to fly there at the fingertip speed if it can still sound its
    previous key first (push, then pull, of that touch).  If it cannot, it lets go as soon as
    that key has sounded and hurries, at most at ``max_tip_speed``.  So a note is never held
    longer when the finger's next touch comes sooner.
    """
    if touch.start <= previous.t_push:
        raise InfeasibleTouch(
            f"finger {finger} on two simultaneous keys ({pitch_name(previous.pitch)}, {pitch_name(touch.pitch)})"
        )
    distance = math.dist(key, previous.key_point)
    dt_pull = previous.t_postfly - previous.t_pull
    leave = touch.start - distance / params.tip_speed
    if previous.t_postfly <= leave:
        return previous, None
    t_pull = max(leave - dt_pull, previous.t_sound)
    leave = t_pull + dt_pull
    if _can_fly(distance, touch.start - leave, params):
        moved = replace(previous, t_pull=t_pull, t_postfly=leave, t_idle=leave, postfly_rise=0.0)
        return moved, moved
    needed = (previous.t_sound - previous.t_push) + dt_pull + distance / params.max_tip_speed
    raise InfeasibleTouch(
        f"finger {finger} has no time to lift between {pitch_name(previous.pitch)} and "
        f"{pitch_name(touch.pitch)}: {1000 * (touch.start - previous.t_push):.0f} ms < "
        f"{1000 * needed:.0f} ms for push, pull and flight"
    )


def _can_fly(distance: float, flight: float, params: ModelParams) -> bool:
    """Whether a fingertip covers ``distance`` (m) in ``flight`` (s) no faster than
    ``max_tip_speed``, a few ulps of rounding allowed (a flight planned at exactly that speed)."""
    return distance <= params.max_tip_speed * flight * (1.0 + 1e-9)


def _cut_postfly(plan: TouchPlan, t_end: float) -> TouchPlan:
    """End the postfly of ``plan`` at ``t_end``, where the rising tip has got to by then."""
    span = plan.t_idle - plan.t_postfly
    rise = plan.postfly_rise * (t_end - plan.t_postfly) / span if span > 0 else 0.0
    return replace(plan, t_idle=t_end, postfly_rise=rise)
