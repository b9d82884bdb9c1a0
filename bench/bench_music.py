"""Music analysis benchmark: beats, section boundaries and chorus on RWC; structure on POP909; speed.

    .venv/bin/python bench/bench_music.py                 # everything (about a minute on 2 cores)
    .venv/bin/python bench/bench_music.py --only rwc      # rwc | pop909 | speed
    .venv/bin/python bench/bench_music.py --write         # also update the section in docs/BENCHMARKS.md

Metrics are the field's (mir_eval): segment.detection F at 3 s and 0.5 s (trim=True: song start
and end boundaries are not counted, neither side has them), beat F-measure and AMLt (continuity
allowing the other metrical level and the off-beat), downbeats (F-measure at +-70 ms on the bar starts,
the share of human downbeats with a grid downbeat within 0.1 s, and the number of bars whose length
differs from the song's usual bar length), and chorus overlap (share of the human chorus
time that we label chorus, with its precision: the share of our chorus time that is human chorus). The reference "boundaries every 8 bars from the first human downbeat"
is computed alongside, so the numbers can be read against a trivial baseline.

Issue 14: per-section measures (human chorus sections labelled chorus, our chorus sections that are
human chorus, verse / chorus / other accuracy per human section) and a 5-fold cross-validation of
the two structure parameters over the 50 songs, reporting the held-out folds, the training folds
and the gap (bench/music_eval.py says how). On POP909, whose labels write melody phrases in capitals
and instrumental ones in lower case, the share of sections we call sung or instrumental as the
labels do (verse or chorus vs intro, bridge, interlude, outro).
"""

from __future__ import annotations

import argparse
import io
import os
import sys
import tempfile
import time
from pathlib import Path

import mido
import mir_eval
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

sys.path.insert(0, str(ROOT / "bench"))

from gunbu.music import analyze  # noqa: E402
from gunbu.music.analysis import Prepared, prepare, song_sections  # noqa: E402
from gunbu.music.bounds import sections_from_bounds  # noqa: E402
from music_eval import (  # noqa: E402
    GRID,
    PACKAGED,
    cross_validate,
    cv_markdown,
    detection,
    structure_params,
    structure_scores,
    sung_scores,
)
from pop909_eval import intervals_from_bounds, pop909_reference, pop909_tokens  # noqa: E402
from summary import Budget  # noqa: E402

DATA = ROOT.parent / "shared" / "data" / "music"


# ---------------------------------------------------------------------------------------------- helpers
def est_intervals(music) -> np.ndarray:  # noqa: ANN001
    return np.array([[s.start_s, s.end_s] for s in music.sections])


def every_8_bars(downbeats_s: np.ndarray, start_s: float, end_s: float) -> np.ndarray:
    b = [start_s] + [float(t) for t in downbeats_s[::8] if start_s < t < end_s] + [end_s]
    return intervals_from_bounds(b)


def odd_bar_count(music) -> int:  # noqa: ANN001
    """Bars whose length in counts differs from the song's usual bar length (the last bar excepted)."""
    counts = np.array(music.counts_s)
    idx = np.searchsorted(counts, np.array(music.downbeats_s) - 1e-6)
    lengths = np.diff(idx)
    if len(lengths) == 0:
        return 0
    usual = int(np.bincount(lengths).argmax())
    return int(np.sum(lengths != usual))


# ---------------------------------------------------------------------------------------------- RWC
def rwc_reference(d: Path, name: str) -> tuple[np.ndarray, list[str], np.ndarray, np.ndarray]:
    rows = []
    for line in (d / "sections" / f"{name}.sections.txt").read_text().splitlines():
        parts = line.split("\t")
        if len(parts) >= 3:
            rows.append((int(parts[0]) / 100.0, int(parts[1]) / 100.0, parts[2].strip().strip('"')))
    ref = np.array([[a, b] for a, b, _ in rows])
    labels = [lbl for _, _, lbl in rows]
    beats = np.loadtxt(d / "beats" / f"{name}.csv", delimiter=";", skiprows=1, ndmin=2)
    return ref, labels, beats[:, 0], beats[beats[:, 1] == 1, 0]


def _structure_row(prep: Prepared, ref: np.ndarray, labels: list[str]) -> dict[str, float]:
    """The structure measures of one prepared song under the parameters in force."""
    bounds, est_labels = song_sections(prep)
    counts = prep.grid.counts_s
    duration = max(float(prep.score.end_s), float(counts[-1]))
    secs = sections_from_bounds(est_labels, bounds, counts, duration)
    est = np.array([[x.start_s, x.end_s] for x in secs])
    return structure_scores(ref, labels, est, [x.label for x in secs])


