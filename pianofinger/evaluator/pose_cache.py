"""Pose solutions kept for the life of a process, by configuration shape.

A pose depends only on the hand model, the parameters and the configuration's
shape (:class:`~pianofinger.evaluator.passage.Configuration`), and every solve
starts from the same relaxed hand, so a solution can be reused wherever and
whenever the shape recurs: in the other hand (which plays the mirrored
keyboard), in the next score of a batch, in the next search of a session.
Reuse changes no result, only the time.
"""

from __future__ import annotations

from pianofinger.evaluator.params import ModelParams
from pianofinger.evaluator.pose import PoseSolution
from pianofinger.hand import HandModel

#: Most solutions one cache keeps: about 3 kB each (measured on a search of k545; the search's
#: keep the end states of their Powell runs too, 1-3 kB more), so a few hundred MB at the limit,
#: for each of the two a process keeps (:data:`SHARED_CACHES`); a search of Maple Leaf Rag fills
#: about 6,000.
DEFAULT_LIMIT = 100_000


class PoseCache:
    """Pose solutions at x = 0 by configuration shape; when full, the older half is dropped."""

    def __init__(self, limit: int = DEFAULT_LIMIT):
        self.limit = limit
        self._solutions: dict[tuple, PoseSolution] = {}

    def __len__(self) -> int:
        return len(self._solutions)

    def get(self, shape: tuple) -> PoseSolution | None:
        """The solution stored for ``shape``, or None."""
        return self._solutions.get(shape)

    def put(self, shape: tuple, solution: PoseSolution) -> None:
        """Store ``solution`` for ``shape``."""
        if len(self._solutions) >= self.limit:
            kept = list(self._solutions.items())[len(self._solutions) // 2:]
            self._solutions = dict(kept)
        self._solutions[shape] = solution


#: The process's caches by fingerprint of model and parameters, the most recently used last.
_shared: dict[tuple, PoseCache] = {}
#: Caches kept at once: the search's (poses to a looser tolerance) and the evaluator's.
SHARED_CACHES = 2


def _fingerprint(model: HandModel, params: ModelParams) -> tuple:
    arrays = (model.segments, model.bases, model.base_rotations, model.limits, model.couplings)
    return (model.length, *(a.tobytes() for a in arrays), repr(params))


def shared_pose_cache(model: HandModel, params: ModelParams) -> PoseCache:
    """This process's cache for ``model`` and ``params``; beyond :data:`SHARED_CACHES`
    models and parameters, the one used least recently is dropped."""
    fingerprint = _fingerprint(model, params)
    cache = _shared.pop(fingerprint, None)
    _shared[fingerprint] = cache = PoseCache() if cache is None else cache
    while len(_shared) > SHARED_CACHES:
        del _shared[next(iter(_shared))]
    return cache


def reset_shared_pose_cache() -> None:
    """Forget this process's solutions (to time solves from a cold cache)."""
    _shared.clear()
