"""Scoring helpers shared by bench_music.py and bench_audio.py: per-section label measures and
k-fold cross-validation of the structure parameters.

Per section (the issue-14 measures; a section is one human-labelled span):

* chorus sections found: the share of human chorus sections ("chorus A/B/C") whose larger part we
  label chorus;
* chorus sections right: the share of our chorus sections whose larger part is human chorus;
* label accuracy: verse / chorus / other per human section (ours: A, B, C are verse; chorus is chorus;
  intro, bridge, interlude, outro are other; RWC: "verse *", "chorus *", everything else other),
  our class being the one that covers the larger part of the human section.

Cross-validation: the songs are split into k fixed folds (song i in fold i mod k, songs sorted by
name). For each fold the configuration with the best mean objective on the other folds is chosen
from a small grid and scored on the held-out fold; the report gives the held-out mean (what a new
song can expect), the chosen configurations' mean on their training folds, and the gap.
"""

from __future__ import annotations

import contextlib
import dataclasses
import sys
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any

import mir_eval
import numpy as np


def detection(ref: np.ndarray, est: np.ndarray, window: float) -> float:
    # Interior boundaries only: the song's start and end are given, not found.
    return float(mir_eval.segment.detection(ref, est, window=window, trim=True)[2])


def overlap_s(a: np.ndarray, b: np.ndarray) -> float:
    tot = 0.0
    for s0, e0 in a:
        for s1, e1 in b:
            tot += max(0.0, min(e0, e1) - max(s0, s1))
    return tot


def structure_scores(
    ref: np.ndarray, ref_labels: Sequence[str], est: np.ndarray, est_labels: Sequence[str]
) -> dict[str, float]:
    """Boundaries (F @ 3 s and 0.5 s), chorus time overlap (recall and precision) and the per-section
    measures of one song; ``est`` is widened to the reference's extent (mir_eval needs one span)."""
    est = np.array(est, dtype=float)
    est[-1, 1] = max(est[-1, 1], ref[-1, 1])
    est[0, 0] = min(est[0, 0], ref[0, 0])
    chorus_ref = ref[[label_class(x) == "chorus" for x in ref_labels]]
    chorus_est = est[[label_class(x) == "chorus" for x in est_labels]]
    both = overlap_s(chorus_ref, chorus_est)
    rec = both / max(1e-9, float(np.sum(np.diff(chorus_ref, axis=1))))
    prec = both / max(1e-9, float(np.sum(np.diff(chorus_est, axis=1))))
    return {
        "f3": detection(ref, est, 3.0),
        "f05": detection(ref, est, 0.5),
        "chorus": rec if len(chorus_ref) else float("nan"),
        "chorus_p": prec if len(chorus_est) else 0.0,
        **section_scores(ref, ref_labels, est, est_labels),
    }


def label_class(label: str) -> str:
    """verse | chorus | other for one of our labels or one of RWC's."""
    low = label.strip().strip('"').lower()
    if low.startswith("chorus"):
        return "chorus"
    if low.startswith("verse") or low in ("a", "b", "c"):
        return "verse"
    return "other"


def _majority(span: tuple[float, float], intervals: np.ndarray, classes: Sequence[str]) -> str:
    cover: dict[str, float] = {}
    s0, e0 = span
    for (s1, e1), c in zip(intervals, classes, strict=True):
        o = min(e0, e1) - max(s0, s1)
        if o > 0:
            cover[c] = cover.get(c, 0.0) + o
    return max(sorted(cover), key=lambda c: cover[c]) if cover else "other"


