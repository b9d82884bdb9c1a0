"""The evaluation as a text table (``gunbu evaluate``) or Markdown (the benchmarks), Gunbu beside baselines."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

# (metric key, label, format, target, reference from the literature). Targets are the issue's.
ROWS: tuple[tuple[str, str, str, str, str], ...] = (
    ("bas", "beat alignment score (BAS)", "{:.3f}", ">= 0.30", "AIST++ GT 0.237, EDGE 0.233, Lodge 0.242"),
    ("pfc", "physical foot contact (PFC)", "{:.3f}", "<= 1.0", "EDGE 1.536, Bailando 1.754"),
    ("foot_skating_ratio", "foot skating ratio", "{:.1%}", "<= 5%", "FineDance GT 6.22%"),
    ("collision_frame_rate", "collision frame rate", "{:.1%}", "0", "learned models 10-36%"),
    ("crossings_per_transition", "path crossings / transition", "{:.2f}", "0", ""),
    ("crossings_total", "path crossings, total", "{:d}", "0", ""),
    ("min_center_distance_m", "min distance between dancers (m)", "{:.2f}", "", ""),
    ("min_body_gap_m", "min gap between bodies (m)", "{:.2f}", ">= 0", ""),
    ("off_stage_frame_rate", "frames with a dancer over the stage edge", "{:.1%}", "0", ""),
    ("transitions", "transitions", "{:d}", "", ""),
    ("travel_ratio", "travel / optimum travel", "{:.3f}", "1.0", ""),
    ("travel_total_m", "travel, total (m)", "{:.1f}", "", ""),
    ("travel_longest_m", "longest travel (m)", "{:.2f}", "", ""),
    ("travel_optimum_longest_m", "longest travel, optimum (m)", "{:.2f}", "", ""),
    ("accent_hit_rate", "accent hit rate", "{:.1%}", ">= 90%", ""),
    ("accent_motion_hit_rate", "accents marked by a strong stop (motion)", "{:.1%}", "", ""),
    ("accent_motion_lift", "accents marked / counts marked", "{:.2f}", "> 1", ""),
    ("formation_changes_per_section_change", "formation changes / section change", "{:.2f}", "", ""),
    ("section_changes_with_formation_change", "section changes met by a formation change", "{:.1%}", "", ""),
    ("mean_formation_length_eights", "mean formation length (eights)", "{:.1f}", ">= 2", ""),
    ("min_formation_length_eights", "shortest formation (eights)", "{:.1f}", ">= 2", ""),
    ("non_unison_eight_share", "eights not in pure unison", "{:.1%}", "", ""),
    ("distinct_moves_per_min", "distinct moves / minute", "{:.1f}", "", ""),
    ("distinct_formations", "distinct formations", "{:d}", "", ""),
    ("chorus_reuse", "chorus reuse", "{:.1%}", "", ""),
    ("stamina_max_jump_share_64", "jumps/hops, most in any 64 counts (a dancer)", "{:.1%}", "<= 15%", ""),
    ("stamina_dancers_over_jump_budget", "dancers over the jump budget", "{:d}", "0", ""),
    ("stamina_longest_hard_run_counts", "longest run of hard counts", "{:d}", "", ""),
    ("mood_energy_follows_sections", "move energy vs section intensity (Spearman)", "{:.2f}", "> 0", ""),
    ("mood_jump_travels_in_calm_sections", "jump travels into calm sections", "{:d}", "0", ""),
    ("hidden_share", "formation time with a dancer hidden (house view)", "{:.1%}", "0", ""),
    ("front_centre_dancers", "distinct front-centre dancers", "{:d}", ">= 3 (7 dancers)", ""),
    ("depth_share", "stage depth used", "{:.0%}", ">= 60%", ""),
    ("staggered_share", "transitions staggered or sequential", "{:.0%}", ">= 30%", ""),
    ("featured_spans", "featured-dancer spans", "{:d}", ">= 1 with a chorus", ""),
    ("level_eights", "eights with some dancers low, others standing", "{:d}", ">= 1", ""),
    ("canons", "canons", "{:d}", "", ""),
    ("canons_in_stage_order", "canons running in stage order", "{:d}", "all", ""),
    ("canon_offset_counts", "canon offset (counts, median)", "{:.0f}", "1, 2 or 4 by tempo", ""),
    ("light_chorus_verse_ratio", "light intensity chorus / verses", "{:.2f}", ">= 1.2", ""),
    ("floor_penetration_max_cm", "floor penetration, max (cm)", "{:.1f}", "", ""),
    ("floor_penetration_frame_share", "frames with the foot > 1 cm under the floor", "{:.1%}", "", ""),
    ("joint_limit_violation_share", "frames over a joint limit", "{:.1%}", "", ""),
    ("max_joint_angular_speed_deg_s", "max joint angular speed (deg/s)", "{:.0f}", "", ""),
    ("p99_joint_angular_speed_deg_s", "99th pct joint angular speed (deg/s)", "{:.0f}", "", ""),
)


def format_value(value: Any, fmt: str) -> str:
    if value is None:
        return "-"
    if isinstance(value, float) and not math.isfinite(value):
        return "n/a" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if "d}" in fmt:
        return fmt.format(int(value))
    return fmt.format(float(value))


def _columns(results: Mapping[str, Any], baselines: Mapping[str, Mapping[str, Any]] | None):
    cols = [("Gunbu", results)]
    for name, res in (baselines or {}).items():
        cols.append((f"{name} baseline", res))
    return cols


def table_rows(
    results: Mapping[str, Any], baselines: Mapping[str, Mapping[str, Any]] | None = None
) -> tuple[list[str], list[list[str]]]:
    cols = _columns(results, baselines)
    header = ["measure", *[c for c, _ in cols], "target", "reference"]
    rows = []
    for key, label, fmt, target, ref in ROWS:
        if not any(key in r.get("metrics", {}) for _, r in cols):
            continue
        rows.append(
            [label, *[format_value(r.get("metrics", {}).get(key), fmt) for _, r in cols], target, ref]
        )
    return header, rows


def _meta_line(results: Mapping[str, Any]) -> str:
    m = results.get("meta", {})
    title = m.get("title") or m.get("song") or m.get("source", "")
    return (
        f"{title}: {m.get('n_dancers', '?')} dancers, {m.get('duration_s', 0):.0f} s at "
        f"{m.get('fps', 0):g} fps, {m.get('tempo_bpm', 0):.0f} BPM; music beats from "
        f"{m.get('music_beats', 'counts')} ({m.get('n_music_beats', 0)})"
    )


def format_table(results: Mapping[str, Any], baselines: Mapping[str, Mapping[str, Any]] | None = None) -> str:
    """A plain-text table of the measures; ``baselines`` {name: results} add columns side by side."""
    header, rows = table_rows(results, baselines)
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    right = set(range(1, len(header) - 2))

    def line(cells: list[str]) -> str:
        return "  ".join(
            c.rjust(w) if i in right else c.ljust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        ).rstrip()

    out = [_meta_line(results), "", line(header), "  ".join("-" * w for w in widths)]
    out += [line(r) for r in rows]
    joints = results.get("per_dancer", {}).get("joints_over_limit")
    if joints:
        out += ["", "joints over their limit: " + ", ".join(joints)]
    out += diagnostic_lines(results)
    return "\n".join(out)


def _share_text(d: Mapping[str, float]) -> str:
    return ", ".join(f"{k} {v:.0%}" for k, v in d.items() if v >= 0.005) or "-"


def diagnostic_lines(results: Mapping[str, Any]) -> list[str]:
    """Where PFC and foot skating come from (Gunbu's show only)."""
    d = results.get("diagnostics") or {}
    if not d:
        return []
    return [
        "",
        "where it comes from (share by move role; frames: "
        + _share_text(d.get("frame_share_by_role", {}))
        + ")",
        "  PFC: "
        + _share_text(d.get("pfc_share_by_role", {}))
        + "; moves: "
        + _share_text(d.get("pfc_share_by_move", {})),
        "  foot skating: "
        + _share_text(d.get("skating_share_by_role", {}))
        + "; moves: "
        + _share_text(d.get("skating_share_by_move", {})),
    ]


def format_markdown(
    results: Mapping[str, Any], baselines: Mapping[str, Mapping[str, Any]] | None = None
) -> str:
    """The same table in Markdown (for docs/BENCHMARKS.md)."""
    header, rows = table_rows(results, baselines)
    out = [
        "| " + " | ".join(header) + " |",
        "|" + "|".join(["---"] + ["---:"] * (len(header) - 3) + ["---", "---"]) + "|",
    ]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def _json_safe(obj: Any) -> Any:
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, Mapping):
        return {str(k): _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, np.generic | np.ndarray):  # numpy scalars (and one-element arrays)
        return _json_safe(obj.item())
    return obj


def to_json(results: Mapping[str, Any]) -> str:
    """Sorted, indented JSON; NaN and infinities become null."""
    return json.dumps(_json_safe(results), sort_keys=True, indent=2, ensure_ascii=False)
