"""Measuring, tagging and naming one cut move (step 4 of :mod:`gunbu.motion.aist_library`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from gunbu.motion import aistpp, measures, segment
from gunbu.motion.aist_cuts import Cut, count_frame, hit_threshold, normalised_span
from gunbu.motion.aist_prepare import FPS, Prepared
from gunbu.motion.clip import MoveTags
from gunbu.motion.skeleton import SKELETON, Skeleton

SWAY_MAX_M = 0.6  # an on-the-spot move never gets farther than this from its mark


def move_tags_and_info(
    prep: Prepared, cut: Cut, skeleton: Skeleton = SKELETON
) -> tuple[MoveTags, tuple[float, ...], dict[str, Any]]:
    """The computed tags, hits and measures of one cut (see :mod:`gunbu.motion.measures`)."""
    a, b = count_frame(prep, cut.start_count), count_frame(prep, cut.start_count + cut.counts)
    root, rot = normalised_span(prep, a, b)
    pos = skeleton.fk(root, rot)
    fps = FPS
    fpc = prep.frames_per_count
    mean_speed, upper, lower = segment.motion_energies(root, rot, fps, skeleton)
    energy = float(np.clip(1.0 - np.exp(-mean_speed / segment.ENERGY_REF_M_S), 0.0, 1.0))
    share = upper / (upper + lower) if upper + lower > 0 else 0.5
    focus = (
        "upper" if share > segment.FOCUS_SPLIT[1] else "lower" if share < segment.FOCUS_SPLIT[0] else "whole"
    )
    rel = measures.body_relative(pos, rot, skeleton)
    seam = measures.seam_error_m(rel, fpc)
    mirror = measures.mirror_error_m(rel, skeleton)
    dist, direction = measures.travel_vector(root)
    excursion = measures.max_excursion_m(root)
    turn, turn_max = measures.facing_change_deg(rot, skeleton)
    level = measures.body_level(pos, prep.lowest_non_foot_m[a : b + 1], fps, skeleton.standing_hips_height_m)
    contacts = prep.contacts[a : b + 1]
    family = measures.travel_family(
        root, contacts, prep.foot_speeds_m_s[a : b + 1], prep.sole_heights_m[a : b + 1], fps, fpc
    )
    airborne = measures.airborne_frames(contacts, prep.sole_heights_m[a : b + 1], fps)
    jumps = measures.longest_run(airborne) >= segment.AIRBORNE_S * fps
    threshold = hit_threshold(prep)
    k0 = int(round(2 * cut.start_count))
    strengths = prep.hit_strength[k0 : k0 + 2 * cut.counts + 1]
    positions = np.arange(len(strengths)) / 2.0
    # Hits inside the move, its last frame excluded (that is the next move's first count).
    hits = tuple(h for h in measures.count_hits(strengths, positions, threshold) if h < cut.counts)
    if cut.kind == "accent":
        hits = (1.0,)
    travels = dist > measures.TRAVEL_MIN_M or excursion > SWAY_MAX_M
    kind = None
    if travels:
        kind = {"jump": "jump", "slide": "slide"}.get(family or "", "walk")
    still_end = float(np.linalg.norm(np.diff(rel[-int(max(2, fpc / 2)) :], axis=0), axis=-1).mean()) * fps
    category = _category(cut, travels, jumps, turn, turn_max, energy, focus)
    loopable = bool(seam < 0.05 and dist < 0.1)
    tags = MoveTags(
        category=category,
        focus=focus,
        energy=round(energy, 4),
        mirrorable=bool(mirror > 0.03),
        travels=bool(travels),
        travel_kind=kind,
        style=prep.name.genre_name,
        finish=bool(cut.kind == "accent" and still_end < 0.15),
        genre=prep.name.genre_name,
        level=level,
        travel_m=round(dist, 3),
        travel_dir_deg=round(direction, 1),
        facing_change_deg=round(turn, 1),
        loopable=loopable,
        seam_error_m=round(seam, 4),
        travel_family=family,
        source=prep.name.name,
    )
    info = {
        "kind": cut.kind,
        "eight": cut.eight,
        "count": cut.count_in_eight,
        "excursion_m": round(excursion, 3),
        "mirror_error_m": round(mirror, 4),
        "upper_share": round(share, 3),
        "mean_speed_m_s": round(mean_speed, 3),
        "still_end_m_s": round(still_end, 3),
        "hit_strength_max": round(float(strengths.max()) if len(strengths) else 0.0, 3),
    }
    return tags, hits, info


def _category(
    cut: Cut, travels: bool, jumps: bool, turn: float, turn_max: float, energy: float, focus: str
) -> str:
    """The move's category, the first that applies: accent, travel, jump, turn, idle, then by focus."""
    if cut.kind == "accent":
        return "accent"
    if travels:
        return "travel"
    if jumps:
        return "jump"
    if abs(turn) > segment.TURN_DEG or turn_max > segment.TURN_DEG + 60:
        return "turn"
    if energy < segment.IDLE_ENERGY:
        return "idle"
    return {"upper": "arm", "lower": "step", "whole": "full_body"}[focus]


def move_name(cut: Cut, name: aistpp.SequenceName) -> str:
    """Readable and stable: genre, source clip, eight, count, counts (``aist_break_fm03_d05_mbr2_e4c1_8``;
    accents end in ``_hit``; a start on the "and" after count 3 reads ``c3and``)."""
    whole = int(cut.count_in_eight)
    count = f"{whole}" if cut.count_in_eight == whole else f"{whole}and"  # the "and" after a count
    kind = "fm" if name.advanced else "bm"
    # Accents overlap the other cuts: "_hit" keeps their names apart from a piece on the same counts.
    return (
        f"aist_{name.genre_name.replace('-', '')}_{kind}{name.take:02d}_d{name.dancer:02d}_"
        f"{name.music.lower()}_e{cut.eight}c{count}_{cut.counts}" + ("_hit" if cut.kind == "accent" else "")
    )
