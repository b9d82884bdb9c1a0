"""Small shows made from arrays, for testing the exporters without the planner (imported by the tests)."""

from __future__ import annotations

import json
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pygltflib
import pytest
from scipy.spatial.transform import Rotation

from gunbu.motion import SKELETON
from gunbu.music.model import Eight, MusicAnalysis, Section
from gunbu.show.bake import BakedShow
from gunbu.stage import Formation, Stage, plan_transition

REPO = Path(__file__).resolve().parents[2]
VALIDATOR_DIR = REPO / "tools" / "gltf-validate"


def music_at(tempo_bpm: float, n_counts: int, title: str = "test song") -> MusicAnalysis:
    beat = 60.0 / tempo_bpm
    counts = tuple(0.5 + i * beat for i in range(n_counts))
    half = (n_counts // 16) * 8
    sections = (
        Section("intro", 0.0, counts[half], 0, half),
        Section("chorus", counts[half], counts[-1] + beat, half, n_counts),
    )
    return MusicAnalysis(
        duration_s=counts[-1] + beat + 0.5,
        tempo_bpm=tempo_bpm,
        counts_s=counts,
        downbeats_s=counts[::4],
        eights=tuple(Eight(i, counts[i]) for i in range(0, n_counts, 8)),
        sections=sections,
        accents=(),
        repetitions=(),
        intensity=(0.5,) * n_counts,
        title=title,
        source="test.mid",
    )


@dataclass
class FakePlan:
    """What the exporters read from a Plan: dancers, stage, music, formations, transitions."""

    n_dancers: int
    stage: Stage
    music: MusicAnalysis
    formations: list
    transitions: list
    names: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Span:
    start_count: int
    end_count: int
    formation: Formation


@dataclass(frozen=True)
class TSpan:
    start_count: int
    end_count: int
    travel_move: str
    transition: object


def small_plan(n_dancers: int = 3, n_counts: int = 48, title: str = "test song") -> FakePlan:
    stage = Stage()
    music = music_at(120.0, n_counts, title)
    xs = np.linspace(-2.0, 2.0, n_dancers)
    line = Formation("line", "line", np.column_stack([xs, np.zeros(n_dancers)]))
    vee = Formation("vee", "V", np.column_stack([xs, 0.8 * np.abs(xs) - 1.0]))
    line2 = Formation("line back", "line", np.column_stack([xs, np.full(n_dancers, -1.5)]))
    t1 = plan_transition(line.positions, [vee], stage)
    t2 = plan_transition(np.asarray(t1.end), [line2], stage)
    a, b = n_counts // 3, 2 * n_counts // 3
    spans = [Span(0, a - 4, line), Span(a, b - 4, t1.formation), Span(b, n_counts, t2.formation)]
    trans = [TSpan(a - 4, a, "jump_travel", t1), TSpan(b - 4, b, "slide_travel", t2)]
    return FakePlan(n_dancers, stage, music, spans, trans)


def baked_from_arrays(n_dancers: int = 3, seconds: float = 4.0, fps: int = 30) -> BakedShow:
    """Dancers waving their left arm and swaying, each at its own place."""
    n = int(round(seconds * fps)) + 1
    t = np.arange(n) / fps
    root = np.zeros((n_dancers, n, 3))
    root[..., 1] = SKELETON.standing_hips_height_m
    rot = SKELETON.identity_rotations(n)[None].repeat(n_dancers, axis=0)
    arm = SKELETON.index("leftUpperArm")
    for k in range(n_dancers):
        root[k, :, 0] = 1.5 * (k - (n_dancers - 1) / 2) + 0.1 * np.sin(2 * np.pi * t)
        root[k, :, 2] = 0.3 * np.sin(np.pi * t / seconds)
        angle = 60.0 * np.sin(2 * np.pi * t * (1 + 0.2 * k))
        rot[k, :, arm] = Rotation.from_euler("z", angle[:, None], degrees=True).as_quat()
        # A full turn of the hips over the show: the quaternion sign flips on the way round.
        rot[k, :, 0] = Rotation.from_euler("y", np.linspace(0, 360, n)[:, None], degrees=True).as_quat()
    return BakedShow(
        fps=fps,
        times_s=t,
        root_pos=root,
        rotations=rot,
        energy_per_count=np.zeros(8),
        frame_counts=(t - 0.5) * 2,
    )


def validator_available() -> bool:
    return (VALIDATOR_DIR / "node_modules" / "gltf-validator").is_dir()


def read_glb(path: Path) -> tuple[pygltflib.GLTF2, bytes]:
    gltf = pygltflib.GLTF2().load_binary(str(path))
    return gltf, gltf.binary_blob()


def read_glb_array(gltf: pygltflib.GLTF2, blob: bytes, index: int) -> np.ndarray:
    acc = gltf.accessors[index]
    view = gltf.bufferViews[acc.bufferView]
    dtype = {
        pygltflib.FLOAT: np.float32,
        pygltflib.SHORT: np.int16,
        pygltflib.UNSIGNED_SHORT: np.uint16,
        pygltflib.UNSIGNED_BYTE: np.uint8,
    }[acc.componentType]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}[acc.type]
    start = (view.byteOffset or 0) + (acc.byteOffset or 0)
    a = np.frombuffer(blob, dtype=dtype, count=acc.count * width, offset=start).reshape(acc.count, width)
    if acc.normalized and dtype == np.int16:
        return np.maximum(a / 32767.0, -1.0)
    return a.astype(float)


def validate_glb(path: Path) -> dict:
    if not validator_available():
        pytest.skip("gltf-validator is not installed; run 'cd tools/gltf-validate && npm ci'")
    if shutil.which("node") is None:
        pytest.skip("node is not installed")
    res = subprocess.run(
        ["node", str(VALIDATOR_DIR / "validate.mjs"), str(path)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    return json.loads(res.stdout)
