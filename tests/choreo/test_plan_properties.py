"""Properties every plan has, for any song shape (hypothesis draws the songs)."""

from __future__ import annotations

from choreo_helpers import build_test_library, count_tiling, make_music
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gunbu.choreo import plan
from gunbu.choreo.checks import short_formations, unmet_accents
from gunbu.choreo.rules import default_rules
from gunbu.music.model import Repetition
from gunbu.stage import Stage

LIBRARY = build_test_library()
FEATURED = set(default_rules().formation.audience.featured_labels)
STAGE = Stage()
LABELS = ("intro", "A", "B", "chorus", "bridge", "outro")


@st.composite
def songs(draw):  # noqa: ANN001, ANN201
    sections = draw(
        st.lists(
            st.tuples(st.sampled_from(LABELS), st.sampled_from([4, 8, 12, 16, 24, 32])),
            min_size=1,
            max_size=7,
        )
    )
    n = sum(c for _, c in sections)
    accents = draw(
        st.lists(st.tuples(st.integers(0, n - 1), st.floats(0.3, 1.0)), max_size=12, unique_by=lambda a: a[0])
    )
    reps = []
    for _ in range(draw(st.integers(0, 2))):
        unit = draw(st.sampled_from([4, 8]))
        start = draw(st.integers(0, max(0, n - 2 * unit)))
        occ = tuple(range(start, min(n - unit, start + 4 * unit) + 1, unit))
        if len(occ) >= 2:
            part = draw(st.sampled_from(["melody", "rhythm"]))
            hits = (0.0, 1.0, 2.0, 2.5) if part == "rhythm" else ()
            reps.append(Repetition(unit, part, occ, hits))
    level = draw(st.floats(0.0, 1.0))
    return make_music(
        draw(st.sampled_from([80, 100, 128])),
        sections,
        accents=accents,
        repetitions=reps,
        intensity=lambda c: (level + 0.3 * ((c // 16) % 3)) % 1.0,
    )


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(music=songs(), n=st.integers(1, 9), seed=st.integers(0, 1000))
def test_any_song_gives_a_complete_plan_with_two_eight_formations(music, n, seed):
    p = plan(music, n, LIBRARY, STAGE, seed)
    assert count_tiling(p) == []
    assert short_formations(p) == [] or len(p.formations) == 1
    assert unmet_accents(p) == []
    starts = {s.start_count for s in music.sections}
    for t in p.transitions:
        # Arriving on count 1 of a section, or (METHOD §3.4, "start the travel earlier") at most half an
        # eight before it, where a strong accent's key motion is then danced in place.
        early = any(0 < c - t.end_count <= 4 for c in starts) and any(
            (sl := p.slot_at(k, t.end_count)) is not None
            and sl.role in ("accent", "individual", "group")
            and sl.start_count == t.end_count
            for k in range(p.n_dancers)
        )
        # Or later inside a featured section (the chorus) that could not change on its first count
        # or featured nobody there (gunbu.choreo.formations: late_change, step_out_within); the new
        # formation still stands its two eights (short_formations above).
        late = any(s.label in FEATURED and s.start_count < t.end_count < s.end_count for s in music.sections)
        assert t.end_count in starts or early or late, (t.start_count, t.end_count, t.reason)
        assert t.transition.longest_distance_m <= t.n_counts * 0.8 * 1.05 + 1e-9
        assert int(t.transition.crossings) == 0
