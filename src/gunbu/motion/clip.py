"""A dance move as arrays: root path, local joint rotations, its count grid and its tags.

Frame ``t`` is at count ``t * tempo_bpm / (60 * fps)``; a clip of ``counts`` counts has
``round(counts * 60 * fps / tempo_bpm) + 1`` frames (both ends included, so the last frame is the
join to the next move, and the first frame of a looping move equals its last).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from gunbu.errors import DataError, InputError
from gunbu.motion.skeleton import SKELETON, Skeleton

CATEGORIES = ("step", "arm", "full_body", "accent", "turn", "jump", "travel", "idle")
FOCI = ("upper", "lower", "whole")
TRAVEL_KINDS = ("jump", "slide", "walk")
LEVELS = ("standing", "low", "floor")
TRAVEL_FAMILIES = ("walk", "step_touch", "slide", "jump")
NPZ_FORMAT = "gunbu.clip/1"


@dataclass(frozen=True)
class MoveTags:
    """What a move is, for the planner (METHOD §3.2–3.3) and the transition network (§3.6)."""

    category: str
    focus: str
    energy: float
    mirrorable: bool = True
    travels: bool = False
    travel_kind: str | None = None
    # Extra (not in API.md's minimum): a style family for the network's continuity term, and
    # whether the move ends in a pose good for the end of a song (METHOD §3.2(1): the last accent).
    style: str = "basic"
    finish: bool = False
    # Computed from captured motion (the AIST++ library, gunbu.motion.measures); the defaults say
    # "not measured" for authored moves and older user libraries, so both still load.
    genre: str | None = (
        None  # break, pop, lock, hiphop, la-hiphop, house, waack, krump, street-jazz, ballet-jazz
    )
    level: str = "standing"  # standing | low | floor (floor work: only where a show asks for it)
    travel_m: float = 0.0  # hips' displacement start -> end on the floor
    travel_dir_deg: float = 0.0  # its direction: 0 toward the audience (+z), +90 toward +x
    facing_change_deg: float = 0.0  # net turn of the hips, + = counter-clockwise seen from above
    loopable: bool | None = None  # the last pose joins the first (seam_error_m small); None: not measured
    seam_error_m: float | None = None
    travel_family: str | None = None  # walk | step_touch | slide | jump, from root speed and foot contacts
    source: str | None = None  # the captured sequence the move was cut from

    def __post_init__(self) -> None:
        if self.category not in CATEGORIES:
            raise DataError(f"move category {self.category!r} is not one of {', '.join(CATEGORIES)}")
        if self.focus not in FOCI:
            raise DataError(f"move focus {self.focus!r} is not one of {', '.join(FOCI)}")
        if not 0.0 <= float(self.energy) <= 1.0:
            raise DataError(f"move energy {self.energy} must be between 0 and 1")
        if self.travel_kind is not None and self.travel_kind not in TRAVEL_KINDS:
            raise DataError(f"travel_kind {self.travel_kind!r} is not one of {', '.join(TRAVEL_KINDS)}")
        if self.travels and self.travel_kind is None:
            raise DataError("a travelling move needs a travel_kind (jump, slide or walk)")
        if self.level not in LEVELS:
            raise DataError(f"move level {self.level!r} is not one of {', '.join(LEVELS)}")
        if self.travel_family is not None and self.travel_family not in TRAVEL_FAMILIES:
            raise DataError(
                f"travel_family {self.travel_family!r} is not one of {', '.join(TRAVEL_FAMILIES)}"
            )

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def mirrored(self) -> MoveTags:
        """The tags of the move danced with the other side: directions reflected across the
        dancer's midline (travel toward +x becomes toward -x, a left turn a right one)."""
        # + 0.0 keeps a reflected 0 from being written as -0.0.
        return replace(
            self, travel_dir_deg=-self.travel_dir_deg + 0.0, facing_change_deg=-self.facing_change_deg + 0.0
        )

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> MoveTags:
        known = {f for f in cls.__dataclass_fields__}
        unknown = sorted(set(d) - known)
        if unknown:
            raise DataError(f"unknown move tag(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
        if "category" not in d or "focus" not in d or "energy" not in d:
            raise DataError("move tags need at least category, focus and energy")
        return cls(**d)


def n_frames_for(counts: float, tempo_bpm: float, fps: float) -> int:
    """Frames of a clip of ``counts`` counts, both ends included (METHOD eq. 3 generalised: f' = 60·fps·c/T')."""
    return int(round(counts * 60.0 * fps / tempo_bpm)) + 1


@dataclass(frozen=True)
class Clip:
    """One move: ``root_pos`` (T, 3) metres (hips in stage space), ``rotations`` (T, J, 4) local xyzw."""

    name: str
    root_pos: np.ndarray
    rotations: np.ndarray
    fps: float
    counts: int
    tempo_bpm: float
    tags: MoveTags
    hits: tuple[float, ...] = field(default=())

    def __post_init__(self) -> None:
        rp = np.asarray(self.root_pos, dtype=float)
        rot = np.asarray(self.rotations, dtype=float)
        if rp.ndim != 2 or rp.shape[1] != 3:
            raise DataError(f"clip {self.name}: root_pos must be (T, 3), got {rp.shape}")
        if rot.ndim != 3 or rot.shape[0] != rp.shape[0] or rot.shape[2] != 4:
            raise DataError(
                f"clip {self.name}: rotations must be (T, J, 4) with T={rp.shape[0]}, got {rot.shape}"
            )
        if rp.shape[0] < 2:
            raise DataError(f"clip {self.name}: needs at least 2 frames")
        if not (np.isfinite(rp).all() and np.isfinite(rot).all()):
            raise DataError(f"clip {self.name}: contains NaN or infinite values")
        if self.fps <= 0 or self.tempo_bpm <= 0 or self.counts <= 0:
            raise DataError(f"clip {self.name}: fps, tempo_bpm and counts must be positive")
        object.__setattr__(self, "root_pos", rp)
        object.__setattr__(self, "rotations", rot)
        object.__setattr__(self, "hits", tuple(float(h) for h in self.hits))

    @property
    def n_frames(self) -> int:
        return int(self.root_pos.shape[0])

    @property
    def duration_s(self) -> float:
        return (self.n_frames - 1) / self.fps

    def frame_counts(self) -> np.ndarray:
        """The count position of every frame, (T,)."""
        return np.arange(self.n_frames) * self.tempo_bpm / (60.0 * self.fps)

    def joint_positions(self, skeleton: Skeleton = SKELETON) -> np.ndarray:
        return skeleton.fk(self.root_pos, self.rotations)

    def renamed(self, name: str) -> Clip:
        return replace(self, name=name)

    def mirrored(self, skeleton: Skeleton = SKELETON, name: str | None = None) -> Clip:
        """The move danced with the other side: reflect across the dancer's midline (x = 0)."""
        # Reflection M = diag(-1, 1, 1): R' = M R M, i.e. quaternion (x, y, z, w) -> (x, -y, -z, w),
        # and the left and right joints swap.
        rot = self.rotations[:, skeleton.mirror_index].copy()
        rot[..., 1] *= -1.0
        rot[..., 2] *= -1.0
        rp = self.root_pos.copy()
        rp[:, 0] *= -1.0
        return replace(
            self, name=name or f"{self.name}_mirror", root_pos=rp, rotations=rot, tags=self.tags.mirrored()
        )

    # -- the user-library format (one .npz per move) ----------------------------------------
    def save_npz(self, path: str | Path) -> Path:
        """Write the clip as one ``.npz`` (arrays + tags as JSON); read back with :meth:`load_npz`."""
        path = Path(path)
        meta = {
            "format": NPZ_FORMAT,
            "name": self.name,
            "fps": float(self.fps),
            "counts": int(self.counts),
            "tempo_bpm": float(self.tempo_bpm),
            "hits": list(self.hits),
            "tags": self.tags.to_dict(),
            "joint_names": list(SKELETON.joint_names),
        }
        with open(path, "wb") as f:
            np.savez_compressed(
                f,
                root_pos=self.root_pos,
                rotations=self.rotations,
                fps=np.float64(self.fps),
                counts=np.int64(self.counts),
                tempo_bpm=np.float64(self.tempo_bpm),
                hits=np.asarray(self.hits, dtype=float),
                meta=np.array(json.dumps(meta, sort_keys=True)),
            )
        return path

    @classmethod
    def load_npz(cls, path: str | Path) -> Clip:
        path = Path(path)
        if not path.is_file():
            raise InputError(f"{path}: no such move file")
        try:
            with np.load(path, allow_pickle=False) as z:
                meta = json.loads(str(z["meta"]))
                root_pos = np.array(z["root_pos"], dtype=float)
                rotations = np.array(z["rotations"], dtype=float)
        except (OSError, ValueError, KeyError, json.JSONDecodeError) as e:
            raise DataError(f"{path}: not a Gunbu move file ({e.__class__.__name__}: {e})") from None
        if meta.get("format") != NPZ_FORMAT:
            raise DataError(f"{path}: format {meta.get('format')!r} is not {NPZ_FORMAT}")
        names = tuple(meta.get("joint_names", SKELETON.joint_names))
        if names != SKELETON.joint_names:
            raise DataError(
                f"{path}: joints do not match Gunbu's skeleton; re-import it with gunbu import-bvh"
            )
        try:
            return cls(
                name=str(meta["name"]),
                root_pos=root_pos,
                rotations=rotations,
                fps=float(meta["fps"]),
                counts=int(meta["counts"]),
                tempo_bpm=float(meta["tempo_bpm"]),
                tags=MoveTags.from_dict(meta["tags"]),
                hits=tuple(meta.get("hits", ())),
            )
        except (KeyError, TypeError) as e:
            raise DataError(f"{path}: missing or bad field {e}") from None
        except DataError as e:
            raise DataError(f"{path}: {e}") from None