def section_scores(
    ref: np.ndarray, ref_labels: Sequence[str], est: np.ndarray, est_labels: Sequence[str]
) -> dict[str, float]:
    """Chorus sections found / right and verse-chorus-other accuracy per human section."""
    rc = [label_class(x) for x in ref_labels]
    ec = [label_class(x) for x in est_labels]
    got = [_majority((float(a), float(b)), est, ec) for a, b in ref]
    ref_ch = [i for i, c in enumerate(rc) if c == "chorus"]
    est_ch = [i for i, c in enumerate(ec) if c == "chorus"]
    found = float(np.mean([got[i] == "chorus" for i in ref_ch])) if ref_ch else float("nan")
    right = (
        float(np.mean([_majority((float(est[i, 0]), float(est[i, 1])), ref, rc) == "chorus" for i in est_ch]))
        if est_ch
        else (float("nan") if not ref_ch else 0.0)
    )
    acc = float(np.mean([g == c for g, c in zip(got, rc, strict=True)])) if rc else float("nan")
    return {"ch_found": found, "ch_right": right, "label_acc": acc}


def sung_scores(
    ref: np.ndarray, ref_sung: Sequence[bool], est: np.ndarray, est_labels: Sequence[str]
) -> dict[str, float]:
    """Sung or instrumental per human section (POP909 writes melody phrases in capitals): ours is
    sung where the larger part of the section is verse or chorus. ``sung_acc`` is the share of
    sections right, ``inst_found`` the share of instrumental sections we call intro, bridge,
    interlude or outro."""
    ec = [label_class(x) for x in est_labels]
    ours = [_majority((float(a), float(b)), est, ec) != "other" for a, b in ref]
    inst = [i for i, s in enumerate(ref_sung) if not s]
    return {
        "sung_acc": float(np.mean([o == s for o, s in zip(ours, ref_sung, strict=True)])),
        "inst_found": float(np.mean([not ours[i] for i in inst])) if inst else float("nan"),
    }


# ---------------------------------------------------------------------------------------- parameters
@contextlib.contextmanager
def structure_params(**changes: Any) -> Iterator[None]:
    """Run with some ``[structure]`` parameters changed (every gunbu.music module's PARAMS swapped)."""
    from gunbu.music import params

    old = params.PARAMS
    new = dataclasses.replace(old, structure=dataclasses.replace(old.structure, **changes))
    mods = [m for name, m in sys.modules.items() if name.startswith("gunbu.music") and hasattr(m, "PARAMS")]
    try:
        for m in mods:
            if m.PARAMS is old:
                m.PARAMS = new
        yield
    finally:
        for m in mods:
            if m.PARAMS is new:
                m.PARAMS = old


# The grid: the three decisions of the structure step that no principle fixes exactly. How much
# evidence a boundary needs (segment_cost, against novelty on a 0..~1 scale), how alike two
# segments must be to be the same material (cluster_similarity, used when the dendrogram shows no
# clear gap) and how full a sung segment after a chorus must be to continue it
# (chorus_follow_energy, issue 14). The packaged values are the grid's centre.
GRID: tuple[dict[str, float], ...] = tuple(
    {"segment_cost": c, "cluster_similarity": s, "chorus_follow_energy": e}
    for c in (0.5, 0.7, 0.9)
    for s in (0.5, 0.6, 0.7)
    for e in (0.4, 0.6, 0.8)
)
PACKAGED = {"segment_cost": 0.7, "cluster_similarity": 0.6, "chorus_follow_energy": 0.6}


def objective(row: Mapping[str, float]) -> float:
    """What a fold's training songs choose by: boundaries at both tolerances and chorus sections
    found and right (so labelling everything chorus cannot win)."""
    vals = [row["f3"], row["f05"], row["ch_found"], row["ch_right"]]
    return float(np.nanmean(vals))


