"""AIST++ dance sequences (SMPL joint rotations) on Gunbu's skeleton.

An AIST++ sequence (Li, Yang, Ross, Kanazawa, ICCV 2021; danced for the AIST Dance Video Database,
Tsuchida et al., ISMIR 2019) is a ``.npz`` of ``poses`` (F, 24, 3): axis-angle rotations of the 24
SMPL joints, local to their parents and relative to SMPL's rest pose, ``trans`` (F, 3): the pelvis
in metres, y up, and ``fps``. SMPL's rest pose is a T-pose facing +z with every joint frame aligned
to the world, which is Gunbu's rest pose too (``gunbu.motion.skeleton``), so each SMPL joint's local
rotation turns the same bone of Gunbu's skeleton.

The conversion goes through the retargeting every other rig goes through
(:func:`gunbu.motion.retarget.retarget`, the ``smpl`` naming table): the source skeleton is SMPL's
joint tree with **Gunbu's own bone offsets** (no SMPL body model and no SMPL template constants are
used or needed), forward kinematics gives the source bones' directions and our bones are made to
point the same way; the root follows ``trans``. The feet are then put on the floor and cleaned
(:mod:`gunbu.motion.footing`).

Names follow ``g{genre}_s{situation}_c{camera}_d{dancer}_m{music}_ch{take}``; :func:`parse_name`
reads them, :func:`readme_tempo_bpm` gives the tempo of the music piece as the data set's README
reads it (piece 0-5 = 80-130 BPM, house 110-135 BPM).
"""

from __future__ import annotations

import re
import zipfile
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from gunbu.errors import InputError
from gunbu.motion import bvh
from gunbu.motion.footing import clean_feet
from gunbu.motion.retarget import Retargeted, load_mapping, retarget
from gunbu.motion.skeleton import END_SITES_M, SKELETON, Skeleton

# SMPL's joint tree (names and parents, from the data set's README): topology only, no offsets.
SMPL_JOINTS: tuple[str, ...] = (
    "pelvis",
    "left_hip",
    "right_hip",
    "spine1",
    "left_knee",
    "right_knee",
    "spine2",
    "left_ankle",
    "right_ankle",
    "spine3",
    "left_foot",
    "right_foot",
    "neck",
    "left_collar",
    "right_collar",
    "head",
    "left_shoulder",
    "right_shoulder",
    "left_elbow",
    "right_elbow",
    "left_wrist",
    "right_wrist",
    "left_hand",
    "right_hand",
)
SMPL_PARENTS: tuple[int, ...] = (
    -1,
    0,
    0,
    0,
    1,
    2,
    3,
    4,
    5,
    6,
    7,
    8,
    9,
    9,
    9,
    12,
    13,
    14,
    16,
    17,
    18,
    19,
    20,
    21,
)

# The genre codes of the names, in Gunbu's words (the --style names of issue 19).
GENRES: dict[str, str] = {
    "BR": "break",
    "PO": "pop",
    "LO": "lock",
    "MH": "hiphop",
    "LH": "la-hiphop",
    "HO": "house",
    "WA": "waack",
    "KR": "krump",
    "JS": "street-jazz",
    "JB": "ballet-jazz",
}
SITUATIONS = {"sBM": "basic", "sFM": "advanced"}
# The README's reading of the music pieces' tempi: piece k of a genre at 80 + 10k BPM (house 110 + 5k).
_TEMPO_FAMILY_BPM = {"default": (80.0, 10.0), "HO": (110.0, 5.0)}
MAX_FILE_BYTES = 64 * 1024 * 1024
MAX_FRAMES = 100_000
_NAME = re.compile(
    r"^g(?P<genre>[A-Z]{2})_(?P<situation>s[A-Z]{2})_c(?P<camera>\w+?)_d(?P<dancer>\d+)"
    r"_m(?P<music_genre>[A-Z]{2})(?P<piece>\d)_ch(?P<take>\d+)$"
)


