"""The one humanoid skeleton every Gunbu dancer uses.

Joint names are the VRM humanoid bone names (DESIGN.md) so that export to VRM, Mixamo-style rigs
and BVH is a rename. Proportions are those of a 1.7 m adult dancer (hips ≈ 0.95 m above the floor).

Rest pose (all local rotations identity): a **T-pose** facing the audience (+z), y up, the left arm
along +x (the dancer's left is the audience's right), the right arm along −x, legs straight down,
feet flat with the toes pointing +z. Rotations are local (relative to the parent), quaternions
(x, y, z, w) as everywhere in Gunbu.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from gunbu.errors import InputError
from gunbu.motion import quat

# (name, parent, rest offset from the parent in metres). Hips first; every parent before its child.
_BONES: tuple[tuple[str, str | None, tuple[float, float, float]], ...] = (
    ("hips", None, (0.0, 0.0, 0.0)),
    ("spine", "hips", (0.0, 0.10, 0.0)),
    ("chest", "spine", (0.0, 0.12, 0.0)),
    ("upperChest", "chest", (0.0, 0.12, 0.0)),
    ("neck", "upperChest", (0.0, 0.14, 0.0)),
    ("head", "neck", (0.0, 0.10, 0.0)),
    ("leftShoulder", "upperChest", (0.04, 0.09, 0.0)),
    ("leftUpperArm", "leftShoulder", (0.13, 0.0, 0.0)),
    ("leftLowerArm", "leftUpperArm", (0.28, 0.0, 0.0)),
    ("leftHand", "leftLowerArm", (0.25, 0.0, 0.0)),
    ("rightShoulder", "upperChest", (-0.04, 0.09, 0.0)),
    ("rightUpperArm", "rightShoulder", (-0.13, 0.0, 0.0)),
    ("rightLowerArm", "rightUpperArm", (-0.28, 0.0, 0.0)),
    ("rightHand", "rightLowerArm", (-0.25, 0.0, 0.0)),
    ("leftUpperLeg", "hips", (0.09, -0.06, 0.0)),
    ("leftLowerLeg", "leftUpperLeg", (0.0, -0.42, 0.0)),
    ("leftFoot", "leftLowerLeg", (0.0, -0.40, 0.0)),
    ("leftToes", "leftFoot", (0.0, -0.05, 0.13)),
    ("rightUpperLeg", "hips", (-0.09, -0.06, 0.0)),
    ("rightLowerLeg", "rightUpperLeg", (0.0, -0.42, 0.0)),
    ("rightFoot", "rightLowerLeg", (0.0, -0.40, 0.0)),
    ("rightToes", "rightFoot", (0.0, -0.05, 0.13)),
)

# Height of the sole under the ankle joint (leftFoot) and under the toe joint, metres: the ankle
# joint stands 7 cm above the floor, the toe joint 2 cm, when the foot is flat.
SOLE_HEIGHT_M: dict[str, float] = {
    "leftFoot": 0.07,
    "rightFoot": 0.07,
    "leftToes": 0.02,
    "rightToes": 0.02,
}

# Where a limb's end effector sits beyond its last joint (for drawing and the head top), metres.
END_SITES_M: dict[str, tuple[float, float, float]] = {
    "head": (0.0, 0.17, 0.0),
    "leftHand": (0.18, 0.0, 0.0),
    "rightHand": (-0.18, 0.0, 0.0),
    "leftToes": (0.0, 0.0, 0.06),
    "rightToes": (0.0, 0.0, 0.06),
}


def _mirror_name(name: str) -> str:
    if name.startswith("left"):
        return "right" + name[4:]
    if name.startswith("right"):
        return "left" + name[5:]
    return name


def forward_kinematics(
    parents: np.ndarray,
    root_pos: np.ndarray,
    rotations: np.ndarray,
    translations: np.ndarray,
    quaternion_products: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Forward kinematics of a joint hierarchy (parents before children): global positions (T, J, 3)
    and orientations as matrices (T, J, 3, 3).

    ``rotations`` (T, J, 4) are local quaternions (x, y, z, w); ``translations`` are each joint's
    offset from its parent, (J, 3) for a fixed skeleton or (T, J, 3) when they change per frame (a
    BVH's position channels); the roots stand at ``root_pos`` (T, 3). The rotations are composed as
    matrices with batched numpy matmuls (scipy's quaternion product costs ~1 µs per element, a matmul
    a few ns: the hot paths run over every frame of every dancer), or, with ``quaternion_products``,
    as scipy quaternion products (the same rotations to ~1e-15; see ``MoveGraph`` for why it asks).
    """
    root = np.asarray(root_pos, dtype=float)
    rot = np.asarray(rotations, dtype=float)
    trans = np.asarray(translations, dtype=float)
    n_frames, n_joints = rot.shape[0], rot.shape[1]
    if quaternion_products:
        return _fk_quaternions(parents, root, rot, trans)
    # Component-major layout: every matrix entry and coordinate is a contiguous (T,) row, so each
    # product is a few whole-array multiply-adds (a batched (T, 3, 3) matmul is five times slower).
    glob = orientations(parents, rot)
    if trans.ndim == 3:
        pos = np.empty((n_joints, 3, n_frames))
        for j in range(n_joints):  # parents come before their children
            p = int(parents[j])
            if p < 0:
                pos[j] = root.T
                continue
            np.copyto(pos[j], pos[p])
            pos[j] += np.einsum("ikt,tk->it", glob[p], trans[:, j])
    else:
        pos = positions(parents, root, glob, trans)
    return (
        np.ascontiguousarray(pos.transpose(2, 0, 1)),
        np.ascontiguousarray(glob.transpose(3, 0, 1, 2)),
    )


