"""Staging measures of a show, read from ``show.json`` alone (issue 18; ``gunbu evaluate``).

- **hidden share**: the share of formation time (counts) in which some dancer is hidden from the
  front-centre seat (:func:`gunbu.stage.audience.hidden_mask`);
- **front-centre dancers**: how many different dancers stand on the front-centre place (or, in a
  formation without one, the front-centre pair) over the song;
- **depth share**: the depth of the stage the formations span over the song (front-most minus back-most
  place, over the stage's depth);
- **staggered share**: the share of transitions whose dancers do not all leave and arrive together;
- **canons**: each canon's order (the dancers by their first entry), its offset in counts, and
  whether the order runs through the stage (left→right, front→back, centre-out or their reverses);
- **featured spans**: formations in which a featured dancer stands out of the group;
- **level eights**: eights in which some dancers dance low (moves marked ``level``) while others stand;
- **light ratio**: mean light intensity (all spots) in the chorus over that in the verses, on the
  show's own section labels or on given (e.g. human) ones.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gunbu.lighting.cues import LightCue, LightTrack
from gunbu.stage import Stage
from gunbu.stage.audience import front_centre_places, hidden_mask

VERSE_LABELS = ("A", "B", "C", "verse")


def _stage(doc: dict[str, Any]) -> Stage:
    s = doc["stage"]
    return Stage(
        float(s["width_m"]), float(s["depth_m"]), float(s["min_spacing_m"]), float(s["body_radius_m"])
    )


def hidden_share(doc: dict[str, Any]) -> float:
    stage, total, hidden = _stage(doc), 0, 0
    for f in doc["formations"]:
        span = int(f["end_count"]) - int(f["start_count"])
        total += span
        if hidden_mask(np.asarray(f["positions"], dtype=float), stage).any():
            hidden += span
    return hidden / total if total else 0.0


def front_centre_dancers(doc: dict[str, Any]) -> int:
    stage = _stage(doc)
    who = {
        k
        for f in doc["formations"]
        for k in front_centre_places(np.asarray(f["positions"], dtype=float), stage)
    }
    return len(who)


def depth_share(doc: dict[str, Any]) -> float:
    z = np.concatenate([np.asarray(f["positions"], dtype=float)[:, 1] for f in doc["formations"]])
    return float(np.ptp(z) / float(doc["stage"]["depth_m"])) if len(z) else 0.0


def staggered_share(doc: dict[str, Any]) -> float:
    trs = doc["transitions"]
    if not trs:
        return 0.0
    staged = 0
    for t in trs:
        dep, arr = t.get("departure_counts", []), t.get("arrival_counts", [])
        if dep and (np.ptp(dep) > 1e-6 or np.ptp(arr) > 1e-6):
            staged += 1
    return staged / len(trs)


def _places_at(doc: dict[str, Any], count: int) -> np.ndarray | None:
    for f in doc["formations"]:
        if int(f["start_count"]) <= count < int(f["end_count"]):
            return np.asarray(f["positions"], dtype=float)
    return None


def _runs_through_stage(groups: list[list[int]], p: np.ndarray) -> str:
    """The stage order a canon follows ("" when none): each step's dancers (who enter together) stand
    no further back along the order than the step before."""
    keys = {
        "left to right": p[:, 0],
        "right to left": -p[:, 0],
        "front to back": -p[:, 1],
        "back to front": p[:, 1],
        "centre out": np.abs(p[:, 0]),
        "outside in": -np.abs(p[:, 0]),
    }
    for name, k in keys.items():
        if all(k[a].max() <= k[b].min() + 0.15 for a, b in zip(groups, groups[1:], strict=False)):
            return name
    return ""


def _waves(ms: list[dict[str, Any]]) -> list[dict[int, int]]:
    """The chains of one canon (its moves share a reason): dancer -> first entry, a new chain where a
    dancer enters again."""
    waves: list[dict[int, int]] = [{}]
    for m in sorted(ms, key=lambda m: (m["start_count"], m["dancer"])):
        k = int(m["dancer"]) - 1
        if k in waves[-1]:
            if any(int(m["start_count"]) < e for e in waves[-1].values()):
                continue  # still inside the chain: a dancer repeating the phrase
            waves.append({})
        waves[-1][k] = int(m["start_count"])
    return [w for w in waves if len(set(w.values())) > 1]


def canon_report(doc: dict[str, Any]) -> list[dict[str, Any]]:
    """One entry per chain of every canon: start, order, offset, the stage order it follows."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for m in doc["moves"]:
        if m["role"] == "canon":
            groups.setdefault(m["reason"], []).append(m)
    out = []
    for ms in groups.values():
        for first in _waves(ms):
            order = sorted(first, key=lambda k: (first[k], k))
            starts = sorted(set(first.values()))
            p = _places_at(doc, starts[0])
            steps = [[k for k in order if first[k] == s0] for s0 in starts]
            out.append(
                {
                    "start_count": starts[0],
                    "order": [k + 1 for k in order],
                    "offset_counts": float(np.min(np.diff(starts))),
                    "stage_order": _runs_through_stage(steps, p) if p is not None else "",
                }
            )
    return sorted(out, key=lambda r: r["start_count"])