STRUCTURE_KEYS = ["f3", "f05", "chorus", "chorus_p", "ch_found", "ch_right", "label_acc"]


def bench_rwc(per_song: bool, cv: bool = True) -> dict:
    d = DATA / "rwc_pop_dev"
    rows = []
    preps: list[tuple[Prepared, np.ndarray, list[str]]] = []
    for mid in sorted((d / "midi").glob("*.mid")):
        name = mid.stem
        ref, labels, beats, downs = rwc_reference(d, name)
        t0 = time.perf_counter()
        m = analyze(mid)
        dt = time.perf_counter() - t0
        est = est_intervals(m)
        rb, eb = mir_eval.beat.trim_beats(beats), mir_eval.beat.trim_beats(np.array(m.counts_s))
        beat_f = mir_eval.beat.f_measure(rb, eb)
        # Downbeats: F-measure at the field's +-70 ms, and the share of human downbeats with a grid
        # downbeat within 0.1 s (the dancers' count 1 on the music's bar start).
        edown = np.array(m.downbeats_s)
        down_f = mir_eval.beat.f_measure(
            mir_eval.beat.trim_beats(downs), mir_eval.beat.trim_beats(edown), f_measure_threshold=0.07
        )
        down_hit = (
            float(np.mean([np.min(np.abs(edown - t)) <= 0.1 for t in downs]))
            if len(downs) and len(edown)
            else 0.0
        )
        amlt = mir_eval.beat.continuity(rb, eb)[3]
        base = every_8_bars(downs, ref[0, 0], ref[-1, 1])
        # Ceiling for any method whose boundaries sit on bar lines (ours: sections start on eights):
        # each human boundary moved to its nearest human downbeat.
        snapped = sorted({float(downs[np.argmin(np.abs(downs - t))]) for t in ref[1:, 0]})
        ceiling = intervals_from_bounds(
            [ref[0, 0]] + [t for t in snapped if ref[0, 0] < t < ref[-1, 1]] + [ref[-1, 1]]
        )
        rows.append(
            {
                "song": name,
                **structure_scores(ref, labels, est, [s.label for s in m.sections]),
                "beat_f": beat_f,
                "amlt": amlt,
                "down_f": down_f,
                "down_hit": down_hit,
                "odd_bars": odd_bar_count(m),
                "base3": detection(ref, base, 3.0),
                "base05": detection(ref, base, 0.5),
                "ceil05": detection(ref, ceiling, 0.5),
                "n_ref": len(ref),
                "n_est": len(est),
                "time_s": dt,
            }
        )
        if cv:
            preps.append((prepare(mid), ref, labels))
    keys = ["f3", "f05", "beat_f", "amlt", "down_f", "down_hit", "odd_bars", "chorus", "chorus_p"]
    keys += ["ch_found", "ch_right", "label_acc", "base3", "base05", "ceil05", "n_ref", "n_est", "time_s"]
    mean = {k: float(np.nanmean([r[k] for r in rows])) for k in keys}
    log(f"RWC pop dev ({len(rows)} songs) mean: " + ", ".join(f"{k} {mean[k]:.3f}" for k in keys))
    out: dict = {"rows": rows, "mean": mean, "keys": keys}
    if cv:
        by_config = []
        for cfg in GRID:
            with structure_params(**cfg):
                by_config.append([_structure_row(p, ref, labels) for p, ref, labels in preps])
        out["cv"] = cross_validate(by_config, STRUCTURE_KEYS, default=GRID.index(PACKAGED))
        out["cv"]["configs"] = [GRID[c] for c in out["cv"]["chosen"]]
        cvr = out["cv"]
        log("RWC 5-fold CV held-out: " + ", ".join(f"{k} {cvr['held_out'][k]:.3f}" for k in STRUCTURE_KEYS))
        log(
            "RWC 5-fold CV gap (dev - held-out): "
            + ", ".join(f"{k} {cvr['gap'][k]:+.3f}" for k in STRUCTURE_KEYS)
        )
        log(f"chosen per fold: {cvr['configs']}")
    return out


