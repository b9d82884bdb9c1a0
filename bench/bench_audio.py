"""Audio input benchmark (issues 10, 14): the recording front end on renders it was not tuned to.

    .venv/bin/python bench/bench_audio.py              # 4 RWC dev songs (every 12th) x 4 conditions
    .venv/bin/python bench/bench_audio.py --songs 12 --every 4   # 12 songs (renders take minutes each)
    .venv/bin/python bench/bench_audio.py --render     # only make the renders (cached)
    .venv/bin/python bench/bench_audio.py --set heldout  # the 6 held-out songs x the 2 SoundFonts

The audio structure (issue 14) was tuned on the renders of TUNE_SONGS with both SoundFonts and is
reported on HELD_OUT and UNSEEN (``--set tune`` / ``heldout`` / ``unseen``: only the two clean
SoundFont conditions, the tempo and noise versions being too slow to render on the shared machine).

Each RWC MIDI is rendered with FluidSynth in four conditions, so the audio path is not measured on one
synthesiser's sound: two different General MIDI SoundFonts (TimGM6mb, small, and FluidR3_GM, large;
Debian's timgm6mb-soundfont and fluid-soundfont-gm, scripts/sysdeps.sh bench), the first at a 12 %
faster tempo (every tempo event scaled, the human labels scaled with it) and the first with pink
noise added at 10 dB SNR (seeded). The recording is analysed by the audio front end and scored against
the human beats and sections with mir_eval exactly as in bench_music.py (music_eval.structure_scores:
boundaries, chorus time overlap and the per-section chorus and label measures). Nothing of the audio
path was tuned on these songs. Renders are cached in out/bench-audio/ (gitignored). Speed is CPU time
of the whole analysis in a fresh process (librosa's import and JIT included), per 4 minutes of audio.

Under ``make bench`` (``GUNBU_BENCH_BUDGET_S``) the script measures the renders that fit in its share
(cached renders first; a render still to be made only when one more fits) and says how many it measured.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import mido
import mir_eval
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "bench"))

from bench_music import est_intervals, rwc_reference  # noqa: E402
from music_eval import structure_scores  # noqa: E402
from summary import Budget  # noqa: E402

DATA = ROOT.parent / "shared" / "data" / "music" / "rwc_pop_dev"
CACHE = ROOT / "out" / "bench-audio"
SF2_DIR = Path("/usr/share/sounds/sf2")
FONTS = {"timgm6mb": SF2_DIR / "TimGM6mb.sf2", "fluidr3": SF2_DIR / "FluidR3_GM.sf2"}
TEMPO = 1.12
SNR_DB = 10.0
# condition -> (font, tempo factor, noisy)
CONDITIONS = {
    "timgm6mb": ("timgm6mb", 1.0, False),
    "fluidr3": ("fluidr3", 1.0, False),
    "timgm6mb_tempo112": ("timgm6mb", TEMPO, False),
    "timgm6mb_noise10db": ("timgm6mb", 1.0, True),
}
TUNE_SONGS = ("RWC_P001", "RWC_P009", "RWC_P017", "RWC_P025", "RWC_P033", "RWC_P041")
HELD_OUT = ("RWC_P005", "RWC_P013", "RWC_P021", "RWC_P029", "RWC_P037", "RWC_P045")
# Six more songs, rendered only after the held-out songs had been looked at song by song: unseen.
UNSEEN = ("RWC_P003", "RWC_P011", "RWC_P019", "RWC_P027", "RWC_P035", "RWC_P043")
SETS = {"tune": TUNE_SONGS, "heldout": HELD_OUT, "unseen": UNSEEN}
KEYS = ("f3", "f05", "beat_f", "amlt", "chorus", "chorus_p", "ch_found", "ch_right", "label_acc")


def _scaled_midi(mid: Path, factor: float, out: Path) -> Path:
    m = mido.MidiFile(mid)
    for tr in m.tracks:
        for msg in tr:
            if msg.type == "set_tempo":
                msg.tempo = max(1, round(msg.tempo / factor))
    m.save(out)
    return out


def _pink(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    spec = np.fft.rfft(rng.normal(size=n))
    f = np.arange(len(spec), dtype=float)
    spec[1:] /= np.sqrt(f[1:])
    spec[0] = 0
    x = np.fft.irfft(spec, n)
    return x / (np.std(x) + 1e-12)


def render(mid: Path, condition: str, timeout_s: float = 900.0) -> Path:
    import soundfile as sf

    font, factor, noisy = CONDITIONS[condition]
    CACHE.mkdir(parents=True, exist_ok=True)
    out = CACHE / f"{mid.stem}.{condition}.flac"
    if out.exists():
        return out
    if noisy:
        clean = render(mid, next(c for c, v in CONDITIONS.items() if v == (font, factor, False)), timeout_s)
        y, sr = sf.read(clean, dtype="float32")
        y = y.mean(axis=1) if y.ndim > 1 else y
        noise = _pink(len(y), seed=int(mid.stem[-3:]) if mid.stem[-3:].isdigit() else 0)
        rms = float(np.sqrt(np.mean(y**2)))
        y = y + noise * rms * 10 ** (-SNR_DB / 20)
        sf.write(out, (y / max(1.0, float(np.max(np.abs(y))))).astype(np.float32), sr)
        return out
    src = mid if factor == 1.0 else _scaled_midi(mid, factor, CACHE / f"{mid.stem}.x{factor}.mid")
    wav = CACHE / f"{mid.stem}.{condition}.wav"
    cmd = ["fluidsynth", "-ni", "-q", "-g", "0.6", "-r", "22050", "-F", str(wav), str(FONTS[font]), str(src)]
    subprocess.run(cmd, check=True, capture_output=True, timeout=timeout_s)
    y, sr = sf.read(wav, dtype="float32")
    sf.write(out, y, sr)
    wav.unlink()
    return out


def score(music, name: str, factor: float) -> dict[str, float]:  # noqa: ANN001
    ref, labels, beats, _ = rwc_reference(DATA, name)
    ref, beats = ref / factor, beats / factor
    est = est_intervals(music)
    rb, eb = mir_eval.beat.trim_beats(beats), mir_eval.beat.trim_beats(np.array(music.counts_s))
    return {
        **structure_scores(ref, labels, est, [s.label for s in music.sections]),
        "beat_f": mir_eval.beat.f_measure(rb, eb),
        "amlt": mir_eval.beat.continuity(rb, eb)[3],
    }


ANALYSE = """
import json, sys, time
t0 = time.process_time()
from gunbu.music import analyze
m = analyze(sys.argv[1])
cpu = time.process_time() - t0
print(json.dumps({"cpu_s": cpu, "doc": m.to_dict()}))
"""


RENDER_S = 240.0  # about the seconds one FluidSynth render takes on the loaded 2-core machine


def analyse_fresh(audio: Path, timeout_s: float = 900.0):  # noqa: ANN201
    """Analyse in a fresh process: the CPU time a user's one run costs (imports and JIT included)."""
    from gunbu.music.model import MusicAnalysis

    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    cmd = [sys.executable, "-c", ANALYSE, str(audio)]
    res = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env, timeout=timeout_s)
    out = json.loads(res.stdout.strip().splitlines()[-1])
    return MusicAnalysis.from_dict(out["doc"]), float(out["cpu_s"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--songs", type=int, default=4, help="how many songs (default 4)")
    ap.add_argument("--every", type=int, default=12, help="take every N-th dev song (default 12)")
    ap.add_argument("--render", action="store_true", help="only make the cached renders")
    ap.add_argument(
        "--set", choices=tuple(SETS), help="the tuning, held-out or unseen songs, the two SoundFonts only"
    )
    args = ap.parse_args()
    lines = ["## Audio input", ""]
    missing = [str(p) for p in FONTS.values() if not p.is_file()]
    if not DATA.is_dir() or missing:
        why = f"{DATA} is absent" if not DATA.is_dir() else f"SoundFonts missing: {missing}"
        print("\n".join(lines + [f"Skipped: {why} (scripts/sysdeps.sh bench installs them)."]))
        return
    songs = sorted((DATA / "midi").glob("*.mid"))[:: max(1, args.every)][: args.songs]
    conditions = dict(CONDITIONS)
    if args.set:
        songs = [DATA / "midi" / f"{s}.mid" for s in SETS[args.set]]
        conditions = {c: v for c, v in CONDITIONS.items() if c in FONTS}
    items = [(mid, cond) for mid in songs for cond in conditions]
    if args.render:
        for mid, cond in items:
            print(f"audio bench: rendering {mid.stem} {cond}", file=sys.stderr, flush=True)
            render(mid, cond)
        return
    budget = Budget()  # make bench's share, counted from the start of the process
    per, speed = measure(items, budget)
    cmd = "" if (args.songs, args.every) == (4, 12) else f" --songs {args.songs} --every {args.every}"
    cmd = f" --set {args.set}" if args.set else cmd
    done = len(speed)
    note = budget.note(done, len(items), "renders", f"bench/bench_audio.py{cmd}")
    if not done:
        print("\n".join(lines + [note or "No render was measured.", ""]))
        return
    print("\n".join(lines + markdown(per, speed, songs, cmd) + ([note, ""] if note else [])))


def _cached(mid: Path, cond: str) -> bool:
    return (CACHE / f"{mid.stem}.{cond}.flac").exists()


def measure(
    items: list[tuple[Path, str]], budget: Budget
) -> tuple[dict[str, list[dict[str, float]]], list[float]]:
    """Analyse and score the (song, condition) renders that fit in ``budget``: cached renders first,
    one still to be made only while a render more fits; an analysis is stopped at the budget's end."""
    per: dict[str, list[dict[str, float]]] = {}
    speed: list[float] = []

    def left() -> float:  # seconds a subprocess may take: the rest of the share, else 15 minutes
        return max(1.0, budget.seconds - budget.used_s() - budget.margin_s) if budget.seconds > 0 else 900.0

    if budget.seconds > 0:
        items = sorted(items, key=lambda it: not _cached(*it))  # stable: the given order otherwise
    for mid, cond in budget.take(items):
        if budget.seconds > 0 and not _cached(mid, cond) and not budget.fits(RENDER_S):
            continue
        print(f"audio bench: {mid.stem} {cond}", file=sys.stderr, flush=True)
        try:
            audio = render(mid, cond, left())
            music, cpu = analyse_fresh(audio, left())
        except subprocess.TimeoutExpired:
            print(f"audio bench: {mid.stem} {cond} stopped at the budget", file=sys.stderr, flush=True)
            break
        speed.append(cpu * 240.0 / music.duration_s)
        row = {"song": mid.stem, **score(music, mid.stem, CONDITIONS[cond][1])}
        per.setdefault(cond, []).append(row)  # type: ignore[arg-type]
    return per, speed


def markdown(
    per: dict[str, list[dict[str, float]]], speed: list[float], songs: list[Path], cmd: str
) -> list[str]:
    tuned = [p.stem for p in songs if p.stem in TUNE_SONGS]
    means = {c: {k: float(np.nanmean([r[k] for r in rows])) for k in KEYS} for c, rows in per.items()}
    allm = {k: float(np.nanmean([means[c][k] for c in per])) for k in KEYS}
    out = [
        f"Command: `.venv/bin/python bench/bench_audio.py{cmd}` — {len(songs)} RWC dev songs "
        f"({', '.join(p.stem for p in songs)}), rendered in {len(per)} conditions "
        f"({len(speed)} renders measured), analysed as recordings and scored "
        "against the human labels (mir_eval; see Music analysis). "
        + (
            f"The audio structure was tuned on {', '.join(tuned)} (issue 14's tuning songs)."
            if tuned
            else "No audio parameter was tuned on them."
        ),
        "",
        "| condition | F@3s | F@0.5s | beat F | AMLt | chorus found (time) | chorus prec. | chorus sections "
        "found | chorus sections right | label acc. |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c, m in [*means.items(), ("mean of the conditions", allm)]:
        out.append(f"| {c} | " + " | ".join(f"{m[k]:.3f}" for k in KEYS) + " |")
    out += [
        "| target | ≥ 0.72 | ≥ 0.45 | | ≥ 0.92 | ≥ 0.70 | | | | |",
        "",
        f"Speed: {np.median(speed):.1f} s CPU per 4 minutes of audio (median; max {np.max(speed):.1f} s), "
        "a fresh process per recording, librosa's import and JIT compilation included; target ≤ 10 s. "
        f"Load average {os.getloadavg()[0]:.1f} on this 2-core machine while measuring.",
        "",
    ]
    return out


if __name__ == "__main__":
    main()
