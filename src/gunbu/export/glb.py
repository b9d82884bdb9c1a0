"""scene.glb: the dancers as skinned mannequins, the stage floor and the ten spots, one animation.

Layout (docs/SHOW_FORMAT.md): Y up, metres, +z toward the audience. Nodes ``stage``,
``dancer_NN`` (children: the joint hierarchy named with the plain VRM humanoid bone names, rooted at
``hips``, so retargeting tools match them; the dancer's node carries the id; and the skinned mesh
``dancer_NN_mannequin``), ``spot_NN`` carrying ``KHR_lights_punctual`` spot lights, and the cameras
``camera_audience``, ``camera_top`` and ``camera_sections`` (cut to each section, framing the group:
:mod:`gunbu.export.glb_cameras`). One animation, ``show``: hips translations and joint rotations of
every dancer (sharing one time accessor), the spot rotations at their cue times and the section
camera's cuts.

Size (the GLB is also inlined in show.html): joint rotations are normalized SHORT quaternions
(allowed for rotation outputs by glTF 2.0, "animation.sampler"), half the bytes of floats; each
channel keeps only the frames it needs — per block of 8 frames the sparsest even key spacing whose
interpolation stays within 0.5° (rotations) or 2 mm (hips) of every baked frame; joints that
never move get no channel (their constant rotation sits on the node). The mesh is shared by every
dancer; only the materials (colour, number badge) differ.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pygltflib as g

from gunbu.choreo.model import Plan
from gunbu.errors import InputError
from gunbu.export.badges import badge_png
from gunbu.export.glb_cameras import add_cameras
from gunbu.export.glb_container import save_glb, save_glb_pieces  # noqa: F401 - save_glb for vrma
from gunbu.export.keyframes import Track, continuous_quaternions, reduce_keyframes, rotation_tracks
from gunbu.export.mannequin import build_mannequin
from gunbu.export.palette import dancer_label, hex_to_linear, mannequin_data
from gunbu.lighting import LightTrack
from gunbu.lighting.rig import beam_rotations, spot_by_id
from gunbu.motion import SKELETON, Skeleton
from gunbu.show import BakedShow
from gunbu.show.bake import SHARED_JOINTS
from gunbu.show.colors import dancer_color

LIGHTS_EXT = "KHR_lights_punctual"
# Spot intensity in candela (KHR_lights_punctual); the viewer rescales it from the cues' intensity.
SPOT_CANDELA = 800.0
# A joint whose rotation varies less than this (quaternion component) over the show gets no channel.
STILL_TOLERANCE = 2e-4
ROTATION_TOLERANCE_DEG = 0.5
TRANSLATION_TOLERANCE_M = 0.002


class _Buffer:
    """One binary buffer: appends arrays as 4-byte aligned buffer views and makes accessors for them."""

    def __init__(self, gltf: g.GLTF2) -> None:
        self.gltf = gltf
        self.chunks: list[bytes] = []
        self.length = 0

    def view(self, data: bytes, target: int | None = None) -> int:
        pad = (-self.length) % 4
        if pad:
            self.chunks.append(b"\0" * pad)
            self.length += pad
        self.gltf.bufferViews.append(
            g.BufferView(buffer=0, byteOffset=self.length, byteLength=len(data), target=target)
        )
        self.chunks.append(data)
        self.length += len(data)
        return len(self.gltf.bufferViews) - 1

    def accessor(
        self,
        array: np.ndarray,
        kind: str,
        target: int | None = None,
        normalized: bool = False,
        with_bounds: bool = False,
    ) -> int:
        array = np.ascontiguousarray(array)
        component = {
            np.dtype(np.float32): g.FLOAT,
            np.dtype(np.uint16): g.UNSIGNED_SHORT,
            np.dtype(np.int16): g.SHORT,
            np.dtype(np.uint8): g.UNSIGNED_BYTE,
        }[array.dtype]
        view = self.view(array.tobytes(), target)
        count = array.shape[0]
        acc = g.Accessor(
            bufferView=view,
            componentType=component,
            count=count,
            type=kind,
            normalized=True if normalized else None,
        )
        if with_bounds:
            flat = array.reshape(count, -1)
            acc.min = [float(v) for v in flat.min(axis=0)]
            acc.max = [float(v) for v in flat.max(axis=0)]
            if component != g.FLOAT:
                acc.min = [int(v) for v in acc.min]
                acc.max = [int(v) for v in acc.max]
        self.gltf.accessors.append(acc)
        return len(self.gltf.accessors) - 1

    def blob(self) -> bytes:
        data = b"".join(self.chunks)
        return data + b"\0" * ((-len(data)) % 4)


def _cue_keyframes(track: LightTrack) -> tuple[np.ndarray, np.ndarray]:
    """Strictly increasing cue times (glTF requires it) and the node rotation at each."""
    if not track.cues:
        return np.zeros(0, np.float32), np.zeros((0, 4))
    order = np.argsort([float(c.t_s) for c in track.cues], kind="stable")
    cues = [track.cues[i] for i in order]
    times = np.array([float(c.t_s) for c in cues])
    # Of cues at the same instant the last one wins (the state the light is left in).
    keep = np.concatenate([np.diff(times) > 1e-4, [True]])
    spot = spot_by_id(int(track.id))
    pans = np.array([float(c.pan_deg) for c in cues])
    tilts = np.array([float(c.tilt_deg) for c in cues])
    quats = beam_rotations(spot, pans, tilts)[keep]
    return np.maximum(times[keep], 0.0).astype(np.float32), continuous_quaternions(quats)


# -- geometry ------------------------------------------------------------------------------------


def _box(width: float, depth: float, height: float, top_y: float, z0: float = 0.0) -> tuple[np.ndarray, ...]:
    """An axis-aligned box (flat-shaded): positions, normals, indices."""
    lo = np.array([-width / 2, top_y - height, z0 - depth / 2])
    hi = np.array([width / 2, top_y, z0 + depth / 2])
    pos: list[np.ndarray] = []
    nor: list[np.ndarray] = []
    idx: list[int] = []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            n = np.zeros(3)
            n[axis] = sign
            a, b = [k for k in range(3) if k != axis]
            corners = []
            for ca, cb in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = np.where(n > 0, hi, lo).astype(float)
                p[axis] = hi[axis] if sign > 0 else lo[axis]
                p[a] = (lo, hi)[ca][a]
                p[b] = (lo, hi)[cb][b]
                corners.append(p)
            base = len(pos)
            pos += corners
            nor += [n] * 4
            e1 = corners[1] - corners[0]
            e2 = corners[2] - corners[0]
            tri = [0, 1, 2, 0, 2, 3] if np.cross(e1, e2).dot(n) > 0 else [0, 2, 1, 0, 3, 2]
            idx += [base + t for t in tri]
    return np.array(pos, np.float32), np.array(nor, np.float32), np.array(idx, np.uint16)


def _material(
    gltf: g.GLTF2,
    name: str,
    color: str,
    roughness: float = 0.6,
    texture: int | None = None,
    mask: bool = False,
) -> int:
    pbr = g.PbrMetallicRoughness(
        baseColorFactor=[*hex_to_linear(color), 1.0], metallicFactor=0.0, roughnessFactor=roughness
    )
    if texture is not None:
        pbr.baseColorFactor = [1.0, 1.0, 1.0, 1.0]
        pbr.baseColorTexture = g.TextureInfo(index=texture)
    mat = g.Material(
        name=name,
        pbrMetallicRoughness=pbr,
        alphaMode="MASK" if mask else None,
        alphaCutoff=0.5 if mask else None,
    )
    gltf.materials.append(mat)
    return len(gltf.materials) - 1


def _node(gltf: g.GLTF2, **kw: Any) -> int:
    gltf.nodes.append(g.Node(**kw))
    return len(gltf.nodes) - 1


def _add_stage(gltf: g.GLTF2, buf: _Buffer, width_m: float, depth_m: float) -> int:
    floor = mannequin_data()["floor"]
    prims = []
    for name, (w, d, h, z0), color in (
        ("floor", (width_m, depth_m, float(floor["thickness_m"]), 0.0), floor["color"]),
        # A pale strip along the front edge marks the audience side (+z) in every camera view.
        (
            "front_edge",
            (width_m, 0.06, float(floor["thickness_m"]) + 0.002, depth_m / 2 - 0.03),
            floor["front_edge_color"],
        ),
    ):
        pos, nor, idx = _box(w, d, h, 0.001 if name == "front_edge" else 0.0, z0)
        attrs = g.Attributes(
            POSITION=buf.accessor(pos, g.VEC3, g.ARRAY_BUFFER, with_bounds=True),
            NORMAL=buf.accessor(nor, g.VEC3, g.ARRAY_BUFFER),
        )
        prims.append(
            g.Primitive(
                attributes=attrs,
                indices=buf.accessor(idx, g.SCALAR, g.ELEMENT_ARRAY_BUFFER),
                material=_material(gltf, f"stage_{name}", color, roughness=0.85),
            )
        )
    gltf.meshes.append(g.Mesh(name="stage", primitives=prims))
    return _node(gltf, name="stage", mesh=len(gltf.meshes) - 1)


def _rigid_skin(joint: np.ndarray | int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """JOINTS_0 and WEIGHTS_0 of ``n`` vertices each moved by one joint alone (``joint`` per vertex)."""
    joints = np.zeros((n, 4), np.uint8)
    joints[:, 0] = joint
    weights = np.zeros((n, 4), np.float32)
    weights[:, 0] = 1.0
    return joints, weights


class _SharedMannequin:
    """Accessors of the mannequin geometry, written once and used by every dancer's mesh."""

    def __init__(self, buf: _Buffer, skeleton: Skeleton) -> None:
        m = build_mannequin(skeleton)
        joints, weights = _rigid_skin(m.joints, len(m.positions))
        self.body = g.Attributes(
            POSITION=buf.accessor(m.positions, g.VEC3, g.ARRAY_BUFFER, with_bounds=True),
            NORMAL=buf.accessor(m.normals, g.VEC3, g.ARRAY_BUFFER),
            JOINTS_0=buf.accessor(joints, g.VEC4, g.ARRAY_BUFFER),
            WEIGHTS_0=buf.accessor(weights, g.VEC4, g.ARRAY_BUFFER),
        )
        self.body_indices = buf.accessor(m.indices, g.SCALAR, g.ELEMENT_ARRAY_BUFFER)
        # Visor, gloves and shoes: the body's vertices, their own triangles, one light material.
        self.accent_indices = buf.accessor(m.accent_indices, g.SCALAR, g.ELEMENT_ARRAY_BUFFER)
        self.accent_material = _material(buf.gltf, "mannequin_accent", mannequin_data()["accent"]["color"])
        bj, bw = _rigid_skin(m.badge_joint, len(m.badge_positions))
        self.badge = g.Attributes(
            POSITION=buf.accessor(m.badge_positions, g.VEC3, g.ARRAY_BUFFER, with_bounds=True),
            NORMAL=buf.accessor(m.badge_normals, g.VEC3, g.ARRAY_BUFFER),
            TEXCOORD_0=buf.accessor(m.badge_uvs, g.VEC2, g.ARRAY_BUFFER),
            JOINTS_0=buf.accessor(bj, g.VEC4, g.ARRAY_BUFFER),
            WEIGHTS_0=buf.accessor(bw, g.VEC4, g.ARRAY_BUFFER),
        )
        self.badge_indices = buf.accessor(m.badge_indices, g.SCALAR, g.ELEMENT_ARRAY_BUFFER)
        # Rest rotations are identity, so a joint's bind matrix is a pure translation.
        ibm = np.tile(np.eye(4, dtype=np.float32), (len(m.bind_joint_positions), 1, 1))
        ibm[:, :3, 3] = -m.bind_joint_positions
        # glTF matrices are column-major: transpose each before flattening.
        self.inverse_bind = buf.accessor(ibm.transpose(0, 2, 1).reshape(-1, 16).astype(np.float32), g.MAT4)
        self.badge_px = int(mannequin_data()["badge"]["texture_px"])