def cross_validate(
    rows_by_config: Sequence[Sequence[Mapping[str, float]]],
    keys: Sequence[str],
    k: int = 5,
    score: Callable[[Mapping[str, float]], float] = objective,
    default: int | None = None,
) -> dict[str, Any]:
    """k-fold CV over songs: ``rows_by_config[c][i]`` are song i's measures under configuration c.

    With ``default`` (the packaged configuration's index) a fold leaves it only for a configuration
    whose gain over it on the training songs exceeds one standard error of the per-song gain (the
    one-standard-error rule, Hastie, Tibshirani & Friedman, ESL 7.10): with 40 training songs a
    grid point that wins by chance is not taken for a better one."""
    n = len(rows_by_config[0])
    fold = np.arange(n) % k
    per_song = np.array([[score(r) for r in rows] for rows in rows_by_config])  # (configs, songs)
    held: list[dict[str, float]] = [{} for _ in range(n)]
    train_means: list[dict[str, float]] = []
    chosen = []
    for f in range(k):
        tr, te = np.flatnonzero(fold != f), np.flatnonzero(fold == f)
        c = int(np.argmax(per_song[:, tr].mean(axis=1)))
        if default is not None and c != default:
            gain = per_song[c, tr] - per_song[default, tr]
            if gain.mean() <= gain.std(ddof=1) / np.sqrt(len(tr)):
                c = default
        chosen.append(c)
        for i in te:
            held[i] = dict(rows_by_config[c][i])
        train_means.append({key: float(np.nanmean([rows_by_config[c][i][key] for i in tr])) for key in keys})
    held_mean = {key: float(np.nanmean([r[key] for r in held])) for key in keys}
    dev_mean = {key: float(np.mean([t[key] for t in train_means])) for key in keys}
    per_fold = [
        {key: float(np.nanmean([held[i][key] for i in np.flatnonzero(fold == f)])) for key in keys}
        for f in range(k)
    ]
    return {
        "held_out": held_mean,
        "dev": dev_mean,
        "gap": {key: dev_mean[key] - held_mean[key] for key in keys},
        "chosen": chosen,
        "per_fold": per_fold,
        "rows": held,
    }


CV_TARGETS = {"f3": 0.80, "f05": 0.60, "chorus": 0.85}
CV_NAMES = {
    "f3": "boundary F @ 3 s",
    "f05": "boundary F @ 0.5 s",
    "chorus": "chorus found (time overlap)",
    "chorus_p": "chorus precision (time)",
    "ch_found": "human chorus sections labelled chorus",
    "ch_right": "our chorus sections that are human chorus",
    "label_acc": "verse / chorus / other accuracy per section",
}


def cv_markdown(cv: dict) -> list[str]:
    out = [
        "#### Held-out songs: 5-fold cross-validation",
        "",
        "Songs sorted by name, song i in fold i mod 5. Per fold, `segment_cost`, `cluster_similarity` and "
        "`chorus_follow_energy` are chosen from a 3 x 3 x 3 grid (music_eval.GRID, the packaged values at its centre) by the mean of "
        "F@3s, F@0.5s, chorus sections found and right on the four other folds, then scored on the "
        "held-out fold; a fold leaves the packaged values only for a gain beyond one standard error on its training songs (the one-standard-error rule). 'dev' is the chosen values' score on their training folds; the gap is what "
        "tuning on the songs themselves adds.",
        "",
        "| measure | held-out | dev (training folds) | gap | target (held-out) |",
        "|---|---|---|---|---|",
    ]
    for k, name in CV_NAMES.items():
        h, d, g = cv["held_out"][k], cv["dev"][k], cv["gap"][k]
        t = f"≥ {CV_TARGETS[k]:.2f} ({'meets' if h >= CV_TARGETS[k] else 'below'})" if k in CV_TARGETS else ""
        out.append(f"| {name} | {h:.3f} | {d:.3f} | {g:+.3f} | {t} |")
    per_fold = ", ".join(f"{f['f3']:.2f}" for f in cv["per_fold"])
    per_fold_ch = ", ".join(f"{f['chorus']:.2f}" for f in cv["per_fold"])
    chosen = "; ".join(
        "/".join(str(c.get(k, "-")) for k in ("segment_cost", "cluster_similarity", "chorus_follow_energy"))
        for c in cv["configs"]
    )
    out += [
        "",
        f"Per held-out fold: F@3s {per_fold}; chorus found {per_fold_ch}. "
        f"Chosen segment_cost/cluster_similarity/chorus_follow_energy: {chosen}.",
        "",
    ]
    return out
