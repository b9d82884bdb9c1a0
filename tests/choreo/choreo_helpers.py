"""Helpers for the planner's tests (imported by the tests as ``choreo_helpers``): hand-built music analyses and a small library of real clips.

The library is made of real :class:`gunbu.motion.Clip` objects with tags chosen by the test (so a
rule's test does not depend on the built-in library's content); their poses are a still rest pose.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from gunbu.motion import SKELETON, Clip, Library, MoveTags
from gunbu.music.model import Accent, Eight, MusicAnalysis, Repetition, Section

# (name, counts, category, focus, energy, hits, extra tags)
TEST_MOVES: list[tuple[str, int, str, str, float, tuple[float, ...], dict]] = [
    ("pose_open", 2, "idle", "whole", 0.1, (0.0,), {}),
    ("pose_pickup", 3, "idle", "whole", 0.1, (0.0,), {}),
    ("bounce", 1, "idle", "whole", 0.2, (0.0,), {}),
    ("sway", 2, "step", "lower", 0.3, (0.0, 1.0), {}),
    ("step_touch", 2, "step", "lower", 0.4, (0.0, 1.0), {}),
    ("step_kick", 2, "step", "lower", 0.7, (0.0,), {}),
    ("step_drum", 4, "step", "lower", 0.6, (0.0, 0.5, 1.0, 2.0, 2.5, 3.0), {}),
    ("arm_roll", 2, "arm", "upper", 0.4, (0.0,), {}),
    ("arm_wave", 4, "arm", "upper", 0.5, (0.0, 2.0), {}),
    ("arm_punch", 1, "arm", "upper", 0.8, (0.0,), {}),
    ("hit_pose", 1, "accent", "whole", 0.8, (0.0,), {}),
    ("clap_hit", 2, "accent", "upper", 0.6, (0.0,), {}),
    ("finish_pose", 2, "accent", "whole", 0.7, (1.0,), {"finish": True}),
    ("jump_travel", 2, "travel", "whole", 0.8, (0.0,), {"travels": True, "travel_kind": "jump"}),
    ("slide_travel", 2, "travel", "lower", 0.5, (0.0,), {"travels": True, "travel_kind": "slide"}),
    ("walk_travel", 2, "travel", "lower", 0.3, (0.0,), {"travels": True, "travel_kind": "walk"}),
]


def _still_clip(name: str, counts: int, tags: MoveTags, hits: tuple[float, ...]) -> Clip:
    fps, tempo = 30.0, 120.0
    frames = int(round(counts * 60 * fps / tempo)) + 1
    root = np.tile([0.0, 0.95, 0.0], (frames, 1))
    rot = np.zeros((frames, len(SKELETON.joint_names), 4))
    rot[..., 3] = 1.0
    return Clip(name, root, rot, fps, counts, tempo, tags, hits)


def build_test_library() -> Library:
    clips = []
    for name, counts, cat, focus, energy, hits, extra in TEST_MOVES:
        tags = MoveTags(category=cat, focus=focus, energy=energy, **extra)
        clips.append(_still_clip(name, counts, tags, hits))
        if cat in ("accent", "arm"):
            clips.append(_still_clip(name + "_mirror", counts, tags, hits))
    return Library(clips)


def make_music(
    bpm: float,
    sections: Sequence[tuple[str, int]],
    accents: Sequence[tuple] = (),
    repetitions: Sequence[Repetition] = (),
    intensity: Callable[[int], float] | Sequence[float] = 0.5,
    pickup: int = 0,
    title: str = "test song",
) -> MusicAnalysis:
    """A MusicAnalysis by hand: sections as (label, counts), accents as (count, strength[, kinds])."""
    n = sum(c for _, c in sections)
    beat_s = 60.0 / bpm
    counts_s = tuple(i * beat_s for i in range(n))
    secs = []
    c = 0
    for label, length in sections:
        secs.append(Section(label, c * beat_s, (c + length) * beat_s, c, c + length))
        c += length
    eights = tuple(Eight(s, s * beat_s) for s in range(pickup, n, 8))
    accs = []
    for a in accents:
        count, strength = a[0], a[1]
        kinds = tuple(a[2]) if len(a) > 2 else ("cymbal",)
        accs.append(Accent(count * beat_s, count, kinds, strength))
    if callable(intensity):
        inten = tuple(float(intensity(i)) for i in range(n))
    elif isinstance(intensity, int | float):
        inten = (float(intensity),) * n
    else:
        inten = tuple(float(x) for x in intensity)
    return MusicAnalysis(
        duration_s=n * beat_s,
        tempo_bpm=bpm,
        counts_s=counts_s,
        downbeats_s=tuple(e.start_s for e in eights[::1]),
        eights=eights,
        sections=tuple(secs),
        accents=tuple(accs),
        repetitions=tuple(repetitions),
        intensity=inten,
        title=title,
    )


def count_tiling(plan) -> list[str]:  # noqa: ANN001
    """Problems with the rule 'each dancer has exactly one move on every count' (empty when fine)."""
    problems = []
    for k in range(plan.n_dancers):
        c = 0
        for s in plan.slots_for(k):
            if s.start_count != c:
                problems.append(f"dancer {k}: slot {s.move} starts at {s.start_count}, expected {c}")
            if s.end_count <= s.start_count:
                problems.append(f"dancer {k}: empty slot {s}")
            c = s.end_count
        if c != plan.n_counts:
            problems.append(f"dancer {k}: slots end at {c}, song has {plan.n_counts} counts")
    return problems


def random_edits(p, rng: np.random.Generator, moves: Sequence[str]) -> dict:  # noqa: ANN001
    """A gunbu.edits/1 document of random but valid pins read off the unpinned plan ``p``: a section
    relabelled and one added, a formation pinned by its shape and one dancer dragged a little, a
    dancer's move, a featured and a unison span, all clear of one another and of the travels."""
    n, n_counts = p.n_dancers, p.n_counts
    starts = [s.start_count for s in p.music.sections]
    labels = ["intro", "A", "B", "C", "chorus", "bridge", "interlude", "outro"]
    doc: dict = {"format": "gunbu.edits/1", "dancers": [{"dancer": 1, "name": "Aki"}]}
    secs = [s for s in p.music.sections if s.end_count - s.start_count >= 48]
    doc["sections"] = [{"start_count": int(rng.choice(starts)), "label": str(rng.choice(labels))}]
    if secs:
        doc["sections"].append({"start_count": secs[0].start_count + 24, "boundary": True})
    travel = np.zeros(n_counts + 8, dtype=bool)
    for t in p.transitions:
        travel[max(0, t.start_count - 2) : t.end_count + 2] = True
    long_spans = [f for f in p.formations[1:] if f.n_counts >= 40]
    formations = []
    if len(long_spans) > 1:
        f = long_spans[int(rng.integers(len(long_spans) - 1))]
        formations.append({"start_count": f.start_count, "shape": f.formation.shape})
    if len(long_spans) > 1:
        f = long_spans[-1]
        pos = f.positions
        k = int(rng.integers(n))
        for _ in range(20):
            q = np.round((pos[k] + rng.uniform(-0.5, 0.5, 2)) * 4) / 4
            others = np.delete(pos, k, axis=0)
            if (
                abs(q[0]) <= 4.5
                and abs(q[1]) <= 3.5
                and (n == 1 or np.linalg.norm(others - q, axis=1).min() >= 1.0)
            ):
                formations.append(
                    {
                        "start_count": f.start_count,
                        "shape": f.formation.pattern,
                        "positions": [{"dancer": k + 1, "x": float(q[0]), "z": float(q[1])}],
                    }
                )
                break
    doc["formations"] = formations
    free = [c for c in range(8, n_counts - 24, 8) if not travel[c : c + 16].any()]
    pinned_at = {fp["start_count"] for fp in formations}
    free = [c for c in free if not any(a - 24 <= c <= a + 16 for a in pinned_at)]
    if len(free) >= 3:
        a, b, c = (int(x) for x in sorted(rng.choice(free, size=3, replace=False)))
        if b - a >= 16 and c - b >= 16:
            doc["moves"] = [
                {
                    "dancer": int(rng.integers(n)) + 1,
                    "start_count": a + 2,
                    "move": str(rng.choice(list(moves))),
                }
            ]
            if n >= 2:
                doc["featured"] = [
                    {"start_count": b, "end_count": b + 16, "dancers": [int(rng.integers(n)) + 1]}
                ]
            doc["unison"] = [{"start_count": c, "end_count": c + 16}]
    return doc
