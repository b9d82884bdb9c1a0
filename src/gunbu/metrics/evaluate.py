"""``gunbu evaluate OUTDIR``: measure a generated show from its output folder alone.

The folder is read the way an outside tool would read it: ``show.json`` (gunbu.show/1) for the
music, the formations, the transitions and the moves, and ``dancers/NN.bvh`` for the motion, turned
into joint positions with Gunbu's skeleton (:data:`gunbu.motion.skeleton.SKELETON`). Nothing from
the generator's memory is used, so a baseline written into a folder is measured the same way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import gunbu.metrics.beat as beat
import gunbu.metrics.contact as contact
import gunbu.metrics.group as group
import gunbu.metrics.physical as physical
import gunbu.metrics.staging as staging
import gunbu.metrics.structure as structure
import gunbu.metrics.variety as variety
from gunbu.errors import GunbuError, InputError
from gunbu.metrics.stamina import stamina_measures
from gunbu.metrics.timeline import move_grid
from gunbu.motion import bvh
from gunbu.motion.skeleton import SKELETON
from gunbu.show import BakedShow, read_show_json

CM_PER_M = 100.0


@dataclass(frozen=True)
class DancerMotion:
    """One dancer's motion on Gunbu's skeleton: joint positions (F, J, 3) m, local rotations (F, J, 4)."""

    joints_m: np.ndarray
    rotations: np.ndarray

    @property
    def floor_xz_m(self) -> np.ndarray:
        """The hips over the floor, (F, 2) [x, z]: where the dancer stands."""
        return self.joints_m[:, 0, [0, 2]]


@dataclass(frozen=True)
class ShowData:
    doc: dict[str, Any]
    fps: float
    dancers: list[DancerMotion]
    source: str = ""


# -- reading ---------------------------------------------------------------------------------------


def read_dancer_bvh(path: Path) -> DancerMotion:
    """A dancer's BVH (centimetres, Gunbu's joint names) as joint positions and local rotations."""
    skel, motion = bvh.read_bvh(path)
    missing = [n for n in SKELETON.joint_names if n not in skel.names]
    if missing:
        raise InputError(
            f"{path}: not a Gunbu dancer BVH (no joint {missing[0]!r}); "
            "evaluate reads folders written by 'gunbu generate'"
        )
    order = [skel.names.index(n) for n in SKELETON.joint_names]
    rot = bvh.local_rotations(skel, motion)[:, order]
    root_m = bvh.local_translations(skel, motion)[:, skel.names.index(SKELETON.joint_names[0])] / CM_PER_M
    return DancerMotion(joints_m=SKELETON.fk(root_m, rot), rotations=rot)


def load_show(outdir: str | Path) -> ShowData:
    """Read an output folder; InputError when it is missing, not a show, or its files are malformed."""
    outdir = Path(outdir)
    if not outdir.exists():
        raise InputError(f"{outdir}: no such folder; give an output folder written by 'gunbu generate'")
    if not outdir.is_dir():
        raise InputError(f"{outdir}: is a file, not a folder; give the output folder of 'gunbu generate'")
    show_json = outdir / "show.json"
    if not show_json.is_file():
        raise InputError(
            f"{outdir}: no show.json, so not a Gunbu show; give a folder written by 'gunbu generate'"
        )
    doc = read_show_json(show_json)
    fps = float(doc["fps"])
    dancers = []
    for d in doc["dancers"]:
        path = outdir / d["bvh"]
        if not path.is_file():
            raise InputError(f"{path}: missing dancer BVH listed in show.json; regenerate the show")
        m = read_dancer_bvh(path)
        dancers.append(m)
    frames = {m.joints_m.shape[0] for m in dancers}
    if len(frames) > 1:
        raise InputError(
            f"{outdir}: the dancer BVH files differ in length ({sorted(frames)} frames); regenerate the show"
        )
    return ShowData(doc=doc, fps=fps, dancers=dancers, source=str(outdir))


def show_from_baked(doc: dict[str, Any], baked: BakedShow, source: str = "(in memory)") -> ShowData:
    """The same :class:`ShowData` straight from a baked show and its document, skipping the BVH round trip.

    For benchmarks over many songs; ``gunbu evaluate`` always reads the folder. The measures agree
    with the folder's to the precision of the BVH text (tests/metrics/test_evaluate_show.py).
    """
    dancers = [
        DancerMotion(joints_m=np.asarray(baked.joint_positions(k)), rotations=np.asarray(baked.rotations[k]))
        for k in range(baked.n_dancers)
    ]
    return ShowData(doc=doc, fps=float(baked.fps), dancers=dancers, source=source)


def read_beats_file(path: str | Path) -> np.ndarray:
    """Beat times (s) from a text file: one beat per line, time first (``t;beat`` CSV, TSV, or plain).

    Lines whose first field is not a number (headers, comments) are skipped.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such beats file; give a text file with one beat time (s) per line")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text file; give one beat time in seconds per line") from None
    beats = []
    for line in text.splitlines():
        fields = line.replace(";", " ").replace(",", " ").split()
        if not fields:
            continue
        try:
            t = float(fields[0])
        except ValueError:
            continue
        if math.isfinite(t):
            beats.append(t)
    if not beats:
        raise InputError(
            f"{path}: no beat times found; give one time in seconds per line (e.g. 'beat_s;beat')"
        )
    return np.sort(np.array(beats))