# ---------------------------------------------------------------------------------------------- POP909
def bench_pop909(per_song: bool, step: int = 1, budget: Budget | None = None) -> dict:
    """POP909 boundaries and sung/instrumental labels; under ``make bench`` the songs stop when the
    script's share would run out (the section says how many of them were measured)."""
    d = DATA / "pop909_dev"
    rows = []
    budget = budget or Budget(0)
    songs = sorted(p for p in d.iterdir() if p.is_dir())[::step]
    for song in budget.take(songs):
        pairs = [pop909_reference(song, f) for f in ("human_label1.txt", "human_label2.txt")]
        if pairs[0] is None:
            continue
        refs = [p[0] if p is not None else None for p in pairs]
        m = analyze(song / f"{song.name}.mid")
        est = est_intervals(m)
        row = {"song": song.name}
        for k, ref in enumerate(refs, start=1):
            if ref is None:
                continue
            e = est.copy()
            e[0, 0] = min(e[0, 0], ref[0, 0])
            e[-1, 1] = max(e[-1, 1], ref[-1, 1])
            r = ref.copy()
            r[0, 0] = min(r[0, 0], e[0, 0])
            r[-1, 1] = max(r[-1, 1], e[-1, 1])
            row[f"f3_l{k}"] = detection(r, e, 3.0)
            row[f"f05_l{k}"] = detection(r, e, 0.5)
            sung = [letter.isupper() for letter, _ in pop909_tokens(song, f"human_label{k}.txt")]
            for key, value in sung_scores(r, sung, e, [s.label for s in m.sections]).items():
                row[f"{key}_l{k}"] = value
            if k == 1:
                base = pairs[0][1].copy()
                base[0, 0], base[-1, 1] = r[0, 0], r[-1, 1]
                row["base3_l1"] = detection(r, base, 3.0)
                row["base05_l1"] = detection(r, base, 0.5)
        rows.append(row)
    keys = ["f3_l1", "f05_l1", "f3_l2", "f05_l2", "base3_l1", "base05_l1"]
    keys += ["sung_acc_l1", "sung_acc_l2", "inst_found_l1", "inst_found_l2"]
    note = budget.note(budget.taken, len(songs), "POP909 songs", "bench/bench_music.py --only pop909")
    if not rows:
        return {"rows": [], "mean": {}, "keys": keys, "note": note}
    mean = {k: float(np.nanmean([r.get(k, np.nan) for r in rows])) for k in keys}
    log(f"POP909 dev ({len(rows)} songs) mean: " + ", ".join(f"{k} {mean[k]:.3f}" for k in keys))
    return {"rows": rows, "mean": mean, "keys": keys, "note": note}


