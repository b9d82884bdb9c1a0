"""Cutting captured dance on its counts: whole eights where clean, clean parts of broken ones, basic cycles."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.spatial.transform import Rotation

from gunbu.motion import aistpp
from gunbu.motion.aist_cuts import basic_cycle_counts, count_frame, cut_advanced, cut_basic
from gunbu.motion.aist_duplicates import merge_duplicates
from gunbu.motion.aist_prepare import JITTER_M, jitter_m, prepare_motion
from gunbu.motion.aist_tags import move_name
from gunbu.motion.skeleton import SKELETON

FPS = 30.0


def dance(counts: int, bpm: float, cycle_counts: float) -> tuple[np.ndarray, np.ndarray]:
    """Arms swinging with a period of ``cycle_counts``, standing still on both feet."""
    n = int(round(counts * 60 * FPS / bpm)) + 1
    t = np.arange(n) * bpm / (60 * FPS)
    a = 0.6 * np.sin(2 * np.pi * t / cycle_counts)
    rot = SKELETON.identity_rotations(n)
    for side, s in (("left", 1.0), ("right", -1.0)):
        rot[:, SKELETON.index(f"{side}UpperArm")] = Rotation.from_rotvec(
            np.stack([0 * a, 0.4 * s * a, s * a], 1)
        ).as_quat()
    root = np.tile([0.0, SKELETON.standing_hips_height_m, 0.0], (n, 1))
    return root, rot


def name(situation: str = "sFM") -> aistpp.SequenceName:
    n = aistpp.parse_name(f"gPO_{situation}_cAll_d11_mPO4_ch07")
    assert n is not None
    return n


def test_clean_eights_are_kept_whole_with_their_halves_and_a_glitch_splits_only_its_eight() -> None:
    root, rot = dance(64, 120.0, 2.0)
    # A reconstruction glitch in count 3 of the fourth eight: the hand teleports for one frame.
    f = int(round((24 + 2.5) * 15))
    rot[f, SKELETON.index("leftUpperArm")] = Rotation.from_rotvec([0, 0, 3.0]).as_quat()
    prep = prepare_motion(name(), root, rot, FPS)
    # The repair cannot make a teleport a pose: the frame stays bad.
    assert prep.tempo_bpm == 120.0 and prep.bad["repair_moved"].any()
    cuts = cut_advanced(prep)
    phrases = sorted(c.eight for c in cuts if c.kind == "phrase" and c.count_in_eight == 1)
    assert phrases == [1, 2, 3, 5, 6, 7, 8]
    # Eights from count 5 to the next eight's count 4, where clean: not across the glitch.
    from_5 = sorted(c.eight for c in cuts if c.kind == "phrase" and c.count_in_eight == 5)
    assert from_5 == [1, 2, 4, 5, 6, 7]
    in_broken = sorted((c.start_count, c.counts) for c in cuts if c.eight == 4)
    # The glitch sits in counts 2-3 of eight 4 (counts 25-27 of the sequence): its second half is
    # whole, the first keeps what is clean around it.
    assert (28.0, 4) in in_broken and all(not (c0 <= 26.5 < c0 + n) for c0, n in in_broken)
    assert sum(c.kind == "half" for c in cuts) == 2 * len(phrases)


def test_a_basic_move_gives_one_cycle_of_its_period() -> None:
    root, rot = dance(16, 120.0, 4.0)  # mPO4 is danced at 120 BPM (README)
    prep = prepare_motion(name("sBM"), root, rot, FPS)
    assert basic_cycle_counts(prep) == 4
    (cut,) = cut_basic(prep)
    assert cut.counts == 4 and cut.kind == "basic"


def test_move_names_say_genre_source_eight_count_and_length() -> None:
    root, rot = dance(64, 120.0, 2.0)
    prep = prepare_motion(name(), root, rot, FPS)
    cut = [c for c in cut_advanced(prep) if c.kind == "half"][3]
    assert move_name(cut, prep.name) == "aist_pop_fm07_d11_mpo4_e2c5_4"
    accent = replace(cut, kind="accent", counts=2, count_in_eight=3.5)
    assert move_name(accent, prep.name) == "aist_pop_fm07_d11_mpo4_e2c3and_2_hit"


def test_near_duplicates_merge_into_the_best_one() -> None:
    rng = np.random.default_rng(1)
    base = rng.normal(0, 0.3, (49, 68)).astype(np.float32)
    near = base + 0.005
    far = base + 0.3
    group = (8, "cut")
    kept, merged = merge_duplicates([base, near, far], order=[1, 0, 2], groups=[group] * 3)
    assert kept == [1, 2] and merged == {0: 1}


def test_a_basic_cycle_cut_from_another_count_is_the_same_move() -> None:
    rng = np.random.default_rng(2)
    cycle = rng.normal(0, 0.3, (4 * 6, 68)).astype(np.float32)  # a 4-count loop, 6 samples a count
    a = np.concatenate([cycle, cycle[:1]])
    shifted = np.roll(cycle, 12, axis=0)  # the same loop from its count 3
    b = np.concatenate([shifted, shifted[:1]])
    kept, merged = merge_duplicates([a, b], order=[0, 1], groups=[(4, "basic")] * 2)
    assert kept == [0] and merged == {1: 0}
    kept, _ = merge_duplicates([a, b], order=[0, 1], groups=[(4, "cut")] * 2)
    assert kept == [0, 1]  # not loops: a shifted phrase is another phrase


def test_a_choreography_recorded_a_frame_short_keeps_its_last_eight() -> None:
    # AIST++ often stops a frame or so before its 64th count ends (1,047 frames where 64 counts need 1,048.3):
    # the last eight is still cut, ending on the last frame.
    root, rot = dance(64, 120.0, 2.0)  # mPO4 is danced at 120 BPM: 961 frames
    short = len(root) - 1  # a frame short of its 64th count
    prep = prepare_motion(name(), root[:short], rot[:short], FPS)
    cuts = cut_advanced(prep)
    assert sorted(c.eight for c in cuts if c.kind == "phrase" and c.count_in_eight == 1) == list(range(1, 9))
    last = count_frame(prep, 64)
    assert last == prep.n_frames - 1


def test_a_shaking_torso_is_repaired_in_place_and_the_rest_left_as_captured() -> None:
    root, rot = dance(16, 120.0, 2.0)
    rng = np.random.default_rng(0)
    shake = slice(90, 150)  # two seconds of a torso shaking by 2 degrees frame to frame
    noise = Rotation.from_rotvec(rng.normal(0.0, 0.035, (60, 3)))
    rot[shake, 0] = (noise * Rotation.from_quat(rot[shake, 0])).as_quat()
    assert (jitter_m(SKELETON.fk(root, rot), FPS)[shake] > JITTER_M).mean() > 0.5
    prep = prepare_motion(name(), root, rot, FPS)
    # Repaired, not dropped: the shaking stretch passes every test and no move loses it.
    assert prep.repaired[shake].all() and not prep.bad_any().any()
    assert jitter_m(prep.positions, FPS).max() <= JITTER_M
    # Outside the stretch and its ramps the motion is the captured one (the legs are the feet
    # cleaning's: compared above them).
    far = np.r_[0:70, 170 : len(root)]
    assert not prep.repaired[far].any()
    upper = [SKELETON.index(j) for j in ("spine", "chest", "head", "leftUpperArm", "rightLowerArm")]
    same = np.abs(np.einsum("tji,tji->tj", prep.rotations[far][:, upper], rot[far][:, upper]))
    assert np.allclose(same, 1.0, atol=1e-9)


def test_a_wrong_pose_the_filter_would_reshape_stays_bad() -> None:
    root, rot = dance(16, 120.0, 2.0)
    # The fit folds the whole body over for a fifth of a second: low-passing it is not a repair.
    fold = Rotation.from_rotvec([2.5, 0.0, 0.0])
    for f in range(100, 106):
        for j in ("spine", "leftUpperLeg", "rightUpperLeg"):
            rot[f, SKELETON.index(j)] = (fold * Rotation.from_quat(rot[f, SKELETON.index(j)])).as_quat()
    prep = prepare_motion(name(), root, rot, FPS)
    assert prep.bad["repair_moved"][100:106].any() and prep.bad_any()[100:106].all()
