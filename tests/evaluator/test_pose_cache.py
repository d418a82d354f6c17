"""The process-wide cache of pose solutions."""

from __future__ import annotations

from dataclasses import replace

from pianofinger.evaluator.params import DEFAULT_PARAMS
from pianofinger.evaluator.pose_cache import PoseCache, reset_shared_pose_cache, shared_pose_cache
from pianofinger.hand import hand_model


def test_a_full_cache_drops_its_older_half():
    cache = PoseCache(limit=4)
    for i in range(4):
        cache.put((i,), f"pose {i}")
    cache.put((4,), "pose 4")
    assert len(cache) == 3
    assert cache.get((0,)) is None and cache.get((1,)) is None
    assert [cache.get((i,)) for i in (2, 3, 4)] == ["pose 2", "pose 3", "pose 4"]


def test_one_shared_cache_per_hand_model_and_parameters():
    cache = shared_pose_cache(hand_model("M"), DEFAULT_PARAMS)
    assert shared_pose_cache(hand_model("M"), replace(DEFAULT_PARAMS)) is cache  # equal, not identical
    other = shared_pose_cache(hand_model("M"), replace(DEFAULT_PARAMS, tip_speed=0.5))
    assert other is not cache
    assert shared_pose_cache(hand_model("L"), replace(DEFAULT_PARAMS, tip_speed=0.5)) is not other


def test_the_search_s_cache_and_the_evaluator_s_are_kept_side_by_side():
    reset_shared_pose_cache()
    exact = shared_pose_cache(hand_model("M"), DEFAULT_PARAMS)
    exact.put(("shape",), "pose")  # a cache with poses in it, kept by identity, not rebuilt
    looser = shared_pose_cache(hand_model("M"), replace(DEFAULT_PARAMS, pose_ftol=1e-2))
    assert looser is not exact
    assert shared_pose_cache(hand_model("M"), DEFAULT_PARAMS) is exact  # not dropped for the other one
    assert shared_pose_cache(hand_model("M"), replace(DEFAULT_PARAMS, tip_speed=0.5)) is not looser
    # a third set of parameters drops the one used least recently (the looser one), not the last used
    assert shared_pose_cache(hand_model("M"), DEFAULT_PARAMS) is exact
    assert shared_pose_cache(hand_model("M"), replace(DEFAULT_PARAMS, pose_ftol=1e-2)) is not looser


def test_reset_forgets_the_shared_cache():
    cache = shared_pose_cache(hand_model("M"), DEFAULT_PARAMS)
    reset_shared_pose_cache()
    assert shared_pose_cache(hand_model("M"), DEFAULT_PARAMS) is not cache
