"""Every tunable number of the model, in one documented object loadable from TOML."""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

from pianofinger.errors import ParameterError, located
from pianofinger.evaluator.range_position import RANGE_CLASSES
from pianofinger.evaluator.succession import CHORD_CLASSES, SKIP_CLASSES, SUCCESSION_CLASSES, spelled_out


def _five(*values: float) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


@dataclass(frozen=True)
class ModelParams:
    """Parameters of the finger states, the fingertip paths and the pose cost.

    Times in seconds, lengths in metres, speeds in m/s.  Per-finger tuples run
    thumb first.  Cost weights are keyed by the names in
    :data:`pianofinger.evaluator.costs.COST_TERMS` (see docs/cost-terms.md).
    """

    #: Fingertip speed in prefly (m/s): prefly starts when the time left times
    #: this speed just covers the distance to the key (Kim, Table 1).
    tip_speed: float = 0.35
    #: Fastest flight we accept (m/s); a finger that would need more cannot make it.
    max_tip_speed: float = 2.5
    #: Push duration = push_constant / intensity (s).  0.0236 s = 3.0 s in MIDI
    #: velocity units / 127 gives 24-150 ms from velocity 127 down to 20 (reference sheet, sec. 5).
    push_constant: float = 0.0236
    #: Longest push (s): notes softer than push_constant / max_push (MIDI velocity 15) push no
    #: slower, which keeps the key's descent in the measured 20-200 ms (reference sheet, G10).
    max_push: float = 0.2
    #: Postfly duration (s), "rather short" (Kim, Sec. 3).
    postfly_duration: float = 0.03
    #: Fingertip rise during postfly (m).
    postfly_height: float = 0.008
    #: Height of the prefly parabola above the straight line (m), and when the
    #: flying finger crosses another finger (Kim: "higher when it crosses").
    fly_height: float = 0.012
    cross_fly_height: float = 0.025
    #: Where along the key (y, m) each finger strikes a white / a black key: the
    #: thumb nearer the front, the long fingers further in.  All lie on the key
    #: top with > 1 mm to spare.
    white_contact_y: tuple[float, ...] = _five(0.022, 0.040, 0.044, 0.040, 0.032)
    black_contact_y: tuple[float, ...] = _five(0.066, 0.080, 0.084, 0.080, 0.074)
    #: Sound-quality weight w_f of each finger (Kim 4.1.3: w_1, w_5 low).
    orientation_weights: tuple[float, ...] = _five(0.3, 1.0, 1.0, 1.0, 0.3)
    #: Penalty per second of use of each finger (Kim 4.1.1: the weak fingers 4, 5).
    weak_finger_penalty: tuple[float, ...] = _five(0.0, 0.0, 0.0, 1.0, 1.5)
    #: Distance (m) below which two fingertips repel (about two fingertip radii).
    tip_clearance: float = 0.018
    #: Height (m) above the key surface below which an idle fingertip is repelled.
    key_clearance: float = 0.012
    #: Bounds of the wrist relative to the keys it plays: height above the white
    #: key tops (m), distance behind the front edge (m, y is negative), and
    #: azimuth / pitch / roll (rad).
    wrist_height: tuple[float, float] = (0.0, 0.12)
    wrist_y: tuple[float, float] = (-0.22, 0.0)
    wrist_azimuth: tuple[float, float] = (-0.7, 0.7)
    wrist_pitch: tuple[float, float] = (-0.6, 0.5)
    wrist_roll: tuple[float, float] = (-0.6, 0.6)
    #: Powell stopping tolerance on the relative cost change, and iteration cap.
    pose_ftol: float = 1e-3
    pose_max_iterations: int = 40
    #: Largest remaining IK error (m) at the optimum for a pose to be feasible.
    reach_tolerance: float = 5e-4
    #: The search's predefined average cost of one touch (Kim, Sec. 2): its
    #: heuristic is (touches left) x this x the heuristic weight.
    average_touch_cost: float = 0.5
    #: Weights of the terms of G, which the hand's pose minimises at each instant,
    #: by term name; missing names take the table's default.
    weights: dict[str, float] = field(default_factory=dict)
    #: Weights of the terms in the cost of a fingering, the integral over time of
    #: the terms at those poses; missing names take the pose weight.  Equal
    #: weights give Kim's cost, the integral of the minimised G; ``pianofinger
    #: fit`` learns these (docs/learning.md).
    cost_weights: dict[str, float] = field(default_factory=dict)
    #: Price of each finger succession between consecutive single notes, by class name
    #: (:data:`pianofinger.evaluator.succession.SUCCESSION_CLASSES`); missing classes
    #: cost 0, as in Kim's model.  Learned by ``pianofinger fit``; never negative.
    succession_prices: dict[str, float] = field(default_factory=dict)
    #: Price of each pair of neighbouring fingers in a chord, by class name
    #: (:data:`pianofinger.evaluator.succession.CHORD_CLASSES`); missing classes cost 0, as
    #: in Kim's model.  Counted by ``pianofinger fit``; never negative.
    chord_prices: dict[str, float] = field(default_factory=dict)
    #: Price of the fingers on two single notes with one single note between, by class name
    #: (:data:`pianofinger.evaluator.succession.SKIP_CLASSES`); missing classes cost 0, as
    #: in Kim's model.  Counted by ``pianofinger fit``; never negative.
    skip_prices: dict[str, float] = field(default_factory=dict)
    #: Price of each note's finger by where the note lies among the notes around it, by class
    #: name (:data:`pianofinger.evaluator.range_position.RANGE_CLASSES`); missing classes cost
    #: 0, as in Kim's model.  Counted by ``pianofinger fit``; never negative.
    range_prices: dict[str, float] = field(default_factory=dict)

    def weight(self, name: str) -> float:
        """Pose weight of cost term ``name`` (the table's default unless overridden)."""
        from pianofinger.evaluator.costs import COST_TERMS

        return float(self.weights.get(name, COST_TERMS[name].default_weight))

    def cost_weight(self, name: str) -> float:
        """Weight of term ``name`` in the integrated cost (the pose weight unless overridden)."""
        return float(self.cost_weights.get(name, self.weight(name)))