def _add_dancer(
    gltf: g.GLTF2,
    buf: _Buffer,
    shared: _SharedMannequin,
    skeleton: Skeleton,
    k: int,
    first_root: np.ndarray,
    first_rot: np.ndarray,
) -> tuple[int, list[int]]:
    label = dancer_label(k)
    color = dancer_color(k)
    png = badge_png(label, color, shared.badge_px)
    gltf.images.append(g.Image(name=f"badge_{label}", mimeType="image/png", bufferView=buf.view(png)))
    gltf.textures.append(g.Texture(sampler=0, source=len(gltf.images) - 1))
    body_mat = _material(gltf, f"dancer_{label}_body", color, roughness=0.55)
    badge_mat = _material(gltf, f"dancer_{label}_badge", "#ffffff", texture=len(gltf.textures) - 1, mask=True)

    joint_nodes: list[int] = []
    for j, name in enumerate(skeleton.joint_names):
        t = first_root if j == 0 else skeleton.offsets_m[j]
        joint_nodes.append(
            _node(
                gltf,
                name=name,
                translation=[float(v) for v in t],
                rotation=[float(v) for v in first_rot[j]],
            )
        )
    for j, p in enumerate(skeleton.parents):
        if p >= 0:
            gltf.nodes[joint_nodes[int(p)]].children.append(joint_nodes[j])
    gltf.skins.append(
        g.Skin(
            name=f"dancer_{label}_skin",
            joints=joint_nodes,
            skeleton=joint_nodes[0],
            inverseBindMatrices=shared.inverse_bind,
        )
    )
    gltf.meshes.append(
        g.Mesh(
            name=f"dancer_{label}_mannequin",
            primitives=[
                g.Primitive(attributes=shared.body, indices=shared.body_indices, material=body_mat),
                g.Primitive(attributes=shared.badge, indices=shared.badge_indices, material=badge_mat),
                g.Primitive(
                    attributes=shared.body, indices=shared.accent_indices, material=shared.accent_material
                ),
            ],
        )
    )
    mesh_node = _node(
        gltf, name=f"dancer_{label}_mannequin", mesh=len(gltf.meshes) - 1, skin=len(gltf.skins) - 1
    )
    root = _node(gltf, name=f"dancer_{label}", children=[joint_nodes[0], mesh_node])
    return root, joint_nodes


