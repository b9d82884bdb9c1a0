"""Small test avatars written here (never downloaded): Gunbu's mannequin as a VRM 1.0 or 0.x model.

The model is the mannequin mesh skinned to a humanoid skeleton of Gunbu's proportions scaled by
``scale`` (a taller or shorter avatar), in the T-pose; a VRM 0.x model faces −z as VRM 0.x does.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pygltflib as g

from gunbu.export.glb import _Buffer, _rigid_skin
from gunbu.export.mannequin import build_mannequin
from gunbu.motion import SKELETON


def write_test_vrm(
    path: Path, scale: float = 1.0, version: str = "1.0", humanoid: bool = True, vrm: bool = True
) -> Path:
    """A valid VRM (``version`` "1.0" or "0.x") of the mannequin; ``humanoid``/``vrm`` False break it."""
    turn = np.array([-1.0, 1.0, -1.0]) if version == "0.x" else np.ones(3)  # 0.x faces −z
    gltf = g.GLTF2(asset=g.Asset(version="2.0", generator="gunbu tests"), scene=0)
    buf = _Buffer(gltf)
    joints: list[int] = []
    for j, name in enumerate(SKELETON.joint_names):
        t = [0.0, SKELETON.standing_hips_height_m, 0.0] if j == 0 else SKELETON.offsets_m[j]
        gltf.nodes.append(
            g.Node(name=f"J_{name}", translation=[float(v) for v in np.asarray(t) * scale * turn])
        )
        joints.append(len(gltf.nodes) - 1)
    for j, p in enumerate(SKELETON.parents):
        if p >= 0:
            gltf.nodes[joints[int(p)]].children.append(joints[j])

    m = build_mannequin(SKELETON)
    jw, ww = _rigid_skin(m.joints, len(m.positions))
    positions = (m.positions * scale * turn).astype(np.float32)
    normals = (m.normals * turn).astype(np.float32)
    attrs = g.Attributes(
        POSITION=buf.accessor(positions, g.VEC3, g.ARRAY_BUFFER, with_bounds=True),
        NORMAL=buf.accessor(normals, g.VEC3, g.ARRAY_BUFFER),
        JOINTS_0=buf.accessor(jw, g.VEC4, g.ARRAY_BUFFER),
        WEIGHTS_0=buf.accessor(ww, g.VEC4, g.ARRAY_BUFFER),
    )
    gltf.materials.append(
        g.Material(
            name="body", pbrMetallicRoughness=g.PbrMetallicRoughness(baseColorFactor=[0.9, 0.6, 0.3, 1])
        )
    )
    gltf.meshes.append(
        g.Mesh(
            name="body",
            primitives=[
                g.Primitive(
                    attributes=attrs,
                    indices=buf.accessor(m.indices, g.SCALAR, g.ELEMENT_ARRAY_BUFFER),
                    material=0,
                )
            ],
        )
    )
    bind = m.bind_joint_positions * scale * turn
    ibm = np.tile(np.eye(4, dtype=np.float32), (len(bind), 1, 1))
    ibm[:, :3, 3] = -bind
    gltf.skins.append(
        g.Skin(
            joints=joints, inverseBindMatrices=buf.accessor(ibm.transpose(0, 2, 1).reshape(-1, 16), g.MAT4)
        )
    )
    gltf.nodes.append(g.Node(name="body", mesh=0, skin=0))
    gltf.scenes.append(g.Scene(nodes=[joints[0], len(gltf.nodes) - 1]))

    bones = {name: joints[j] for j, name in enumerate(SKELETON.joint_names)}
    if not humanoid:
        bones = {k: v for k, v in bones.items() if k not in ("hips", "leftFoot")}
    if vrm and version == "1.0":
        gltf.extensionsUsed = ["VRMC_vrm"]
        gltf.extensions = {
            "VRMC_vrm": {
                "specVersion": "1.0",
                "meta": {
                    "name": f"gunbu test avatar x{scale:g}",
                    "authors": ["gunbu tests"],
                    "licenseUrl": "https://vrm.dev/licenses/1.0/",
                },
                "humanoid": {"humanBones": {k: {"node": v} for k, v in bones.items()}},
            }
        }
    elif vrm:
        gltf.extensionsUsed = ["VRM"]
        gltf.extensions = {
            "VRM": {
                "specVersion": "0.0",
                "meta": {"title": f"gunbu test avatar x{scale:g}", "author": "gunbu tests"},
                "humanoid": {"humanBones": [{"bone": k, "node": v} for k, v in bones.items()]},
            }
        }
    blob = buf.blob()
    gltf.buffers.append(g.Buffer(byteLength=len(blob)))
    gltf.set_binary_blob(blob)
    gltf.save_binary(str(path))
    return path