def _compose(gp: np.ndarray, lj: np.ndarray, out: np.ndarray) -> None:
    """``out = gp @ lj`` for component-major (3, 3, T) matrices."""
    for i in range(3):
        for k in range(3):
            np.multiply(gp[i, 0], lj[0, k], out=out[i, k])
            out[i, k] += gp[i, 1] * lj[1, k]
            out[i, k] += gp[i, 2] * lj[2, k]


def orientations(parents: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """Global orientations (J, 3, 3, T), component-major, of local quaternions (T, J, 4): the first
    half of :func:`forward_kinematics`. They do not depend on where the root stands, so dancers who
    dance the same rotations share them (gunbu.show.bake)."""
    local = quat.matrix_entries(np.asarray(rotations, dtype=float).transpose(1, 0, 2))  # (3, 3, J, T)
    n_joints = local.shape[2]
    glob = np.empty((n_joints, 3, 3, local.shape[3]))
    for j in range(n_joints):  # parents come before their children
        p = int(parents[j])
        if p < 0:
            glob[j] = local[:, :, j]
        else:
            _compose(glob[p], local[:, :, j], glob[j])
    return glob


def reoriented(
    parents: np.ndarray, glob: np.ndarray, rotations: np.ndarray, joints: Sequence[int]
) -> list[np.ndarray]:
    """:func:`orientations` after the local rotations of ``joints`` changed: those joints (and
    every joint below one) computed again, every other joint's (3, 3, T) taken from ``glob``
    (the same numbers as computing all of them again)."""
    out = list(glob)
    redo = set(joints)
    for j in range(len(out)):  # parents before children
        p = int(parents[j])
        if j in redo or (p >= 0 and p in redo):
            redo.add(j)
            local = quat.matrix_entries(np.asarray(rotations[:, j], dtype=float))  # (3, 3, T)
            if p < 0:
                out[j] = local
            else:
                out[j] = np.empty_like(local)
                _compose(out[p], local, out[j])
    return out


def positions(
    parents: np.ndarray, root: np.ndarray, glob: np.ndarray | Sequence[np.ndarray], offsets: np.ndarray
) -> np.ndarray:
    """Global joint positions (J, 3, T), component-major, from the roots (T, 3), the global
    orientations of :func:`orientations` and fixed offsets (J, 3): the second half of
    :func:`forward_kinematics`."""
    root = np.asarray(root, dtype=float)
    pos = np.empty((len(parents), 3, root.shape[0]))
    for j in range(len(parents)):  # parents come before their children
        p = int(parents[j])
        if p < 0:
            pos[j] = root.T
            continue
        np.copyto(pos[j], pos[p])
        # glob[p] @ offset over the offset's non-zero components only (bones run along one axis).
        off, gp = offsets[j], glob[p]
        for c in np.nonzero(off)[0]:
            pos[j] += gp[:, c] * off[c]
    return pos


def _fk_quaternions(
    parents: np.ndarray, root: np.ndarray, rot: np.ndarray, trans: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    n_frames, n_joints = rot.shape[0], rot.shape[1]
    pos = np.empty((n_frames, n_joints, 3))
    glob: list[Rotation] = []
    for j in range(n_joints):
        local = Rotation.from_quat(rot[:, j])
        p = int(parents[j])
        if p < 0:
            pos[:, j] = root
            glob.append(local)
            continue
        offset = trans[:, j] if trans.ndim == 3 else np.tile(trans[j], (n_frames, 1))
        pos[:, j] = pos[:, p] + glob[p].apply(offset)
        glob.append(glob[p] * local)
    return pos, np.stack([g.as_matrix() for g in glob], axis=1)


@dataclass(frozen=True)
class Skeleton:
    """A joint hierarchy with rest offsets; see the module docstring for the rest pose."""

    joint_names: tuple[str, ...]
    parents: np.ndarray  # (J,) int, -1 for the root (hips)
    offsets_m: np.ndarray  # (J, 3) rest offset of each joint from its parent
    _index: dict[str, int] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._index.update({n: i for i, n in enumerate(self.joint_names)})

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    def index(self, name: str) -> int:
        """The joint index of a VRM bone name."""
        try:
            return self._index[name]
        except KeyError:
            raise InputError(
                f"unknown joint {name!r}; the skeleton has {', '.join(self.joint_names)}"
            ) from None

    @property
    def mirror_index(self) -> np.ndarray:
        """For each joint, the index of its left/right counterpart (itself on the midline)."""
        return np.array([self._index[_mirror_name(n)] for n in self.joint_names], dtype=int)

    def fk(
        self, root_pos: np.ndarray, rotations: np.ndarray, quaternion_products: bool = False
    ) -> np.ndarray:
        """Forward kinematics: global joint positions (T, J, 3) from the hips position and local rotations.

        ``root_pos`` (T, 3) is the hips position in stage space; ``rotations`` (T, J, 4) are local
        quaternions (x, y, z, w). See :func:`forward_kinematics`.
        """
        return self.fk_matrices(root_pos, rotations, quaternion_products)[0]

    def orientations(self, rotations: np.ndarray) -> np.ndarray:
        """Global orientations (J, 3, 3, T), component-major: see :func:`orientations`."""
        return orientations(self.parents, rotations)

    def positions(self, root_pos: np.ndarray, glob: np.ndarray | Sequence[np.ndarray]) -> np.ndarray:
        """Global joint positions (J, 3, T), component-major: see :func:`positions`."""
        return positions(self.parents, root_pos, glob, self.offsets_m)

    def reoriented(self, glob: np.ndarray, rotations: np.ndarray, joints: Sequence[int]) -> list[np.ndarray]:
        """``glob`` after the rotations of ``joints`` changed: see :func:`reoriented`."""
        return reoriented(self.parents, glob, rotations, joints)

    def fk_matrices(
        self, root_pos: np.ndarray, rotations: np.ndarray, quaternion_products: bool = False
    ) -> tuple[np.ndarray, np.ndarray]:
        """Global joint positions (T, J, 3) and orientations as matrices (T, J, 3, 3), in one pass."""
        root = np.asarray(root_pos, dtype=float)
        rot = np.asarray(rotations, dtype=float)
        if root.ndim != 2 or root.shape[1] != 3 or rot.shape != (root.shape[0], self.n_joints, 4):
            raise InputError(
                f"fk needs root_pos (T,3) and rotations (T,{self.n_joints},4); "
                f"got {root.shape} and {rot.shape}"
            )
        return forward_kinematics(self.parents, root, rot, self.offsets_m, quaternion_products)

    def global_rotations(self, rotations: np.ndarray) -> Rotation:
        """Global orientation of every joint, a Rotation of shape (T*J,) in (t, j) order."""
        rot = np.asarray(rotations, dtype=float)
        _, glob = forward_kinematics(self.parents, np.zeros((rot.shape[0], 3)), rot, self.offsets_m)
        return Rotation.from_matrix(glob.reshape(-1, 3, 3))

    def end_sites(self, root_pos: np.ndarray, rotations: np.ndarray) -> dict[str, np.ndarray]:
        """Positions (T, 3) of the head top, finger tips and toe tips (for drawing)."""
        pos, glob = self.fk_matrices(root_pos, rotations)
        return {
            name: pos[:, self.index(name)] + glob[:, self.index(name)] @ np.asarray(off, dtype=float)
            for name, off in END_SITES_M.items()
        }

    def identity_rotations(self, n_frames: int) -> np.ndarray:
        """Rest-pose rotations (T, J, 4)."""
        q = np.zeros((n_frames, self.n_joints, 4))
        q[..., 3] = 1.0
        return q

    @property
    def standing_hips_height_m(self) -> float:
        """Hips height that puts the soles on the floor in the rest pose."""
        foot = self.index("leftFoot")
        y = 0.0
        j = foot
        while j > 0:
            y += self.offsets_m[j, 1]
            j = int(self.parents[j])
        return -y + SOLE_HEIGHT_M["leftFoot"]


def _build() -> Skeleton:
    names = tuple(b[0] for b in _BONES)
    idx = {n: i for i, n in enumerate(names)}
    parents = np.array([-1 if b[1] is None else idx[b[1]] for b in _BONES], dtype=int)
    offsets = np.array([b[2] for b in _BONES], dtype=float)
    return Skeleton(joint_names=names, parents=parents, offsets_m=offsets)


SKELETON = _build()