def _animate_dancer(
    anim: g.Animation,
    buf: _Buffer,
    times: np.ndarray,
    joint_nodes: list[int],
    gltf: g.GLTF2,
    root_pos: np.ndarray,
    rotations: np.ndarray,
    time_accessors: dict[bytes, int],
    shared: tuple[dict[int, Track] | None, frozenset[int]] = (None, frozenset()),
) -> None:
    def time_accessor(keep: np.ndarray) -> int:
        key = np.packbits(keep).tobytes()
        if key not in time_accessors:  # channels keeping the same frames share one input accessor
            time_accessors[key] = buf.accessor(times[keep], g.SCALAR, with_bounds=True)
        return time_accessors[key]

    def channel(node: int, path: str, keep: np.ndarray, output: int) -> None:
        anim.samplers.append(
            g.AnimationSampler(input=time_accessor(keep), output=output, interpolation="LINEAR")
        )
        anim.channels.append(
            g.AnimationChannel(
                sampler=len(anim.samplers) - 1, target=g.AnimationChannelTarget(node=node, path=path)
            )
        )

    keep_root = reduce_keyframes(root_pos[:, None, :], rotation=False, tolerance=TRANSLATION_TOLERANCE_M)[0]
    channel(
        joint_nodes[0], "translation", keep_root, buf.accessor(root_pos[keep_root].astype(np.float32), g.VEC3)
    )
    tracks = rotation_tracks(rotations, STILL_TOLERANCE, np.radians(ROTATION_TOLERANCE_DEG), *shared)
    for j, (first, kept) in enumerate(tracks):
        if kept is None:
            gltf.nodes[joint_nodes[j]].rotation = [float(v) for v in first]
    for j, (keep, kept) in enumerate(tracks):
        if kept is not None:
            channel(joint_nodes[j], "rotation", keep, buf.accessor(kept, g.VEC4, normalized=True))


