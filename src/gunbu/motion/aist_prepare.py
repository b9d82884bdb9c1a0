"""One AIST++ sequence on Gunbu's skeleton, cleaned and measured frame by frame.

Steps 1 and 2 of the library build (:mod:`gunbu.motion.aist_library`): convert each sequence
(:func:`gunbu.motion.aistpp.retarget_smpl`), clean its feet (:func:`gunbu.motion.footing.clean_feet`),
then mark every bad frame by criterion (jitter, joint-speed spikes, a limb through the body, a
planted foot that still skates, the body below the floor) and read its tempo, checked against the
motion's own beats (:func:`tempo_check`). The thresholds are calibrated in docs/MOTION.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.ndimage import median_filter
from scipy.signal import savgol_filter

from gunbu.motion import aistpp, measures, segment
from gunbu.motion.body import FEET, limb_penetration_m, lowest_body_point_m
from gunbu.motion.footing import clean_feet
from gunbu.motion.ik import sole_points
from gunbu.motion.skeleton import SKELETON, Skeleton

FPS = 30.0
# -- per-frame quality thresholds (calibrated on the data: see docs/MOTION.md) ---------------------
JITTER_M = 0.008  # sustained noise of the torso's joints above this is shaking (see jitter_m)
JITTER_JOINTS = ("hips", "spine", "chest", "upperChest", "neck", "head")
SPEED_SPIKE_M_S = 15.0  # faster than a boxer's punch (~13 m/s), relative to the hips: a glitch
LIMB_THROUGH_M = 0.06  # a limb capsule this deep inside the torso, head or other leg (thinnest sections)
SKATE_M_S = 0.15  # a planted foot sliding faster than this after cleaning
FLOOR_BELOW_M = 0.01  # soles below the floor by more than this after cleaning
# Bad frames spread this far (seconds) either side: a glitch spoils its neighbourhood.
BAD_MARGIN_S = 0.1
# Jitter and speed spikes are repaired before they are judged: the stretches that shake are
# low-passed (Savitzky–Golay, quadratic) with the shortest of these windows (frames at 30 fps; about
# 9, 4 and 2.5 Hz cut-offs) that brings them under the thresholds, blended in over REPAIR_RAMP_S;
# what still shakes after the last is dropped as before (docs/MOTION.md, "Repair before filter").
REPAIR_WINDOWS = (7, 11, 15)
REPAIR_ORDER = 2
REPAIR_RAMP_S = 0.1
# A repaired frame whose body-relative joints the filter moved by more than this on average was a
# wrong pose (a flipped or folded fit), not noise on a right one: it stays bad ("repair_moved").
REPAIR_MAX_M = 0.05


@dataclass
class Prepared:
    """One sequence on Gunbu's skeleton, cleaned and measured frame by frame."""

    name: aistpp.SequenceName
    root: np.ndarray
    rotations: np.ndarray
    contacts: np.ndarray  # (T, 2)
    positions: np.ndarray  # (T, J, 3)
    tempo_bpm: float
    frames_per_count: float
    bad: dict[str, np.ndarray]  # per-frame masks by criterion
    repaired: np.ndarray  # (T,) frames the jitter / speed-spike repair changed (with its ramps)
    hit_strength: np.ndarray  # per half-count position from frame 0
    tempo_check: dict[str, Any]
    lowest_non_foot_m: np.ndarray
    sole_heights_m: np.ndarray  # (T, 2)
    foot_speeds_m_s: np.ndarray  # (T, 2) the balls across the floor
    measures: dict[str, float] = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        return int(len(self.root))

    def bad_any(self) -> np.ndarray:
        """Frames no move may contain (planted skating is judged per move instead)."""
        mask = np.zeros(self.n_frames, dtype=bool)
        for k, m in self.bad.items():
            if k != "planted_skate":
                mask |= m
        return mask


def _rayleigh(minima: np.ndarray, weights: np.ndarray, bpm: float, fps: float) -> float:
    """How tightly the motion beats gather on a count grid of ``bpm`` (any phase): 0..1."""
    return segment.beat_coherence(minima, weights, np.zeros(1), 60.0 * fps / bpm)


