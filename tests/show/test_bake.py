"""Baking: the plan becomes per-frame animation on the song's counts, at the dancers' places."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from gunbu.choreo.model import FormationSpan, MoveSlot, Plan, TransitionSpan
from gunbu.errors import DataError, InputError
from gunbu.motion import SKELETON, Clip, Library, MoveTags
from gunbu.motion.ik import sole_heights
from gunbu.music.model import Eight, MusicAnalysis, Section
from gunbu.show.bake import bake, frame_count, lerp_rotations
from gunbu.stage import Formation, Stage, plan_transition

TEMPO = 120.0
FPS = 30
ARM = SKELETON.index("leftUpperArm")
HIPS_H = SKELETON.standing_hips_height_m


def _frames(counts: int) -> np.ndarray:
    n = int(round(counts * 60 * FPS / TEMPO)) + 1
    return np.linspace(0.0, counts, n)  # the count of every frame


def wave_angle_deg(count: np.ndarray) -> np.ndarray:
    """The synthetic arm wave: the left arm swings 60° up and down once per 4 counts."""
    return 60.0 * np.sin(2 * np.pi * np.asarray(count) / 4.0)


def _clip(name: str, counts: int, arm_deg, bounce_m: float = 0.0, sway_m: float = 0.0, **tags) -> Clip:
    c = _frames(counts)
    rot = SKELETON.identity_rotations(len(c))
    rot[:, ARM] = Rotation.from_euler(
        "z", np.broadcast_to(arm_deg(c), c.shape)[:, None], degrees=True
    ).as_quat()
    root = np.zeros((len(c), 3))
    root[:, 0] = sway_m * np.sin(2 * np.pi * c / counts)
    root[:, 1] = HIPS_H + bounce_m * np.sin(np.pi * np.mod(c, 1.0)) ** 2
    defaults = dict(category="arm", focus="upper", energy=0.5)
    defaults.update(tags)
    return Clip(
        name=name,
        root_pos=root,
        rotations=rot,
        fps=FPS,
        counts=counts,
        tempo_bpm=TEMPO,
        tags=MoveTags(**defaults),
    )


@pytest.fixture(scope="module")
def library() -> Library:
    return Library(
        [
            _clip("arm_wave", 4, wave_angle_deg, sway_m=0.05),
            _clip("arms_up", 2, lambda c: np.full_like(c, 90.0)),
            _clip("still", 2, lambda c: np.zeros_like(c), category="idle", focus="whole", energy=0.0),
            # Straight legs and the hips rising mid-count: the feet leave the floor, so travel() can step.
            _clip(
                "jump_forward",
                4,
                lambda c: np.zeros_like(c),
                bounce_m=0.12,
                category="travel",
                focus="lower",
                travels=True,
                travel_kind="jump",
            ),
        ]
    )


def music_with(counts_s: list[float]) -> MusicAnalysis:
    n = len(counts_s)
    beat = counts_s[-1] - counts_s[-2]
    return MusicAnalysis(
        duration_s=counts_s[-1] + beat,
        tempo_bpm=60.0 / float(np.median(np.diff(counts_s))),
        counts_s=tuple(counts_s),
        downbeats_s=tuple(counts_s[::4]),
        eights=tuple(Eight(i, counts_s[i]) for i in range(0, n, 8)),
        sections=(Section("A", 0.0, counts_s[-1] + beat, 0, n),),
        accents=(),
        repetitions=(),
        intensity=(0.5,) * n,
        title="synthetic",
        source="synthetic.mid",
    )


def steady_music(n_counts: int = 48) -> MusicAnalysis:
    return music_with([0.5 + i * 60.0 / TEMPO for i in range(n_counts)])


def _tile(dancer: int, start: int, end: int, move: str, counts: int, role: str = "unison") -> list[MoveSlot]:
    return [MoveSlot(dancer, move, c, min(c + counts, end), role) for c in range(start, end, counts)]


def travelling_plan(music: MusicAnalysis | None = None, n: int = 3) -> Plan:
    """Line (0–16), a 4-count jump to a V (16–20), the V to the end; the arm wave elsewhere."""
    music = music or steady_music()
    stage = Stage()
    xs = np.linspace(-2.0, 2.0, n)
    line = Formation("line", "line", np.column_stack([xs, np.zeros(n)]))
    vee = Formation("vee", "V", np.column_stack([xs * 1.2, 1.0 - 0.8 * np.abs(xs)]))
    trans = plan_transition(line.positions, [vee], stage)
    slots = []
    for k in range(n):
        slots += _tile(k, 0, 16, "arm_wave", 4)
        slots += [MoveSlot(k, "jump_forward", 16, 20, "travel")]
        slots += _tile(k, 20, music.n_counts, "arm_wave", 4)
    return Plan(
        n,
        music,
        stage,
        0,
        slots,
        [FormationSpan(0, 16, line), FormationSpan(20, music.n_counts, trans.formation)],
        [TransitionSpan(16, 20, "jump_forward", trans)],
    )


@pytest.fixture(scope="module")
def plan() -> Plan:
    return travelling_plan()


@pytest.fixture(scope="module")
def baked(plan: Plan, library: Library):
    return bake(plan, library, fps=FPS)


def _frame_at(baked, count: float) -> int:
    return int(np.argmin(np.abs(baked.frame_counts - count)))


def test_frames_tile_the_whole_song(baked, plan: Plan) -> None:
    n = frame_count(plan.music.duration_s, FPS)
    assert n == math.ceil(plan.music.duration_s * FPS) + 1
    assert baked.n_frames == n and baked.times_s[-1] >= plan.music.duration_s
    assert np.allclose(np.diff(baked.times_s), 1.0 / FPS)
    assert baked.root_pos.shape == (3, n, 3)
    assert baked.rotations.shape == (3, n, SKELETON.n_joints, 4)
    assert np.all(np.diff(baked.frame_counts) > 0)
    assert np.allclose(np.linalg.norm(baked.rotations, axis=-1), 1.0)


def test_dancers_stand_at_their_formation_places_during_each_formation(baked, plan: Plan) -> None:
    for span in plan.formations:
        for count in range(span.start_count, span.end_count):
            f = _frame_at(baked, count)
            xz = baked.root_pos[:, f][:, [0, 2]]
            # The arm wave sways the hips by at most 5 cm about the dancer's place.
            assert np.abs(xz - span.positions).max() < 0.06, count


def test_travel_ends_on_the_next_formation_along_the_transition_path(baked, plan: Plan) -> None:
    t = plan.transitions[0]
    f_end = int(np.searchsorted(baked.frame_counts, t.end_count))
    assert np.abs(baked.root_pos[:, f_end][:, [0, 2]] - t.transition.end).max() < 0.06
    path = np.asarray(t.transition.position(np.linspace(0, 1, 200)))  # (200, N, 2)
    frames = np.nonzero((baked.frame_counts >= t.start_count) & (baked.frame_counts <= t.end_count))[0]
    for k in range(plan.n_dancers):
        xz = baked.root_pos[k, frames][:, [0, 2]]
        gap = np.linalg.norm(xz[:, None, :] - path[None, :, k, :], axis=-1).min(axis=1)
        assert gap.max() < 0.06
        # Moving forward along the path, not sliding at a constant speed: the jumps carry the distance.
        along = np.linalg.norm(xz - t.transition.start[k], axis=1)
        assert np.all(np.diff(along) > -1e-3)


def test_feet_never_go_below_the_floor(baked) -> None:
    for k in range(baked.n_dancers):
        assert sole_heights(SKELETON, baked.root_pos[k], baked.rotations[k]).min() > -1e-6


def test_dancers_face_the_audience(baked) -> None:
    forward = Rotation.from_quat(baked.rotations[:, :, 0].reshape(-1, 4)).apply([0.0, 0.0, 1.0])
    assert forward[:, 2].min() > 0.999


def test_moves_stay_on_the_counts_when_the_tempo_changes(library: Library) -> None:
    # The beat shortens from 0.6 s to 0.4 s over the song: the arm must still be where the move
    # puts it at each count, wherever that count falls in seconds.
    gaps = np.linspace(0.6, 0.4, 47)
    music = music_with(list(0.5 + np.concatenate([[0.0], np.cumsum(gaps)])))
    baked = bake(travelling_plan(music), library, fps=FPS)
    c = baked.frame_counts
    local = np.mod(c - 20, 4.0)
    ok = (c > 20.6) & (local > 0.55)  # inside the V's arm waves, outside the join blends
    got = Rotation.from_quat(baked.rotations[0, ok, ARM]).as_euler("xyz", degrees=True)[:, 2]
    assert np.abs(got - wave_angle_deg(local[ok])).max() < 0.5


def test_joins_are_blended_instead_of_cut(library: Library) -> None:
    music = steady_music(16)
    stage = Stage()
    place = Formation("one", "spread", np.array([[0.0, 0.0]]))
    slots = [
        MoveSlot(0, "arms_up", 0, 2, "unison"),
        MoveSlot(0, "arm_wave", 2, 6, "unison"),
        MoveSlot(0, "still", 6, 8, "fill"),
        MoveSlot(0, "arm_wave", 8, 16, "unison"),
    ]
    baked = bake(Plan(1, music, stage, 0, slots, [FormationSpan(0, 16, place)], []), library, fps=FPS)
    angle = Rotation.from_quat(baked.rotations[0, :, ARM]).as_euler("xyz", degrees=True)[:, 2]
    # A cut from arms up (90°) to the wave's start (0°) would jump 90° in one frame.
    assert np.abs(np.diff(angle)).max() < 20.0
    f = _frame_at(baked, 3.0)  # one count into the wave, well past the half-count blend
    assert abs(angle[f] - wave_angle_deg(baked.frame_counts[f] - 2)) < 0.5


def test_energy_is_higher_while_dancing_than_standing_still(library: Library) -> None:
    music = steady_music(32)
    place = Formation("one", "spread", np.array([[0.0, 0.0], [1.5, 0.0]]))
    slots = []
    for k in range(2):
        slots += _tile(k, 0, 16, "still", 2, "fill") + _tile(k, 16, 32, "arm_wave", 4)
    baked = bake(Plan(2, music, Stage(), 0, slots, [FormationSpan(0, 32, place)], []), library, fps=FPS)
    e = baked.energy_per_count
    assert e.shape == (32,)
    assert e[1:15].max() < 1e-6
    assert e[17:31].min() > 0.05


def test_cached_joint_positions_equal_skeleton_fk(baked) -> None:
    for k in range(baked.n_dancers):
        assert np.allclose(
            baked.joint_positions(k), SKELETON.fk(baked.root_pos[k], baked.rotations[k]), atol=1e-9
        )


@settings(max_examples=60, deadline=None)
@given(
    axis=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1),
    step_deg=st.floats(0.0, 10.0),
    a=st.floats(0.0, 1.0),
    seed=st.integers(0, 1000),
)
def test_eq4_interpolation_matches_slerp_between_neighbouring_frames(axis, step_deg, a, seed) -> None:
    q0 = Rotation.random(random_state=seed)
    q1 = Rotation.from_rotvec(np.radians(step_deg) * np.array(axis) / np.linalg.norm(axis)) * q0
    want = Slerp([0.0, 1.0], Rotation.concatenate([q0, q1]))([a])
    sign = -1.0 if seed % 2 else 1.0  # either sign of the same rotation
    got = lerp_rotations(q0.as_quat()[None, None], sign * q1.as_quat()[None, None], np.array([a]))[0, 0]
    assert np.degrees((Rotation.from_quat(got) * want.inv()).magnitude()[0]) < 0.01


def test_a_plan_whose_moves_leave_a_gap_is_refused(library: Library) -> None:
    music = steady_music(16)
    place = Formation("one", "spread", np.array([[0.0, 0.0]]))
    slots = [MoveSlot(0, "arm_wave", 0, 4, "unison"), MoveSlot(0, "arm_wave", 8, 16, "unison")]
    with pytest.raises(DataError, match="do not tile"):
        bake(Plan(1, music, Stage(), 0, slots, [FormationSpan(0, 16, place)], []), library)


def test_a_move_missing_from_the_library_is_refused(library: Library) -> None:
    music = steady_music(8)
    place = Formation("one", "spread", np.array([[0.0, 0.0]]))
    with pytest.raises(InputError, match="moonwalk"):
        bake(
            Plan(
                1,
                music,
                Stage(),
                0,
                [MoveSlot(0, "moonwalk", 0, 8, "unison")],
                [FormationSpan(0, 8, place)],
                [],
            ),
            library,
        )


@pytest.mark.parametrize("fps", [0, -5, 30.5, 1000])
def test_bad_frame_rates_are_refused(plan: Plan, library: Library, fps) -> None:
    with pytest.raises(InputError, match="fps"):
        bake(plan, library, fps=fps)


def test_first_pass_roots_are_the_poses_roots(plan: Plan, library: Library) -> None:
    """The first pass reads only the roots (issue 17): the same numbers as the whole pose's."""
    from gunbu.show.bake import Sources, _reading, frame_song_counts

    music = plan.music
    times = np.arange(frame_count(music.duration_s, 30)) / 30
    counts = frame_song_counts(music.counts_s, music.tempo_bpm, times)
    sources = Sources(library, music.tempo_bpm, 30)
    for k in range(plan.n_dancers):
        reading = _reading(plan, k, sources, counts)
        assert np.array_equal(reading.roots(), reading.pose()[1])


def test_a_show_baked_in_two_processes_has_the_same_numbers(
    plan: Plan, library: Library, monkeypatch
) -> None:
    """A long show's second pass is split between this process and a forked one (issue 17)."""
    import gunbu.show.feet as feet
    from gunbu.forked import Forked, can_fork

    alone = bake(plan, library, fps=FPS)  # a short show: one process
    children: list[int] = []

    class Recorded(Forked):
        def __enter__(self) -> Forked:
            super().__enter__()
            children.append(self.pid)
            return self

    monkeypatch.setattr(feet, "SPLIT_DANCER_FRAMES", 0)
    monkeypatch.setattr(feet, "Forked", Recorded)
    split = bake(plan, library, fps=FPS)
    if can_fork():
        assert len(children) == 1 and children[0] > 0
    for name in ("root_pos", "rotations", "planted", "energy_per_count", "pose_of"):
        assert np.array_equal(getattr(split, name), getattr(alone, name)), name
