"""camera.vmd's keys: the following framing of :mod:`gunbu.export.framing` in MMD's camera terms.

An MMD camera key holds the point looked at (in MMD's mirrored axes and units), the distance to it
(negative: the camera stands in front, −z, where MMD's audience is), the rotation about x, y, z in
radians and the vertical view angle. The camera stays square to the stage (no yaw or roll); looking
down by φ is a rotation of −φ about x (three.js's MMDLoader reads it so: after the mirror, the eye
is the target plus the rotated (0, 0, −distance)).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from gunbu.export.framing import following_framing, framing_params
from gunbu.export.vmd.keys import CURVES, reduce_keys
from gunbu.export.vmd.params import MmdParams
from gunbu.export.vmd.writer import CameraKeys


def camera_keys(root_pos: np.ndarray, fps: float, params: MmdParams) -> CameraKeys:
    """The keys of a camera that frames the dancers (``root_pos`` (N, F, 3) at ``fps``) all show long."""
    fp = framing_params()
    times, framing = following_framing(root_pos, fps, params.camera.sample_s, fp)
    offset = framing.eye - framing.target
    distance = np.linalg.norm(offset, axis=1)
    pitch = np.arctan2(offset[:, 1], np.hypot(offset[:, 0], offset[:, 2]))
    mirror = np.array([1.0, 1.0, -1.0])
    target = framing.target * mirror / params.unit_m
    dist = -distance / params.unit_m
    rotation = np.column_stack([-pitch, np.zeros(len(pitch)), np.zeros(len(pitch))])
    # keep the samples that linear interpolation needs (target and distance in one vector)
    moving = np.column_stack([target, dist])
    quats = Rotation.from_euler("x", -pitch[:, None]).as_quat()
    # camera keys are written with the linear curve
    keys, _ = reduce_keys(
        moving, quats, params.camera.tolerance_m / params.unit_m, np.radians(0.2), curves=CURVES[:1]
    )
    frames = np.round(times[keys] * params.fps).astype(np.uint32)
    return CameraKeys(
        frames=frames,
        distance=dist[keys],
        target=target[keys],
        rotation=rotation[keys],
        fov_deg=np.full(len(keys), int(round(fp.fov_deg)), dtype=np.uint32),
    )
