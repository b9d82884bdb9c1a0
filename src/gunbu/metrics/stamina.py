"""Mood and stamina of a show (issue 18 item 4), measured from show.json and the moves' tags.

- **stamina**: per dancer, the largest share of any 64-count window spent jumping or hopping
  (target ≤ 15 %), and the longest run of hard counts (move energy ≥ the rules' ``hard_energy``)
  without a breath;
- **mood**: whether move energy follows the music — the rank correlation (Spearman) between each
  section's mean intensity and the mean energy of the moves danced in it — and how many travels
  jump into a section quieter than the song's median count (target 0).

The move tags come from the built-in libraries (the captured and the keyframed moves); a move of a
user's own library is not known here and counts as neither jumping nor hard.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np
from scipy.stats import spearmanr

from gunbu.choreo.keymotions import MoveInfo, move_table
from gunbu.choreo.rules import default_rules
from gunbu.choreo.stamina import is_jump, jump_counts, window_share
from gunbu.motion import Library


@lru_cache(maxsize=1)
def builtin_moves() -> dict[str, MoveInfo]:
    """The tags of every built-in move (captured with mirrors, keyframed)."""
    out = move_table(Library.vocabulary("aist"))
    out.update(move_table(Library.vocabulary("keyframed")))
    return out


def _dancer_moves(doc: dict[str, Any]) -> dict[int, list[tuple[str, int, int]]]:
    by: dict[int, list[tuple[str, int, int]]] = {}
    for m in doc["moves"]:
        by.setdefault(int(m["dancer"]), []).append(
            (str(m["move"]), int(m["start_count"]), int(m["end_count"]))
        )
    return by


def longest_hard_run(
    moves: list[tuple[str, int, int]], info: dict[str, MoveInfo], n_counts: int, hard: float
) -> int:
    energy = np.zeros(n_counts)
    for name, s, e in moves:
        if name in info:
            energy[s:e] = info[name].energy
    best = run = 0
    for x in energy >= hard:
        run = run + 1 if x else 0
        best = max(best, run)
    return best


def stamina_measures(doc: dict[str, Any], info: dict[str, MoveInfo] | None = None) -> dict[str, float]:
    info = builtin_moves() if info is None else info
    sr = default_rules().stamina
    n_counts = len(doc["music"]["counts_s"])
    shares, runs = [], []
    for moves in _dancer_moves(doc).values():
        share = window_share(jump_counts(moves, info, n_counts), sr.window_counts)
        shares.append(float(share.max()) if share.size else 0.0)
        runs.append(longest_hard_run(moves, info, n_counts, sr.hard_energy))
    intensity = np.asarray(doc["music"].get("intensity", ()), dtype=float)
    return {
        "stamina_max_jump_share_64": max(shares) if shares else 0.0,
        "stamina_dancers_over_jump_budget": int(sum(s > sr.max_jump_share + 1e-9 for s in shares)),
        "stamina_longest_hard_run_counts": int(max(runs)) if runs else 0,
        "mood_energy_follows_sections": _energy_follows(doc, info, intensity),
        "mood_jump_travels_in_calm_sections": _calm_jumps(doc, info, intensity),
    }


def _section_of(sections: list[dict[str, Any]], count: int) -> dict[str, Any] | None:
    return next((s for s in sections if s["start_count"] <= count < s["end_count"]), None)


def _energy_follows(doc: dict[str, Any], info: dict[str, MoveInfo], intensity: np.ndarray) -> float:
    sections = doc["music"]["sections"]
    if intensity.size == 0 or len(sections) < 3:
        return float("nan")
    music_level, move_level = [], []
    for s in sections:
        a, b = int(s["start_count"]), int(s["end_count"])
        danced = [
            info[m["move"]].energy * (min(b, m["end_count"]) - max(a, m["start_count"]))
            for m in doc["moves"]
            if m["move"] in info and m["start_count"] < b and m["end_count"] > a
        ]
        weight = sum(
            min(b, m["end_count"]) - max(a, m["start_count"])
            for m in doc["moves"]
            if m["move"] in info and m["start_count"] < b and m["end_count"] > a
        )
        if weight and b > a:
            music_level.append(float(intensity[a:b].mean()))
            move_level.append(sum(danced) / weight)
    if len(music_level) < 3 or np.ptp(music_level) == 0 or np.ptp(move_level) == 0:
        return float("nan")
    return float(spearmanr(music_level, move_level).statistic)


def _calm_jumps(doc: dict[str, Any], info: dict[str, MoveInfo], intensity: np.ndarray) -> int:
    if intensity.size == 0:
        return 0
    median = float(np.median(intensity))
    sections = doc["music"]["sections"]
    out = 0
    for t in doc["transitions"]:
        jumps = t.get("travel_kind") == "jump" or (
            t["travel_move"] in info and is_jump(info[t["travel_move"]])
        )
        s = _section_of(sections, int(t["end_count"]))
        if jumps and s is not None:
            a, b = int(s["start_count"]), int(s["end_count"])
            if b > a and float(intensity[a:b].mean()) < median:
                out += 1
    return out