class PriceTable(NamedTuple):
    """A table of prices by class name: the classes it may name, how many words of a name must be
    given (the words after them, which older files left out, may be: :func:`spelled_out`), and
    what its classes are called in errors."""

    classes: tuple[str, ...]
    core_words: int
    what: str


#: The tables of learned and counted prices by class name (each replaces the base's table whole
#: when read): a succession may leave out its key colours and hand, a chord or skip its hand.
PRICE_TABLES = {
    "succession_prices": PriceTable(SUCCESSION_CLASSES, 2, "succession classes"),
    "chord_prices": PriceTable(CHORD_CLASSES, 3, "chord classes"),
    "skip_prices": PriceTable(SKIP_CLASSES, 3, "skip classes"),
    "range_prices": PriceTable(RANGE_CLASSES, 6, "range classes"),
}
#: The hand-set parameters: the field defaults above and the weights of the cost-term table.
HAND_SET_PARAMS = ModelParams()
#: Where the shipped parameters live: the cost weights learned from PIG pieces 031-150
#: (``pianofinger fit``, docs/learning.md) on top of the hand-set pose model.
LEARNED_PARAMS_FILE = Path(__file__).with_name("learned_params.toml")


def load_params(path, base: ModelParams | None = None) -> ModelParams:
    """Read a TOML file of parameters; keys are the field names of :class:`ModelParams`.

    Pose weights go in a ``[weights]`` table, cost weights in ``[cost_weights]``, the
    prices of finger successions in ``[succession_prices]``, of chord fingerings in
    ``[chord_prices]``, of fingers two single notes apart in ``[skip_prices]`` and of
    each note's finger by its place among the notes around it in ``[range_prices]``.  What
    the file leaves out keeps its value in ``base`` (default: the shipped
    :data:`DEFAULT_PARAMS`; weights are merged name by name, while a price table replaces
    the base's prices whole).  A price may name a class without its last words (the key
    colours of a succession, the hand of a chord or skip, as older files did); it then
    stands for every class that name begins.  Unknown keys are an error.

    Raises
    ------
    ParameterError
        If the file is unreadable, not TOML, or names unknown parameters.
    """
    from pianofinger.evaluator.costs import COST_TERMS

    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as err:
        raise ParameterError(located(path, f"cannot read parameters ({err.strerror})")) from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise ParameterError(located(path, f"not a TOML file ({err})")) from None
    names = {f.name: f for f in dataclasses.fields(ModelParams)}
    unknown = sorted(set(data) - set(names))
    if unknown:
        raise ParameterError(located(path, f"unknown parameters: {', '.join(unknown)}"))
    price_tables = [table for table in PRICE_TABLES if table in data]
    tables = {}
    named = {"weights": (COST_TERMS, "cost terms"), "cost_weights": (COST_TERMS, "cost terms"),
             **{table: (prices.classes, prices.what) for table, prices in PRICE_TABLES.items()}}
    for table, (known, what) in named.items():
        given = data.pop(table, {})
        if not isinstance(given, dict):
            raise ParameterError(located(path, f"{table}: expected a [{table}] table"))
        if table in PRICE_TABLES:  # a file written before the classes had colours or hands
            given = spelled_out(given, known, PRICE_TABLES[table].core_words)
        bad = sorted(set(given) - set(known))
        if bad:
            listed = ", ".join(bad[:5]) + (f" and {len(bad) - 5} more" if len(bad) > 5 else "")
            raise ParameterError(located(path, f"unknown {what} in [{table}]: {listed}"))
        tables[table] = {name: _checked(path, f"{table}.{name}", value, 0.0) for name, value in given.items()}
    for table in PRICE_TABLES:
        negative = sorted(name for name, value in tables[table].items() if value < 0)
        if negative:
            raise ParameterError(located(path, f"{table} must not be negative: {', '.join(negative)}"))
    values = {name: _checked(path, name, value, getattr(HAND_SET_PARAMS, name)) for name, value in data.items()}
    base = base if base is not None else DEFAULT_PARAMS
    merged = {table: {**getattr(base, table), **given} for table, given in tables.items()}
    for table in price_tables:  # a price table stands whole: the classes it leaves out cost 0
        merged[table] = tables[table]
    return dataclasses.replace(base, **values, **merged)


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _checked(path, name: str, value, default):
    """``value`` converted to the type of ``default``, or ParameterError naming the file and key."""
    if isinstance(default, tuple):
        if not isinstance(value, list) or len(value) != len(default) or not all(map(_is_number, value)):
            raise ParameterError(located(path, f"{name}: expected a list of {len(default)} numbers, got {value!r}"))
        return tuple(float(v) for v in value)
    if isinstance(default, int) and not isinstance(default, bool):
        if not isinstance(value, int) or isinstance(value, bool):
            raise ParameterError(located(path, f"{name}: expected a whole number, got {value!r}"))
        return value
    if not _is_number(value):
        raise ParameterError(located(path, f"{name}: expected a number, got {value!r}"))
    return float(value)


def params_to_toml(params: ModelParams) -> str:
    """Return ``params`` as TOML text that :func:`load_params` reads back."""
    from pianofinger.evaluator.costs import COST_TERMS

    lines = []
    for f in dataclasses.fields(ModelParams):
        if f.name in ("weights", "cost_weights", *PRICE_TABLES):
            continue
        value = getattr(params, f.name)
        if isinstance(value, tuple):
            lines.append(f"{f.name} = [{', '.join(repr(float(v)) for v in value)}]")
        else:
            lines.append(f"{f.name} = {value!r}")
    lines.append("\n[weights]")
    lines += [f"{name} = {params.weight(name)!r}" for name in COST_TERMS]
    lines.append("\n[cost_weights]")
    lines += [f"{name} = {params.cost_weight(name)!r}" for name in COST_TERMS]
    for table in PRICE_TABLES:
        lines.append(f"\n[{table}]")
        lines += [f'"{name}" = {value!r}' for name, value in getattr(params, table).items()]
    return "\n".join(lines) + "\n"


#: The parameters every command uses unless given others (``--params``).
DEFAULT_PARAMS = load_params(LEARNED_PARAMS_FILE, base=HAND_SET_PARAMS)
