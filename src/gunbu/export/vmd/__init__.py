"""MMD (MikuMikuDance) export: dancers/NN.vmd on the standard bone names, camera.vmd, and a README.

:mod:`.bones` turns a baked dancer into MMD bone tracks (axes, units, A-pose arms), :mod:`.keys`
keeps the keys interpolation needs, :mod:`.camera` frames the group, :mod:`.writer` writes the bytes.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

from gunbu.errors import InputError
from gunbu.export.vmd.bones import MMD_BONES, MOVING_BONES, dancer_tracks, levers_m
from gunbu.export.vmd.camera import camera_keys
from gunbu.export.vmd.keys import CURVES, reduce_keys
from gunbu.export.vmd.params import mmd_params
from gunbu.export.vmd.writer import BONE_KEY, bone_records, write_vmd
from gunbu.show import BakedShow

CAMERA_MODEL_NAME = "カメラ・照明"  # the name MMD gives a camera motion
README_NAME = "README.txt"


def dancer_records(baked: BakedShow, dancer: int) -> np.ndarray:
    """The VMD bone records of the 0-based ``dancer``: every bone's reduced keys, bone by bone."""
    n = baked.n_dancers
    if not 0 <= int(dancer) < n:
        raise InputError(f"dancer {dancer} is not in the show (dancers 0..{n - 1})")
    p = mmd_params()
    tracks = dancer_tracks(
        baked.root_pos[dancer], baked.rotations[dancer], baked.fps, p.unit_m, p.arm_a_pose_deg, p.fps
    )
    levers = levers_m()
    pos_tol = p.keys.position_tolerance_m / p.unit_m
    family = CURVES if p.keys.eased_curves else CURVES[:1]
    records = []
    for bone in MMD_BONES:
        tr = tracks[bone]
        angle_tol = p.keys.lever_tolerance_m / levers[bone]
        keys, chosen = reduce_keys(
            tr.position, tr.rotation, pos_tol if bone in MOVING_BONES else np.inf, angle_tol, family
        )
        control = np.array(family)[chosen]
        records.append(bone_records(bone, keys, tr.position[keys], tr.rotation[keys], control))
    return np.concatenate(records) if records else np.zeros(0, BONE_KEY)


def write_dancer_vmd(baked: BakedShow, dancer: int, path: str | Path) -> Path:
    """dancers/NN.vmd: the 0-based ``dancer``'s whole show on the standard MMD bones."""
    return write_vmd(path, mmd_params().model_name, bones=dancer_records(baked, dancer))


def write_camera_vmd(baked: BakedShow, path: str | Path) -> Path:
    """camera.vmd: an audience camera that frames the group and follows the formation."""
    return write_vmd(path, CAMERA_MODEL_NAME, camera=camera_keys(baked.root_pos, baked.fps, mmd_params()))


def write_mmd_readme(folder: str | Path) -> Path:
    """dancers/README.txt: how to load the VMD files in MikuMikuDance, MMM and Blender."""
    text = resources.files("gunbu").joinpath("data/export/mmd_readme.txt").read_text(encoding="utf-8")
    out = Path(folder) / README_NAME
    out.write_text(text, encoding="utf-8")
    return out


__all__ = ["MMD_BONES", "dancer_records", "write_camera_vmd", "write_dancer_vmd", "write_mmd_readme"]