def tempo_check(positions_m: np.ndarray, name: aistpp.SequenceName, fps: float) -> dict[str, Any]:
    """The README's tempo reading against the motion's own beats.

    - ``family_best_bpm``: of the six tempi the genre's music pieces are danced at, the one on
      whose count grid the limbs' stops (motion beats, METHOD [1]) gather most tightly; the reading
      agrees when it is this piece's tempo;
    - ``free_bpm``: the tempo estimated from the motion alone (:func:`gunbu.motion.segment.estimate_tempo`),
      which agrees when within 4 % of the reading, its double or its half;
    - ``phase_counts``: where the motion beats fall on the reading's count grid from frame 0
      (0 = on the counts), and ``coherence`` how tightly.
    """
    readme = aistpp.readme_tempo_bpm(name.music[1:3], name.piece)
    speeds = segment.effector_speeds(positions_m, fps)
    minima, weights = segment.motion_beats(speeds, fps)
    family = aistpp.tempo_family_bpm(name.music[1:3])
    scores = [_rayleigh(minima, weights, b, fps) for b in family]
    best = float(family[int(np.argmax(scores))])
    free = segment.estimate_tempo(speeds, fps)
    period = 60.0 * fps / readme
    resultant = np.sum(weights * np.exp(2j * np.pi * minima / period)) if len(minima) else 0j
    phase = float((np.angle(resultant) / (2 * np.pi)) % 1.0)
    return {
        "readme_bpm": readme,
        "family_best_bpm": best,
        "family_agrees": bool(best == readme),
        "free_bpm": round(free, 2),
        "free_agrees": bool(min(abs(free / (readme * m) - 1.0) for m in (0.5, 1.0, 2.0)) < 0.04),
        "length_counts": round((len(positions_m)) * readme / (60.0 * fps), 3),
        "phase_counts": round(phase if phase < 0.5 else phase - 1.0, 3),
        "coherence": round(_rayleigh(minima, weights, readme, fps), 3),
    }


def _dilate(mask: np.ndarray, frames: int) -> np.ndarray:
    if frames <= 0 or not mask.any():
        return mask
    out = mask.copy()
    for k in range(1, frames + 1):
        out[k:] |= mask[:-k]
        out[:-k] |= mask[k:]
    return out


def frame_quality(
    root: np.ndarray,
    rotations: np.ndarray,
    contacts: np.ndarray,
    fps: float,
    skeleton: Skeleton = SKELETON,
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Per-frame bad masks by criterion, and the raw per-frame measures they come from."""
    pos, glob = skeleton.fk_matrices(root, rotations)
    jitter = jitter_m(pos, fps, skeleton)
    speed = spike_speed_m_s(pos, fps)
    limb = limb_penetration_m(pos, glob)
    soles = sole_points(skeleton, root, rotations)  # (T, 2, 2, 3)
    heights = soles[..., 1]
    # A planted foot's slide from the frame before, while it was planted then too (a contact's first
    # frame is where the foot arrives, not a slide), by its least-moving sole point.
    step = np.linalg.norm(np.diff(soles[..., [0, 2]], axis=0), axis=-1).min(axis=2) * fps
    held = contacts[1:] & contacts[:-1]
    skate = np.concatenate([[False], (held & (step > SKATE_M_S)).any(axis=1)])
    below = heights.min(axis=(1, 2)) < -FLOOR_BELOW_M
    raw = {"jitter_m": jitter, "speed_m_s": speed, "limb_m": limb, "sole_min_m": heights.min(axis=(1, 2))}
    bad = {
        "jitter": jitter > JITTER_M,
        "speed_spike": speed > SPEED_SPIKE_M_S,
        "limb_through_body": limb > LIMB_THROUGH_M,
        "planted_skate": skate,
        "below_floor": below,
    }
    return bad, raw


def spike_speed_m_s(positions_m: np.ndarray, fps: float) -> np.ndarray:
    """Per frame (T,), the fastest joint relative to the hips between consecutive frames (a one-frame
    teleport shows in full; a central difference would halve it), the faster of the two steps
    touching each frame."""
    rel = positions_m - positions_m[:, :1]
    step = np.linalg.norm(np.diff(rel, axis=0), axis=-1).max(axis=1) * fps
    return np.asarray(np.maximum(np.concatenate([[0.0], step]), np.concatenate([step, [0.0]])))


def jitter_m(positions_m: np.ndarray, fps: float, skeleton: Skeleton = SKELETON) -> np.ndarray:
    """Per frame (T,), the torso's sustained frame-to-frame noise (m).

    |Δ⁴p| / √70 estimates the standard deviation of white noise on a joint's path (white noise of σ
    gives a fourth difference of σ√70). The limbs' sharp hits also make fourth differences at 30 fps,
    the torso's and head's smooth paths do not: their noise is the reconstruction's shaking. The
    median over a third of a second keeps one sharp event from counting as shaking.
    """
    torso = [skeleton.index(j) for j in JITTER_JOINTS]
    d4 = np.diff(positions_m[:, torso], n=4, axis=0)
    noise = np.linalg.norm(d4, axis=-1).max(axis=1) / np.sqrt(70.0)
    out = np.zeros(len(positions_m))
    out[2 : 2 + len(noise)] = noise
    return np.asarray(median_filter(out, size=max(1, int(round(fps / 3))) | 1, mode="nearest"))


def glitches(positions_m: np.ndarray, fps: float, skeleton: Skeleton = SKELETON) -> np.ndarray:
    """Frames (T,) whose torso shakes (:func:`jitter_m` above JITTER_M) or a joint spikes (faster than
    SPEED_SPIKE_M_S relative to the hips between consecutive frames): what the repair low-passes."""
    speed = spike_speed_m_s(positions_m, fps)
    return np.asarray((jitter_m(positions_m, fps, skeleton) > JITTER_M) | (speed > SPEED_SPIKE_M_S))


def _continuous(rotations: np.ndarray) -> np.ndarray:
    """Quaternions (T, J, 4) with each one on the same hemisphere as the frame before (q and -q are
    the same rotation; a filter over the components needs them continuous)."""
    q = rotations.copy()
    for t in range(1, len(q)):
        flip = np.einsum("ji,ji->j", q[t], q[t - 1]) < 0.0
        q[t, flip] *= -1.0
    return q


def repair_glitches(
    root: np.ndarray, rotations: np.ndarray, fps: float, skeleton: Skeleton = SKELETON
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Low-pass the stretches that shake or spike, window by window (REPAIR_WINDOWS), each pass only
    where the last still fails; returns root, rotations and the frames changed (T,).

    The filtered motion is blended in with a ramp of REPAIR_RAMP_S either side of each stretch (no
    step at its edges); quaternions are filtered as continuous components and renormalised, which
    is exact enough for the short windows used."""
    root, rot = np.asarray(root, dtype=float).copy(), _continuous(np.asarray(rotations, dtype=float))
    changed = np.zeros(len(root), dtype=bool)
    margin, ramp = int(round(BAD_MARGIN_S * fps)), max(1, int(round(REPAIR_RAMP_S * fps)))
    for window in REPAIR_WINDOWS:
        if len(root) <= window:
            break
        bad = glitches(skeleton.fk(root, rot), fps, skeleton)
        if not bad.any():
            break
        core = _dilate(bad, margin).astype(float)
        # The weight: 1 on the dilated stretch, falling linearly to 0 over ``ramp`` frames outside it.
        kernel = np.ones(2 * ramp + 1) / (2 * ramp + 1)
        weight = np.clip(np.convolve(_dilate(bad, margin + ramp).astype(float), kernel, "same"), 0, 1)
        weight = np.maximum(weight, core)
        smooth_rot = savgol_filter(rot, window, REPAIR_ORDER, axis=0, mode="interp")
        smooth_root = savgol_filter(root, window, REPAIR_ORDER, axis=0, mode="interp")
        w = weight[:, None]
        root = (1.0 - w) * root + w * smooth_root
        rot = (1.0 - w[:, :, None]) * rot + w[:, :, None] * smooth_rot
        rot /= np.linalg.norm(rot, axis=-1, keepdims=True)
        changed |= weight > 0.0
    return root, rot, changed