# -- measuring -------------------------------------------------------------------------------------


def _mean(values: list[float]) -> float:
    v = [x for x in values if x is not None and math.isfinite(x)]
    return float(np.mean(v)) if v else float("nan")


def _transition_places(doc: dict[str, Any], t: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, list | None]:
    """(start places, end places, paths or None) of a transition of show.json."""
    paths = t.get("paths")
    if paths:
        arr = [np.asarray(p, dtype=float).reshape(-1, 2) for p in paths]
        return np.array([p[0] for p in arr]), np.array([p[-1] for p in arr]), arr
    before = [f for f in doc["formations"] if f["end_count"] <= t["start_count"] + 1e-9]
    after = [f for f in doc["formations"] if f["start_count"] >= t["end_count"] - 1e-9]
    if not before or not after:
        raise InputError("show.json: a transition without paths and without formations around it")
    return np.asarray(before[-1]["positions"], float), np.asarray(after[0]["positions"], float), None


def group_measures(show: ShowData) -> dict[str, float]:
    doc = show.doc
    radius = float(doc["stage"]["body_radius_m"])
    floor = np.stack([m.floor_xz_m for m in show.dancers], axis=1) if show.dancers else np.zeros((0, 0, 2))
    crossings, totals, optima, longest, opt_longest = [], [], [], [], []
    for t in doc.get("transitions", []):
        start, end, paths = _transition_places(doc, t)
        crossings.append(
            group.path_crossings(
                paths if paths is not None else [np.vstack([a, b]) for a, b in zip(start, end, strict=True)]
            )
        )
        tr = group.travel_against_optimum(start, end, paths)
        totals.append(tr["total_m"])
        optima.append(tr["optimum_total_m"])
        longest.append(tr["longest_m"])
        opt_longest.append(tr["optimum_longest_m"])
    n_tr = len(crossings)
    has_frames = floor.size > 0 and floor.shape[1] > 1
    return {
        "transitions": n_tr,
        "crossings_total": int(sum(crossings)),
        "crossings_per_transition": float(np.mean(crossings)) if n_tr else 0.0,
        "collision_frame_rate": group.collision_frame_rate(floor, radius) if has_frames else 0.0,
        "min_center_distance_m": float(group.min_pair_distance_m(floor).min())
        if has_frames
        else float("nan"),
        "min_body_gap_m": group.min_body_gap_m(floor, radius) if has_frames else float("nan"),
        "off_stage_frame_rate": group.off_stage_frame_rate(
            floor, float(doc["stage"]["width_m"]), float(doc["stage"]["depth_m"]), radius
        )
        if floor.size
        else 0.0,
        "travel_total_m": float(sum(totals)),
        "travel_optimum_total_m": float(sum(optima)),
        "travel_ratio": float(sum(totals) / sum(optima)) if sum(optima) > 0 else float("nan"),
        "travel_longest_m": float(max(longest)) if longest else 0.0,
        "travel_optimum_longest_m": float(max(opt_longest)) if opt_longest else 0.0,
    }