def featured_spans(doc: dict[str, Any]) -> int:
    return sum(1 for f in doc["formations"] if f.get("featured"))


def level_eights(doc: dict[str, Any]) -> int:
    """Eights (from the song's eights, else every 8 counts) with some but not all dancers low for at
    least half of it: the levels device as the audience sees it."""
    n = max((int(m["dancer"]) for m in doc["moves"]), default=0)
    starts = [int(e["start_count"]) for e in doc.get("music", {}).get("eights", [])]
    end = max((int(m["end_count"]) for m in doc["moves"]), default=0)
    starts = starts or list(range(0, end, 8))
    low = np.zeros((n, end + 8), dtype=bool)
    for m in doc["moves"]:
        if m.get("level") in ("low", "floor"):
            low[int(m["dancer"]) - 1, int(m["start_count"]) : int(m["end_count"])] = True
    out = 0
    for a in starts:
        who = low[:, a : a + 8].sum(axis=1) >= 4
        out += int(0 < who.sum() < n)
    return out


def light_ratio(doc: dict[str, Any], sections_s: list[tuple[float, float, str]] | None = None) -> float:
    """Mean intensity of all lights in the chorus over that in the verses (nan without both); sections
    as (start_s, end_s, label), the show's own sections when not given."""
    if sections_s is None:
        sections_s = [(float(s["start_s"]), float(s["end_s"]), s["label"]) for s in doc["music"]["sections"]]
    tracks = [
        LightTrack(
            int(li["id"]),
            np.zeros(3),
            0.0,
            [
                LightCue(c["t_s"], c["color"], c["intensity"], c["pan_deg"], c["tilt_deg"], c["effect"])
                for c in li["cues"]
            ],
        )
        for li in doc.get("lights", [])
    ]
    return tracks_light_ratio(tracks, sections_s)


def tracks_light_ratio(tracks: list[LightTrack], sections_s: list[tuple[float, float, str]]) -> float:
    """:func:`light_ratio` of light tracks, on sections (start_s, end_s, label)."""
    tracks = [t for t in tracks if t.cues]
    if not tracks:
        return float("nan")

    def mean_in(kind: str) -> float:
        spans = [(a, b) for a, b, lab in sections_s if _kind(lab) == kind and b > a]
        if not spans:
            return float("nan")
        t = np.concatenate([np.arange(a, b, 0.1) for a, b in spans])
        return float(np.mean([tr.state_at(t)["intensity"] for tr in tracks]))

    chorus, verse = mean_in("chorus"), mean_in("verse")
    return chorus / verse if verse > 0 else float("nan")


def _kind(label: str) -> str:
    low = label.lower()
    if low.startswith("chorus"):
        return "chorus"
    if label in VERSE_LABELS or low.startswith("verse"):
        return "verse"
    return ""


def staging_measures(doc: dict[str, Any]) -> dict[str, float]:
    """The scalar staging measures (``gunbu evaluate``'s table); :func:`canon_report` has the canons."""
    canons = canon_report(doc)
    offsets = [c["offset_counts"] for c in canons if c["offset_counts"] > 0]
    return {
        "hidden_share": hidden_share(doc),
        "front_centre_dancers": front_centre_dancers(doc),
        "depth_share": depth_share(doc),
        "staggered_share": staggered_share(doc),
        "featured_spans": featured_spans(doc),
        "level_eights": level_eights(doc),
        "canons": len(canons),
        "canons_in_stage_order": sum(1 for c in canons if c["stage_order"]),
        "canon_offset_counts": float(np.median(offsets)) if offsets else float("nan"),
        "light_chorus_verse_ratio": light_ratio(doc) if doc.get("lights") else float("nan"),
    }