def prepare(path: Path, skeleton: Skeleton = SKELETON) -> Prepared:
    """Convert, clean, measure and beat-analyse one AIST++ sequence."""
    name = aistpp.parse_name(path.stem)
    if name is None:
        raise ValueError(f"{path.name}: not an AIST++ sequence name")
    motion = aistpp.read_smpl_npz(path)
    raw = aistpp.retarget_smpl(motion, skeleton)
    return prepare_motion(name, raw.root_pos, raw.rotations, float(motion.fps), skeleton)


def prepare_motion(
    name: aistpp.SequenceName,
    root_pos: np.ndarray,
    rotations: np.ndarray,
    fps: float,
    skeleton: Skeleton = SKELETON,
) -> Prepared:
    """Repair, clean, measure and beat-analyse a sequence already on Gunbu's skeleton."""
    fixed_root, fixed_rot, repaired = repair_glitches(root_pos, rotations, fps, skeleton)
    before, after = skeleton.fk(root_pos, rotations), skeleton.fk(fixed_root, fixed_rot)
    moved = np.linalg.norm((after - after[:, :1]) - (before - before[:, :1]), axis=-1).mean(axis=1)
    footing = clean_feet(fixed_root, fixed_rot, fps, skeleton)
    root, rot, contacts = footing.root_pos, footing.rotations, footing.contacts
    bad, _ = frame_quality(root, rot, contacts, fps, skeleton)
    bad["repair_moved"] = moved > REPAIR_MAX_M
    margin = int(round(BAD_MARGIN_S * fps))
    bad = {k: (v if k == "planted_skate" else _dilate(v, margin)) for k, v in bad.items()}
    pos, glob = skeleton.fk_matrices(root, rot)
    check = tempo_check(pos, name, fps)
    tempo = float(check["readme_bpm"])
    fpc = 60.0 * fps / tempo
    speeds = measures.limb_speeds(pos, fps, skeleton)
    half = np.arange(0.0, (len(pos) - 1) / fpc + 1e-9, 0.5)
    strength = measures.hit_strengths(speeds, half * fpc, fpc)
    soles = sole_points(skeleton, root, rot)
    foot_speed = np.linalg.norm(np.gradient(soles[..., [0, 2]], 1.0 / fps, axis=0), axis=-1).min(axis=2)
    return Prepared(
        name=name,
        root=root,
        rotations=rot,
        contacts=contacts,
        positions=pos,
        tempo_bpm=tempo,
        frames_per_count=fpc,
        bad=bad,
        repaired=repaired,
        hit_strength=strength,
        tempo_check=check,
        lowest_non_foot_m=lowest_body_point_m(pos, glob, FEET | {"leftLowerLeg", "rightLowerLeg"}),
        sole_heights_m=soles[..., 1].min(axis=2),
        foot_speeds_m_s=foot_speed,
        measures={"lift_max_m": float(footing.lift_m.max())},
    )