# ---------------------------------------------------------------------------------------------- speed
def synthetic_song(minutes: float = 4.0, tracks: int = 14, bpm: float = 120.0) -> bytes:
    """A 4-minute, 14-track song: drums (kick/snare/hats/crash) plus 13 pitched parts."""
    tpb = 480
    mid = mido.MidiFile(type=1, ticks_per_beat=tpb)
    meta = mido.MidiTrack(
        [
            mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(bpm)),
            mido.MetaMessage("time_signature", numerator=4, denominator=4),
        ]
    )
    mid.tracks.append(meta)
    beats = int(minutes * bpm)
    rng = np.random.default_rng(0)
    for k in range(tracks):
        tr = mido.MidiTrack([mido.MetaMessage("track_name", name="Drums" if k == 0 else f"Part {k}")])
        events = []
        if k == 0:
            for b in range(beats):
                for sub in range(2):
                    events.append((b * tpb + sub * tpb // 2, 42, 70))
                events.append((b * tpb, 36 if b % 2 == 0 else 38, 100))
                if b % 32 == 0:
                    events.append((b * tpb, 49, 120))
            ch = 9
        else:
            step = tpb // (1 + k % 4)
            pitches = 40 + 4 * k + rng.integers(0, 12, size=beats * tpb // step)
            events = [(i * step, int(p), 80) for i, p in enumerate(pitches)]
            ch = (k - 1) % 9
        msgs = []
        for t, p, v in events:
            msgs.append((t, 1, mido.Message("note_on", channel=ch, note=p, velocity=v)))
            msgs.append((t + tpb // 4, 0, mido.Message("note_off", channel=ch, note=p, velocity=0)))
        msgs.sort(key=lambda x: (x[0], x[1]))
        now = 0
        for t, _, msg in msgs:
            tr.append(msg.copy(time=t - now))
            now = t
        mid.tracks.append(tr)
    buf = io.BytesIO()
    mid.save(file=buf)
    return buf.getvalue()


def _timed(path: Path, repeats: int = 9) -> tuple[float, float]:
    """Best-of-N wall and CPU seconds of analyze(path) (as timeit does: the minimum is the run least
    disturbed). CPU time is reported too because this machine's 2 cores are shared: under contention
    the wall clock measures the neighbours, not us."""
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        analyze(path)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return float(np.min(wall)), float(np.min(cpu))


def bench_speed() -> dict[str, float]:
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "synthetic_4min_14tracks.mid"
        p.write_bytes(synthetic_song())
        analyze(p)  # warm caches (imports, first-call allocations)
        out["synthetic_4min_14tracks_wall_s"], out["synthetic_4min_14tracks_cpu_s"] = _timed(p)
    rwc = DATA / "rwc_pop_dev" / "midi" / "RWC_P045.mid"
    if rwc.is_file():
        out["rwc_p045_3m37_14tracks_wall_s"], out["rwc_p045_3m37_14tracks_cpu_s"] = _timed(rwc)
    out["load_average"] = os.getloadavg()[0]
    log("speed (best of 9): " + ", ".join(f"{k} {v:.3f}" for k, v in out.items()))
    return out


def log(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def _target(value: float, goal: float) -> str:
    return f"{value:.3f} ({'meets' if value >= goal else 'below'} {goal:.2f})"


def markdown(rwc: dict | None, pop: dict | None, speed: dict | None, per_song: bool) -> str:
    out = [
        "## Music analysis",
        "",
        "Command: `.venv/bin/python bench/bench_music.py` (2-core shared machine, "
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}). Boundaries: `mir_eval.segment.detection` "
        "(interior boundaries, trim=True); beats: `mir_eval.beat` F-measure and AMLt on the counts; chorus: "
        "share of the human chorus time we label chorus (precision: share of our chorus time that is human "
        "chorus). Baseline: a boundary every 8 bars from the first human downbeat.",
        "",
    ]
    if rwc:
        m = rwc["mean"]
        out += [
            f"### RWC popular music, dev set ({len(rwc['rows'])} songs, MIDI aligned to the recordings)",
            "",
            "| measure | ours | target | every 8 bars |",
            "|---|---|---|---|",
            f"| boundary F @ 3 s | {_target(m['f3'], 0.80)} | ≥ 0.80 | {m['base3']:.3f} |",
            f"| boundary F @ 0.5 s | {_target(m['f05'], 0.60)} | ≥ 0.60 | {m['base05']:.3f} |",
            f"| F @ 0.5 s ceiling for bar-aligned boundaries (human boundaries snapped to human downbeats) "
            f"| {m['ceil05']:.3f} | | |",
            f"| beat F-measure | {m['beat_f']:.3f} | | |",
            f"| beat AMLt | {_target(m['amlt'], 0.90)} | ≥ 0.90 | |",
            f"| downbeat F-measure (±70 ms) | {m['down_f']:.3f} | | |",
            f"| human downbeats with a grid downbeat within 0.1 s | {m['down_hit']:.3f} | | |",
            f"| bars of another length than the song's usual (per song) | {m['odd_bars']:.2f} | | |",
            f"| chorus overlap (recall) | {_target(m['chorus'], 0.80)} | ≥ 0.80 | |",
            f"| chorus precision | {m['chorus_p']:.3f} | | |",
            f"| human chorus sections labelled chorus | {m['ch_found']:.3f} | | |",
            f"| our chorus sections that are human chorus | {m['ch_right']:.3f} | | |",
            f"| verse / chorus / other accuracy per human section | {m['label_acc']:.3f} | | |",
            f"| sections per song (human / ours) | {m['n_ref']:.1f} / {m['n_est']:.1f} | | |",
            "",
        ]
        if "cv" in rwc:
            out += cv_markdown(rwc["cv"])
        if per_song:
            out += [
                "<details><summary>per song</summary>",
                "",
                "| song | F@3s | F@0.5s | beat F | AMLt | downbeat F | downbeats hit | odd bars | chorus "
                "| chorus prec. | 8-bar F@3s | 8-bar F@0.5s |",
                "|---|---|---|---|---|---|---|---|---|---|---|---|",
            ]
            for r in rwc["rows"]:
                out.append(
                    f"| {r['song']} | {r['f3']:.2f} | {r['f05']:.2f} | {r['beat_f']:.2f} | {r['amlt']:.2f} | "
                    f"{r['down_f']:.2f} | {r['down_hit']:.2f} | {r['odd_bars']} | "
                    f"{r['chorus']:.2f} | {r['chorus_p']:.2f} | {r['base3']:.2f} | {r['base05']:.2f} |"
                )
            out += ["", "</details>", ""]
    if pop and not pop["rows"]:
        out += ["### POP909", "", pop["note"], ""]
    elif pop:
        m = pop["mean"]
        f3 = np.array([r.get("f3_l1", np.nan) for r in pop["rows"]])
        out += [
            f"### POP909 (dev subset, {len(pop['rows'])} piano arrangements, no drums; Dai et al. labels)",
            "",
            "Human labels are in bars; bar 1 is placed (leading rests of `melody.txt`) before the MIDI's "
            "first melody note and bars follow `beat_midi.txt` (see bench_music.pop909_reference).",
            "",
            "| measure | labelling 1 | labelling 2 | every 8 bars (labelling 1) |",
            "|---|---|---|---|",
            f"| boundary F @ 3 s | {m['f3_l1']:.3f} | {m['f3_l2']:.3f} | {m['base3_l1']:.3f} |",
            f"| boundary F @ 0.5 s | {m['f05_l1']:.3f} | {m['f05_l2']:.3f} | {m['base05_l1']:.3f} |",
            f"| sections sung / instrumental as the labels say (capitals: melody) "
            f"| {m['sung_acc_l1']:.3f} | {m['sung_acc_l2']:.3f} | |",
            f"| instrumental sections we call intro, bridge, interlude or outro "
            f"| {m['inst_found_l1']:.3f} | {m['inst_found_l2']:.3f} | |",
            "",
            f"F @ 3 s (labelling 1) per song: median {np.nanmedian(f3):.2f}, quartiles "
            f"{np.nanpercentile(f3, 25):.2f}–{np.nanpercentile(f3, 75):.2f}.",
            "",
        ]
        if pop.get("note"):
            out += [pop["note"], ""]
    if speed:
        out += [
            "### Speed",
            "",
            "| input | wall s | CPU s | target |",
            "|---|---|---|---|",
            f"| synthetic 4-minute 14-track song (33 k MIDI events) | {speed['synthetic_4min_14tracks_wall_s']:.3f} | "
            f"{speed['synthetic_4min_14tracks_cpu_s']:.3f} | < 0.3 s |",
        ]
        if "rwc_p045_3m37_14tracks_wall_s" in speed:
            out.append(
                f"| RWC_P045 (3 min 37 s, 14 tracks) | {speed['rwc_p045_3m37_14tracks_wall_s']:.3f} | "
                f"{speed['rwc_p045_3m37_14tracks_cpu_s']:.3f} | < 0.3 s |"
            )
        out += [
            "",
            f"Best of 9 runs; load average {speed['load_average']:.1f} on this 2-core machine while "
            "measuring (other jobs share it), so CPU time is the fairer figure. About half of it is mido "
            "parsing the file.",
            "",
        ]
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=("rwc", "pop909", "speed"))
    ap.add_argument("--per-song", action="store_true", help="per-song RWC table (default on)", default=True)
    ap.add_argument(
        "--pop909-step",
        type=int,
        default=0,
        help="evaluate every k-th POP909 song (default: all, or a subset under a tight budget)",
    )
    ap.add_argument("--write", action="store_true", help="also write the section into docs/BENCHMARKS.md")
    args = ap.parse_args()
    budget = Budget()  # make bench's share, counted from the start of the process
    step = args.pop909_step or (3 if 0 < budget.seconds < 300 else 1)
    speed = bench_speed() if args.only in (None, "speed") else None
    rwc = bench_rwc(args.per_song) if args.only in (None, "rwc") and (DATA / "rwc_pop_dev").is_dir() else None
    pop = (
        bench_pop909(args.per_song, step, budget)
        if args.only in (None, "pop909") and (DATA / "pop909_dev").is_dir()
        else None
    )
    text = markdown(rwc, pop, speed, args.per_song)
    print(text)
    if args.write:
        write_section(ROOT / "docs" / "BENCHMARKS.md", text)


def write_section(path: Path, section: str) -> None:
    """Replace (or append) this area's section in docs/BENCHMARKS.md, leaving the others alone."""
    text = path.read_text(encoding="utf-8") if path.is_file() else "# Benchmarks\n"
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if line.strip() == "## Music analysis"), None)
    if start is None:
        new = text.rstrip("\n") + "\n\n" + section.rstrip("\n") + "\n"
    else:
        end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
        new = (
            "\n".join(lines[:start] + section.rstrip("\n").splitlines() + [""] + lines[end:]).rstrip("\n")
            + "\n"
        )
    path.write_text(new, encoding="utf-8")


if __name__ == "__main__":
    main()