@dataclass(frozen=True)
class SequenceName:
    """The parts of an AIST++ sequence name."""

    name: str
    genre: str  # two-letter code, e.g. "BR"
    situation: str  # "sBM" basic or "sFM" advanced
    dancer: int
    music: str  # e.g. "mBR0"
    piece: int  # 0..5
    take: int

    @property
    def genre_name(self) -> str:
        return GENRES[self.genre]

    @property
    def advanced(self) -> bool:
        return self.situation == "sFM"


def parse_name(name: str) -> SequenceName | None:
    """The parts of ``gBR_sBM_cAll_d04_mBR0_ch01`` (None when the name is not in that form)."""
    m = _NAME.match(name)
    if m is None or m["genre"] not in GENRES:
        return None
    return SequenceName(
        name=name,
        genre=m["genre"],
        situation=m["situation"],
        dancer=int(m["dancer"]),
        music=f"m{m['music_genre']}{m['piece']}",
        piece=int(m["piece"]),
        take=int(m["take"]),
    )


def readme_tempo_bpm(music_genre: str, piece: int) -> float:
    """The tempo of music piece ``piece`` (0-5) of a genre as the data set's README reads it."""
    first, step = _TEMPO_FAMILY_BPM.get(music_genre, _TEMPO_FAMILY_BPM["default"])
    return first + step * piece


def tempo_family_bpm(music_genre: str) -> tuple[float, ...]:
    """Every tempo the genre's six music pieces are danced at (README)."""
    return tuple(readme_tempo_bpm(music_genre, k) for k in range(6))


@dataclass(frozen=True)
class SmplMotion:
    """One SMPL sequence as read from the file."""

    source: str
    poses: np.ndarray  # (F, 24, 3) axis-angle, radians, local
    trans: np.ndarray  # (F, 3) pelvis, metres, y up
    fps: float

    @property
    def n_frames(self) -> int:
        return int(self.poses.shape[0])


def is_smpl_npz(path: str | Path) -> bool:
    """Whether ``path`` looks like an AIST++/SMPL ``.npz`` (a zip holding ``poses.npy``)."""
    path = Path(path)
    if path.suffix.lower() != ".npz" or not path.is_file():
        return False
    try:
        with zipfile.ZipFile(path) as z:
            return "poses.npy" in z.namelist()
    except (OSError, zipfile.BadZipFile):
        return False


