"""dancers/NN.vrma: one dancer's whole show as a VRM Animation (``VRMC_vrm_animation`` 1.0).

A VRMA is a glTF 2.0 binary whose nodes are a humanoid skeleton in its rest pose, a T-pose facing
+z (Gunbu's skeleton is one: every rest rotation is the identity), named and mapped by VRM humanoid
bone name in the extension, with one animation: a rotation channel per moving bone and a
translation channel on the hips (stage space, metres; the hips' rest height is the standing one,
so a player such as ``@pixiv/three-vrm-animation`` scales the translation to the model's height).
Keys are reduced as in scene.glb (``export.keyframes``: within 0.5° and 2 mm of every frame) and
kept as floats, which every VRMA player reads.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pygltflib as g

from gunbu.errors import InputError
from gunbu.export.glb import ROTATION_TOLERANCE_DEG, TRANSLATION_TOLERANCE_M, save_glb
from gunbu.export.glb import _Buffer as Buffer
from gunbu.export.keyframes import continuous_quaternions, reduce_keyframes
from gunbu.motion import SKELETON, Skeleton
from gunbu.show import BakedShow

EXTENSION = "VRMC_vrm_animation"
SPEC_VERSION = "1.0"


def _skeleton_nodes(gltf: g.GLTF2, skeleton: Skeleton) -> list[int]:
    """The rest-pose joint nodes (named by VRM bone) under one scene; returns the node indices."""
    nodes = []
    for j, name in enumerate(skeleton.joint_names):
        t = [0.0, skeleton.standing_hips_height_m, 0.0] if j == 0 else skeleton.offsets_m[j]
        gltf.nodes.append(g.Node(name=name, translation=[float(v) for v in t]))
        nodes.append(len(gltf.nodes) - 1)
    for j, p in enumerate(skeleton.parents):
        if p >= 0:
            gltf.nodes[nodes[int(p)]].children.append(nodes[j])
    gltf.scenes.append(g.Scene(name="vrma", nodes=[nodes[0]]))
    return nodes


def _channel(
    anim: g.Animation, buf: Buffer, node: int, path: str, times: np.ndarray, values: np.ndarray
) -> None:
    kind = g.VEC4 if values.shape[1] == 4 else g.VEC3
    t_acc = buf.accessor(times.astype(np.float32), g.SCALAR, with_bounds=True)
    anim.samplers.append(
        g.AnimationSampler(
            input=t_acc, output=buf.accessor(values.astype(np.float32), kind), interpolation="LINEAR"
        )
    )
    anim.channels.append(
        g.AnimationChannel(
            sampler=len(anim.samplers) - 1, target=g.AnimationChannelTarget(node=node, path=path)
        )
    )


def build_vrma(baked: BakedShow, dancer: int, skeleton: Skeleton = SKELETON) -> tuple[g.GLTF2, bytes]:
    """The VRMA document of dancer ``dancer`` (0-based) and its binary chunk."""
    if not 0 <= dancer < baked.root_pos.shape[0]:
        raise InputError(f"the show has no dancer {dancer + 1}")
    gltf = g.GLTF2(asset=g.Asset(version="2.0", generator="gunbu"), scene=0)
    buf = Buffer(gltf)
    nodes = _skeleton_nodes(gltf, skeleton)
    times = np.asarray(baked.times_s, dtype=np.float64)
    anim = g.Animation(name=f"dancer_{dancer + 1:02d}", samplers=[], channels=[])

    root = baked.root_pos[dancer]
    keep = reduce_keyframes(root[:, None, :], rotation=False, tolerance=TRANSLATION_TOLERANCE_M)[0]
    _channel(anim, buf, nodes[0], "translation", times[keep], root[keep])
    q = continuous_quaternions(baked.rotations[dancer])
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    keeps = reduce_keyframes(q, rotation=True, tolerance=np.radians(ROTATION_TOLERANCE_DEG))
    for j, node in enumerate(nodes):
        _channel(anim, buf, node, "rotation", times[keeps[j]], q[keeps[j], j])
    gltf.animations.append(anim)

    gltf.extensionsUsed = [EXTENSION]
    gltf.extensions = {
        EXTENSION: {
            "specVersion": SPEC_VERSION,
            "humanoid": {
                "humanBones": {name: {"node": nodes[j]} for j, name in enumerate(skeleton.joint_names)}
            },
        }
    }
    blob = buf.blob()
    gltf.buffers.append(g.Buffer(byteLength=len(blob)))
    return gltf, blob


def write_vrma(baked: BakedShow, dancer: int, path: str | Path) -> Path:
    """Write dancer ``dancer``'s (0-based) VRM Animation to ``path``."""
    gltf, blob = build_vrma(baked, dancer)
    return save_glb(gltf, blob, path, "the VRM animation")
