"""pianofinger: piano fingering by best-first search over a kinematic hand (after J. Kim, 2000).

Public API
----------
load_piece(path, format=None, tempo=None, split=None) -- read a score into a Piece
Piece -- the touches of both hands, plus where they came from
Touch -- one key touch: pitch, start/end (s), intensity, liaison, hand, group, source, finger
Hand -- RIGHT or LEFT
NoteRef -- the note of the source score a touch came from
touches_as_dicts(touches) -- JSON-ready form of touches
pitch_name(pitch) -- 60 -> "C4"
evaluate_fingering(touches, fingers, ...) -- kinematic cost, feasibility, terms, Motion of one hand's fingering
Evaluation, Motion, ModelParams -- its result, the sampled hand, the model's parameters
load_params(path) -- ModelParams from a TOML file
hand_model(size) -- the hand for "S", "M", "L" or a thumb-little span in cm
parse_fingering(text) -- "14 25" / "(14)(25)" / "1,4 2,5" -> finger groups
fingers_from_groups(touches, groups) -- per-touch fingers from per-onset groups
find_fingering(piece, ...) -- best-first search: a Fingering of both hands
annotate_file(path, output=None, ...) -- load, search and write a fingered score (an Annotation)
Fingering, HandFingering, SearchStats -- the search's results
PianofingerError, ScoreError, UnsupportedFormatError, FingeringError,
NoFingeringError, PoseError, ParameterError -- errors a user can cause
"""

from importlib.metadata import PackageNotFoundError, version

from pianofinger.errors import (
    FingeringError,
    NoFingeringError,
    ParameterError,
    PianofingerError,
    PoseError,
    ScoreError,
    UnsupportedFormatError,
)
from pianofinger.score import load_piece
from pianofinger.touches import Hand, NoteRef, Piece, Touch, pitch_name, touches_as_dicts

#: Names served lazily, so that ``import pianofinger`` stays light (no numba, scipy, matplotlib).
_LAZY = {
    "evaluate_fingering": "pianofinger.evaluator",
    "fingers_from_groups": "pianofinger.evaluator",
    "Evaluation": "pianofinger.evaluator",
    "Motion": "pianofinger.evaluator",
    "ModelParams": "pianofinger.evaluator",
    "load_params": "pianofinger.evaluator",
    "hand_model": "pianofinger.hand",
    "parse_fingering": "pianofinger.fingering",
    "Fingering": "pianofinger.fingering",
    "HandFingering": "pianofinger.fingering",
    "SearchStats": "pianofinger.fingering",
    "find_fingering": "pianofinger.search",
    "annotate_file": "pianofinger.annotate",
    "Annotation": "pianofinger.annotate",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'pianofinger' has no attribute {name!r}")


try:
    __version__ = version("pianofinger")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0"

__all__ = [
    "Annotation",
    "Evaluation",
    "Fingering",
    "FingeringError",
    "Hand",
    "HandFingering",
    "ModelParams",
    "Motion",
    "NoFingeringError",
    "NoteRef",
    "ParameterError",
    "PianofingerError",
    "Piece",
    "PoseError",
    "ScoreError",
    "SearchStats",
    "Touch",
    "UnsupportedFormatError",
    "__version__",
    "annotate_file",
    "evaluate_fingering",
    "find_fingering",
    "fingers_from_groups",
    "hand_model",
    "load_params",
    "load_piece",
    "parse_fingering",
    "pitch_name",
    "touches_as_dicts",
]