def read_smpl_npz(path: str | Path) -> SmplMotion:
    """Read an AIST++ ``.npz`` (``poses``, ``trans``, ``fps``); one-line InputError on a bad file."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    if path.stat().st_size > MAX_FILE_BYTES:
        raise InputError(f"{path}: file is larger than {MAX_FILE_BYTES // 2**20} MiB; not an AIST++ sequence")
    try:
        with np.load(path, allow_pickle=False) as z:
            missing = [k for k in ("poses", "trans") if k not in z.files]
            if missing:
                raise InputError(
                    f"{path}: not an AIST++ sequence (no {' or '.join(missing)} array; "
                    "expected poses (F,24,3), trans (F,3) and fps)"
                )
            poses = np.asarray(z["poses"], dtype=float)
            trans = np.asarray(z["trans"], dtype=float)
            fps = float(z["fps"]) if "fps" in z.files else 30.0
    except InputError:
        raise
    except (OSError, ValueError, TypeError, EOFError, zipfile.BadZipFile) as e:  # TypeError: fps (2,)
        raise InputError(f"{path}: not a readable .npz file ({e.__class__.__name__})") from None
    if poses.ndim == 2 and poses.shape[1] == 72:
        poses = poses.reshape(-1, 24, 3)
    if poses.ndim != 3 or poses.shape[1:] != (24, 3):
        raise InputError(
            f"{path}: poses must be (frames, 24, 3) SMPL axis-angle rotations, got {poses.shape}"
        )
    if trans.shape != (poses.shape[0], 3):
        raise InputError(f"{path}: trans must be (frames, 3) to match poses {poses.shape}, got {trans.shape}")
    if not 2 <= poses.shape[0] <= MAX_FRAMES:
        raise InputError(f"{path}: {poses.shape[0]} frames; a sequence needs 2 to {MAX_FRAMES} frames")
    if not (np.isfinite(poses).all() and np.isfinite(trans).all()):
        raise InputError(f"{path}: poses or trans contain NaN or infinite values")
    if not (np.isfinite(fps) and 1.0 <= fps <= 1000.0):
        raise InputError(f"{path}: fps {fps:g} is not a frame rate")
    if np.abs(trans).max() > 1000.0:
        raise InputError(f"{path}: trans reaches {np.abs(trans).max():.0f}; it must be metres")
    return SmplMotion(source=str(path), poses=poses, trans=trans, fps=fps)


def source_skeleton(fps: float, source: str = "<smpl>", target: Skeleton = SKELETON) -> bvh.BvhSkeleton:
    """SMPL's joint tree with Gunbu's bone offsets (metres), as a BVH hierarchy for the retargeting.

    Each SMPL joint mapped to a Gunbu bone gets that bone's rest offset; SMPL's hand joints sit at
    Gunbu's finger tips and the head and toes get Gunbu's end sites. Channels: the pelvis has
    position and rotation, every other joint rotation (ZXY, the order :mod:`gunbu.motion.bvh`
    composes).
    """
    bone_of = {src: bone for bone, src in load_mapping("smpl").bones.items()}
    offsets = np.zeros((len(SMPL_JOINTS), 3))
    ends = np.full((len(SMPL_JOINTS), 3), np.nan)
    for j, name in enumerate(SMPL_JOINTS):
        if name in bone_of:
            offsets[j] = target.offsets_m[target.index(bone_of[name])]
        elif name in ("left_hand", "right_hand"):
            offsets[j] = END_SITES_M["leftHand" if name == "left_hand" else "rightHand"]
    for name, bone in (("head", "head"), ("left_foot", "leftToes"), ("right_foot", "rightToes")):
        ends[SMPL_JOINTS.index(name)] = END_SITES_M[bone]
    rot = ("Zrotation", "Xrotation", "Yrotation")
    channels = tuple((("Xposition", "Yposition", "Zposition", *rot) if j == 0 else rot) for j in range(24))
    return bvh.BvhSkeleton(
        names=SMPL_JOINTS,
        parents=np.array(SMPL_PARENTS, dtype=int),
        offsets=offsets,
        channels=channels,
        end_offsets=ends,
        frame_time_s=1.0 / fps,
        source=source,
    )


def motion_channels(motion: SmplMotion) -> np.ndarray:
    """The sequence as BVH channel values (F, 3 + 24·3): pelvis position, then ZXY Euler angles (°).

    Euler angles represent every rotation (at gimbal lock one angle is set to zero, the composed
    rotation is unchanged), so the rotations reach the retargeting exactly.
    """
    n = motion.n_frames
    euler = Rotation.from_rotvec(motion.poses.reshape(-1, 3)).as_euler("ZXY", degrees=True)
    return np.concatenate([motion.trans, euler.reshape(n, -1)], axis=1)


def retarget_smpl(motion: SmplMotion, target: Skeleton = SKELETON) -> Retargeted:
    """An SMPL sequence on Gunbu's skeleton through :func:`gunbu.motion.retarget.retarget`.

    The raw result: the root follows ``trans`` and the whole take is lifted onto the floor, but
    the feet are not cleaned yet (see :func:`gunbu.motion.footing.clean_feet`).
    """
    import warnings

    skel = source_skeleton(motion.fps, motion.source, target)
    with warnings.catch_warnings():
        # scipy warns at gimbal lock; the rotation is still represented exactly (see motion_channels).
        warnings.simplefilter("ignore", UserWarning)
        channels = motion_channels(motion)
    return retarget(skel, channels, load_mapping("smpl"), target)


def load_sequence(path: str | Path, target: Skeleton = SKELETON) -> Retargeted:
    """An AIST++ ``.npz`` on Gunbu's skeleton, feet cleaned: what ``gunbu retarget IN.npz`` writes."""
    raw = retarget_smpl(read_smpl_npz(path), target)
    feet = clean_feet(raw.root_pos, raw.rotations, raw.fps, target)
    return replace(raw, root_pos=feet.root_pos, rotations=feet.rotations)