def _add_spot(gltf: g.GLTF2, track: LightTrack, light_index: int) -> int:
    half = np.radians(float(track.beam_angle_deg)) / 2
    outer = float(np.clip(half, 0.01, np.pi / 2 - 1e-3))
    gltf.extensions[LIGHTS_EXT]["lights"].append(
        {
            "name": f"spot_{int(track.id):02d}",
            "type": "spot",
            "color": [1.0, 1.0, 1.0],
            "intensity": SPOT_CANDELA,
            "range": 40.0,
            "spot": {"innerConeAngle": outer * 0.7, "outerConeAngle": outer},
        }
    )
    return _node(
        gltf,
        name=f"spot_{int(track.id):02d}",
        translation=[float(v) for v in track.position_m],
        extensions={LIGHTS_EXT: {"light": light_index}},
    )


def build_gltf(baked: BakedShow, plan: Plan, lights: list[LightTrack]) -> tuple[g.GLTF2, bytes]:
    """The glTF document and its binary chunk (see the module docstring for the layout)."""
    gltf, buf = _build_gltf(baked, plan, lights)
    return gltf, buf.blob()


def _build_gltf(baked: BakedShow, plan: Plan, lights: list[LightTrack]) -> tuple[g.GLTF2, _Buffer]:
    n_dancers = int(baked.root_pos.shape[0])
    if n_dancers != int(plan.n_dancers):
        raise InputError(f"the baked show has {n_dancers} dancers but the plan has {plan.n_dancers}")
    gltf = g.GLTF2(asset=g.Asset(version="2.0", generator="gunbu"), scene=0)
    gltf.samplers.append(
        g.Sampler(
            magFilter=g.LINEAR, minFilter=g.LINEAR_MIPMAP_LINEAR, wrapS=g.CLAMP_TO_EDGE, wrapT=g.CLAMP_TO_EDGE
        )
    )
    buf = _Buffer(gltf)
    scene_nodes = [_add_stage(gltf, buf, float(plan.stage.width_m), float(plan.stage.depth_m))]

    times = np.asarray(baked.times_s, dtype=np.float32)
    anim = g.Animation(name="show", samplers=[], channels=[])
    time_accessors: dict[bytes, int] = {}
    shared = _SharedMannequin(buf, SKELETON)
    caches: dict[int, dict[int, Track]] = {}  # per pose (gunbu.show.bake): the tracks its dancers share
    for k in range(n_dancers):
        root, joints = _add_dancer(
            gltf, buf, shared, SKELETON, k, baked.root_pos[k, 0], baked.rotations[k, 0]
        )
        _animate_dancer(
            anim, buf, times, joints, gltf, baked.root_pos[k], baked.rotations[k], time_accessors,
            (None if baked.pose_of is None else caches.setdefault(int(baked.pose_of[k]), {}), SHARED_JOINTS),
        )  # fmt: skip
        scene_nodes.append(root)

    if lights:
        gltf.extensions[LIGHTS_EXT] = {"lights": []}
        gltf.extensionsUsed = [LIGHTS_EXT]
        for i, track in enumerate(sorted(lights, key=lambda t: int(t.id))):
            node = _add_spot(gltf, track, i)
            scene_nodes.append(node)
            key_t, key_q = _cue_keyframes(track)
            if len(key_t) == 0:
                continue
            gltf.nodes[node].rotation = [float(v) for v in key_q[0]]
            if len(key_t) > 1:
                t_acc = buf.accessor(key_t, g.SCALAR, with_bounds=True)
                q_acc = buf.accessor(key_q.astype(np.float32), g.VEC4)
                anim.samplers.append(g.AnimationSampler(input=t_acc, output=q_acc, interpolation="LINEAR"))
                anim.channels.append(
                    g.AnimationChannel(
                        sampler=len(anim.samplers) - 1,
                        target=g.AnimationChannelTarget(node=node, path="rotation"),
                    )
                )
    scene_nodes.extend(add_cameras(gltf, buf, anim, baked, plan))
    gltf.animations.append(anim)
    gltf.scenes.append(g.Scene(name="show", nodes=scene_nodes))
    gltf.buffers.append(g.Buffer(byteLength=buf.length + (-buf.length) % 4))
    return gltf, buf


def write_glb(baked: BakedShow, plan: Plan, lights: list[LightTrack], path: str | Path) -> Path:
    """Write scene.glb (docs/SHOW_FORMAT.md) for a baked show, its plan and its light tracks."""
    gltf, buf = _build_gltf(baked, plan, lights)
    return save_glb_pieces(gltf, buf.chunks, buf.length + (-buf.length) % 4, path, "the GLB")