def choreography_measures(doc: dict[str, Any]) -> dict[str, float]:
    music = doc["music"]
    n_counts = len(music["counts_s"])
    n = len(doc["dancers"])
    grid = move_grid(doc["moves"], n, n_counts, first_dancer=1)
    follow = structure.formation_follow_sections(music["sections"], doc["formations"])
    lengths = structure.formation_lengths_eights(doc["formations"])
    return {
        "accent_hit_rate": structure.accent_hit_rate([a["count"] for a in music["accents"]], grid),
        "formation_changes_per_section_change": follow["per_section_change"],
        "section_changes_with_formation_change": follow["section_changes_met"],
        "mean_formation_length_eights": float(lengths.mean()) if lengths.size else float("nan"),
        "min_formation_length_eights": float(lengths.min()) if lengths.size else float("nan"),
        "non_unison_eight_share": variety.non_unison_eight_share(
            grid, [e["start_count"] for e in music["eights"]]
        ),
        "distinct_moves": variety.distinct_moves(doc["moves"]),
        "distinct_moves_per_min": variety.distinct_moves_per_minute(doc["moves"], float(doc["duration_s"])),
        "distinct_formations": variety.distinct_formations(doc["formations"]),
        "chorus_reuse": variety.chorus_reuse(grid, music["sections"]),
    }


def beat_alignment(show: ShowData, music_beats_s: np.ndarray) -> float:
    """Mean over dancers of BAS against the given music beats (counts or human beats)."""
    scores = []
    for m in show.dancers:
        beats = beat.music_beats_in_span(music_beats_s, (m.joints_m.shape[0] - 1) / show.fps)
        scores.append(beat.beat_align_score(beats, beat.motion_beats_s(m.joints_m, show.fps)))
    return _mean(scores)


def _attribute(
    times_s: np.ndarray, weights: np.ndarray, counts_s: np.ndarray, labels: np.ndarray, into: dict[str, float]
) -> None:
    """Add ``weights`` to ``into[label]``, the label of the count each time falls in."""
    if times_s.size == 0 or counts_s.size == 0:
        return
    c = np.clip(
        np.floor(np.interp(times_s, counts_s, np.arange(counts_s.size), left=0)).astype(int),
        0,
        labels.size - 1,
    )
    names, codes = np.unique(labels.astype(str), return_inverse=True)
    sums = np.bincount(codes[c], weights=np.asarray(weights, dtype=float), minlength=names.size)
    for name, w in zip(names, sums, strict=True):
        if w:
            key = str(name) or "(none)"
            into[key] = into.get(key, 0.0) + float(w)


def _shares(d: dict[str, float], top: int = 0) -> dict[str, float]:
    total = sum(d.values())
    items = sorted(d.items(), key=lambda kv: (-kv[1], kv[0]))
    if top:
        items = items[:top]
    return {k: (v / total if total > 0 else 0.0) for k, v in items}


def motion_diagnostics(show: ShowData) -> dict[str, dict[str, float]]:
    """Where PFC and foot skating come from: their shares by move role and by move (top 5)."""
    doc = show.doc
    counts_s = np.asarray(doc["music"]["counts_s"], dtype=float)
    grid = move_grid(doc["moves"], len(doc["dancers"]), counts_s.size, first_dancer=1)
    pfc_role: dict[str, float] = {}
    pfc_move: dict[str, float] = {}
    skate_role: dict[str, float] = {}
    skate_move: dict[str, float] = {}
    frames_role: dict[str, float] = {}
    for k, m in enumerate(show.dancers):
        if k >= grid.n_dancers:
            break
        t, v = contact.pfc_contributions(m.joints_m, show.fps)
        _attribute(t, v, counts_s, grid.role[k], pfc_role)
        _attribute(t, v, counts_s, grid.move[k], pfc_move)
        mask = contact.skating_frames(m.joints_m, show.fps)
        ts = (np.arange(mask.size) + 1) / show.fps
        _attribute(ts, mask.astype(float), counts_s, grid.role[k], skate_role)
        _attribute(ts, mask.astype(float), counts_s, grid.move[k], skate_move)
        _attribute(ts, np.ones(mask.size), counts_s, grid.role[k], frames_role)
    return {
        "pfc_share_by_role": _shares(pfc_role),
        "pfc_share_by_move": _shares(pfc_move, 5),
        "skating_share_by_role": _shares(skate_role),
        "skating_share_by_move": _shares(skate_move, 5),
        "frame_share_by_role": _shares(frames_role),
    }


