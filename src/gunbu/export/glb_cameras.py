"""The cameras of scene.glb: ``camera_audience``, ``camera_top`` and ``camera_sections``.

``camera_audience`` stands in the audience square to the stage and frames the whole floor;
``camera_top`` looks down on it from above, tilted a little so the front edge reads as "down" (the
viewer's two presets); ``camera_sections`` cuts at every section of the song to a framing of the
group that holds every dancer all through the section (:func:`gunbu.export.framing.section_framing`),
a STEP-interpolated channel of the ``show`` animation. All are glTF perspective cameras with the
framing's view angle and aspect (``gunbu/data/export/framing.toml``); a glTF camera looks down its
node's −z.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pygltflib as g

from gunbu.choreo.model import Plan
from gunbu.export.framing import FramingParams, frame_extent, framing_params, section_framing
from gunbu.lighting.rig import look_rotation
from gunbu.show import BakedShow

Z_NEAR_M, Z_FAR_M = 0.1, 200.0


def camera_rotation(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Quaternions (K, 4) xyzw turning a camera's −z from ``eye`` towards ``target`` (rows), its +y
    as near world up as it can (the spots' :func:`gunbu.lighting.rig.look_rotation`)."""
    return look_rotation(np.atleast_2d(target) - np.atleast_2d(eye))


def _camera_node(gltf: g.GLTF2, name: str, eye: np.ndarray, target: np.ndarray, p: FramingParams) -> int:
    gltf.cameras.append(
        g.Camera(
            name=name,
            type="perspective",
            perspective=g.Perspective(
                yfov=float(np.radians(p.fov_deg)), aspectRatio=float(p.aspect), znear=Z_NEAR_M, zfar=Z_FAR_M
            ),
        )
    )
    gltf.nodes.append(
        g.Node(
            name=name,
            camera=len(gltf.cameras) - 1,
            translation=[float(v) for v in eye],
            rotation=[float(v) for v in camera_rotation(eye, target)[0]],
        )
    )
    return len(gltf.nodes) - 1


def _top_view(width_m: float, depth_m: float, p: FramingParams) -> tuple[np.ndarray, np.ndarray]:
    tan = np.tan(np.radians(p.fov_deg) / 2)
    height = max(depth_m * 0.62 / tan, width_m * 0.6 / (tan * p.aspect)) + 1.0
    return np.array([0.0, height, depth_m * 0.18]), np.zeros(3)


def add_cameras(gltf: g.GLTF2, buf: Any, anim: g.Animation, baked: BakedShow, plan: Plan) -> list[int]:
    """Add the three camera nodes (and the section camera's channels to ``anim``); return the nodes."""
    p = framing_params()
    width, depth = float(plan.stage.width_m), float(plan.stage.depth_m)
    stage = frame_extent(np.array([[-width / 2, width / 2, -depth / 2, depth / 2]]), p)
    nodes = [_camera_node(gltf, "camera_audience", stage.eye[0], stage.target[0], p)]
    nodes.append(_camera_node(gltf, "camera_top", *_top_view(width, depth, p), p))

    starts = sorted({0.0, *(float(s.start_s) for s in plan.music.sections)})
    duration = float(baked.times_s[-1])
    starts = [s for s in starts if s < duration] or [0.0]
    spans = list(zip(starts, [*starts[1:], duration], strict=True))
    cuts = section_framing(baked.root_pos, float(baked.fps), spans, p)
    node = _camera_node(gltf, "camera_sections", cuts.eye[0], cuts.target[0], p)
    nodes.append(node)
    if len(starts) > 1:
        times = buf.accessor(np.asarray(starts, dtype=np.float32), g.SCALAR, with_bounds=True)
        outputs = {
            "translation": buf.accessor(cuts.eye.astype(np.float32), g.VEC3),
            "rotation": buf.accessor(camera_rotation(cuts.eye, cuts.target).astype(np.float32), g.VEC4),
        }
        for path, output in outputs.items():
            anim.samplers.append(g.AnimationSampler(input=times, output=output, interpolation="STEP"))
            anim.channels.append(
                g.AnimationChannel(
                    sampler=len(anim.samplers) - 1, target=g.AnimationChannelTarget(node=node, path=path)
                )
            )
    return nodes
