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

try:
    __version__ = version("pianofinger")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0"

__all__ = [
    "FingeringError",
    "Hand",
    "NoFingeringError",
    "NoteRef",
    "ParameterError",
    "PianofingerError",
    "Piece",
    "PoseError",
    "ScoreError",
    "Touch",
    "UnsupportedFormatError",
    "__version__",
    "load_piece",
    "pitch_name",
    "touches_as_dicts",
]