def motion_measures(
    show: ShowData, music_beats_s: np.ndarray
) -> tuple[dict[str, float], dict[str, list[Any]]]:
    fps = show.fps
    per: dict[str, list[Any]] = {"bas": [], "pfc": [], "foot_skating_ratio": []}  # and the joints over limit
    accents_s = np.array([a["t_s"] for a in show.doc["music"]["accents"]], dtype=float)
    counts_s = np.asarray(show.doc["music"]["counts_s"], dtype=float)
    accent_marked, count_marked = [], []
    pen_depth, pen_share, limit_share, w_max, w_p99 = [], [], [], [], []
    bad_joints: set[str] = set()
    for m in show.dancers:
        duration = (m.joints_m.shape[0] - 1) / fps
        beats = beat.music_beats_in_span(music_beats_s, duration)
        per["bas"].append(beat.beat_align_score(beats, beat.motion_beats_s(m.joints_m, fps)))
        per["pfc"].append(contact.pfc(m.joints_m, fps))
        per["foot_skating_ratio"].append(contact.foot_skating_ratio(m.joints_m, fps))
        acc_m, cnt_m = beat.accent_motion_hits(m.joints_m, fps, accents_s, counts_s)
        if acc_m.size:
            accent_marked.append(float(acc_m.mean()))
        if cnt_m.size:
            count_marked.append(float(cnt_m.mean()))
        pen = contact.floor_penetration(m.joints_m)
        pen_depth.append(pen["max_depth_m"])
        pen_share.append(pen["frame_share"])
        lim = physical.joint_limit_violations(m.rotations, SKELETON.joint_names)
        limit_share.append(lim["frame_share"])
        bad_joints.update(lim["joints"])
        w = physical.angular_speed_summary(m.rotations, fps)
        w_max.append(w["max_deg_s"])
        w_p99.append(w["p99_deg_s"])
    out = {
        "bas": _mean(per["bas"]),
        "pfc": _mean(per["pfc"]),
        "foot_skating_ratio": _mean(per["foot_skating_ratio"]),
        "accent_motion_hit_rate": _mean(accent_marked),
        "accent_motion_lift": (
            _mean(accent_marked) / _mean(count_marked)
            if accent_marked and _mean(count_marked) > 0
            else float("nan")
        ),
        "floor_penetration_max_cm": float(max(pen_depth) * CM_PER_M) if pen_depth else float("nan"),
        "floor_penetration_frame_share": _mean(pen_share),
        "joint_limit_violation_share": _mean(limit_share),
        "max_joint_angular_speed_deg_s": float(max(w_max)) if w_max else float("nan"),
        "p99_joint_angular_speed_deg_s": float(max(w_p99)) if w_p99 else float("nan"),
    }
    per["joints_over_limit"] = sorted(bad_joints)
    return out, per


def measure(show: ShowData, beats_s: np.ndarray | None = None, diagnostics: bool = True) -> dict[str, Any]:
    """Every measure of a loaded show; ``beats_s`` replaces the counts as the music beats.

    ``diagnostics`` adds where PFC and foot skating come from (by move role and by move).
    """
    doc = show.doc
    counts_s = np.asarray(doc["music"]["counts_s"], dtype=float)
    music_beats = counts_s if beats_s is None else np.asarray(beats_s, dtype=float)
    motion, per = motion_measures(show, music_beats)
    metrics: dict[str, Any] = {}
    metrics.update(motion)
    metrics.update(group_measures(show))
    metrics.update(choreography_measures(doc))
    metrics.update(stamina_measures(doc))
    metrics.update(staging.staging_measures(doc))
    n_frames = show.dancers[0].joints_m.shape[0] if show.dancers else int(doc.get("n_frames", 0))
    meta = {
        "source": show.source,
        "title": doc["song"].get("title", ""),
        "song": doc["song"].get("source", ""),
        "n_dancers": len(doc["dancers"]),
        "fps": show.fps,
        "n_frames": n_frames,
        "duration_s": float(doc["duration_s"]),
        "tempo_bpm": float(doc["song"].get("tempo_bpm", 0.0)),
        "music_beats": "counts" if beats_s is None else "file",
        "n_music_beats": int(beat.music_beats_in_span(music_beats, (n_frames - 1) / show.fps).size),
    }
    return {
        "format": "gunbu.evaluation/1",
        "meta": meta,
        "metrics": metrics,
        "per_dancer": per,
        "canons": staging.canon_report(doc),
        "diagnostics": motion_diagnostics(show) if diagnostics else {},
    }


def evaluate(outdir: str | Path, beats_file: str | Path | None = None) -> dict[str, Any]:
    """Measure the show in ``outdir`` (see the module docstring); ``beats_file`` gives human beats."""
    beats = read_beats_file(beats_file) if beats_file is not None else None
    show = load_show(outdir)
    try:
        return measure(show, beats)
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        if isinstance(exc, GunbuError):
            raise
        raise InputError(
            f"{outdir}: show.json lacks what the measures need ({exc.__class__.__name__}: "
            f"{exc}); regenerate the show with this version of gunbu"
        ) from None
