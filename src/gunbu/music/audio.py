"""The audio front end: a recording (wav, mp3, ogg, flac) to the same ``gunbu.music/1`` analysis.

Decoding goes through soundfile (libsndfile reads WAV, FLAC, OGG and MP3) with librosa/audioread as
a fallback, block by block into a mono signal at a fixed analysis rate, so memory stays bounded by
the length limit. The count grid comes from the MIDI path's dynamic-programming beat tracker (Ellis
2007) over librosa's onset strength, with librosa's time-varying tempo, at the dance tempo of the MIDI
path; structure goes through the same
:mod:`gunbu.music.structure` module as MIDI, fed with beat-synchronous chroma, MFCC, onset strength
and loudness.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.ndimage import gaussian_filter1d, median_filter

from gunbu.errors import InputError
from gunbu.limits import MAX_SONG_S, check_samples, native_stderr_silenced, recording_seconds, too_long
from gunbu.music.audio_events import audio_accents, audio_repetitions
from gunbu.music.audio_structure import recording_sections
from gunbu.music.bounds import eight_starts, sections_from_bounds
from gunbu.music.drive import recording_drive
from gunbu.music.grid import track_beats
from gunbu.music.model import Accent, Eight, MusicAnalysis, Section
from gunbu.music.params import PARAMS

SR = 22050  # analysis rate: enough for cymbal bands up to 11 kHz
HOP = 512  # ~23 ms frames
DANCE_BPM = PARAMS.grid.dance_bpm  # dancers count at roughly 70–140 per minute, as on the MIDI path


@dataclass(frozen=True)
class Recording:
    y: np.ndarray  # mono float32 at SR
    sr: int
    duration_s: float
    path: Path


def _read_soundfile(path: Path) -> tuple[np.ndarray, int]:
    import soundfile as sf  # 0.25 s to import: only when a recording is analysed

    chunks = []
    try:
        with native_stderr_silenced(), sf.SoundFile(str(path)) as f:
            limit = MAX_SONG_S * f.samplerate
            n = 0
            for block in f.blocks(blocksize=1 << 18, dtype="float32", always_2d=True):
                n += len(block)
                if n > limit:  # a header that understates the length: stop at the limit, not at the end
                    raise too_long(str(path), n / f.samplerate)
                chunks.append(block.mean(axis=1))  # mono mixdown per block keeps memory to one channel
            rate = int(f.samplerate)
    except sf.LibsndfileError as e:
        # The header was read, the samples were not: the file is damaged. A lenient decoder would
        # skip the bad frames and the counts would jump where they are; better to say so.
        why = e.error_string.replace("Error :", "").strip().rstrip(".") or "decoding failed"
        raise InputError(
            f"{path}: the audio data is damaged ({why}); export or download the recording again"
        ) from None
    y = np.concatenate(chunks) if chunks else np.zeros(0, np.float32)
    return y, rate


def load_recording(path: str | Path) -> Recording:
    """Decode, mix down to mono and resample to :data:`SR`; InputError for anything unreadable.

    The length comes from the header first (gunbu.limits: the one limit of every input path), so a
    recording over the limit is refused before it is decoded."""
    path = Path(path)
    recording_seconds(path, str(path))
    # librosa (the optional 'audio' extra) takes seconds to import: only when a recording is analysed.
    import librosa

    sr: float
    try:
        y, sr = _read_soundfile(path)
    except InputError:
        raise
    except Exception as first:  # libsndfile could not read it: try audioread (ffmpeg) via librosa
        try:
            with warnings.catch_warnings(), native_stderr_silenced():
                warnings.simplefilter("ignore")
                y, sr = librosa.load(str(path), sr=None, mono=True, duration=MAX_SONG_S + 1.0)
            if len(y) > MAX_SONG_S * sr:
                raise too_long(str(path), len(y) / sr)
        except InputError:
            raise
        except Exception:
            raise InputError(
                f"{path}: not a readable audio file ({type(first).__name__}); give a wav, "
                "mp3, ogg or flac recording or a MIDI file"
            ) from None
    if not np.all(np.isfinite(y)):
        raise InputError(f"{path}: the audio holds invalid samples (NaN or infinity)")
    if sr != SR and len(y):
        y = librosa.resample(y, orig_sr=sr, target_sr=SR, res_type="soxr_hq")
    y = np.asarray(y, dtype=np.float32)
    duration = len(y) / SR
    # Peak of the signal less its mean: a constant offset (DC) is silence too.
    peak = float(np.max(np.abs(y - np.mean(y)))) if len(y) else 0.0
    check_samples(str(path), duration, peak, True)
    return Recording(y, SR, duration, path)


def dance_bpm(bpm: float) -> float:
    """Fold a tempo into the dance range by halving or doubling (the counting level dancers use)."""
    lo, hi = DANCE_BPM
    if bpm <= 0 or not np.isfinite(bpm):
        return 120.0
    while bpm > hi:
        bpm /= 2.0
    while bpm < lo:
        bpm *= 2.0
    return float(bpm)


@dataclass(frozen=True)
class AudioFrames:
    onset_env: np.ndarray  # (F,) onset strength
    high_flux: np.ndarray  # (F,) spectral flux above 6 kHz (cymbal-like bursts)
    low_flux: np.ndarray  # (F,) spectral flux below 150 Hz (kick drum)
    rms: np.ndarray  # (F,)
    chroma: np.ndarray  # (12, F)
    mfcc: np.ndarray  # (13, F)
    times_s: np.ndarray  # (F,)
    flux: np.ndarray  # (F,) spectral flux of the whole spectrum (the drive's yardstick)


def frame_features(rec: Recording) -> AudioFrames:
    import librosa

    y, sr = rec.y, rec.sr
    stft = np.abs(librosa.stft(y, n_fft=2048, hop_length=HOP))
    freqs = librosa.fft_frequencies(sr=sr, n_fft=2048)
    mel = librosa.feature.melspectrogram(S=stft**2, sr=sr, n_mels=96)
    log_mel = librosa.power_to_db(mel, ref=np.max)
    onset_env = librosa.onset.onset_strength(S=log_mel, sr=sr, hop_length=HOP)
    log_s = np.log1p(stft * 10.0)
    flux = np.maximum(np.diff(log_s, axis=1, prepend=log_s[:, :1]), 0.0)
    high_flux = flux[freqs >= 6000].sum(axis=0)
    low_flux = flux[freqs <= 150].sum(axis=0)
    rms = librosa.feature.rms(S=stft, frame_length=2048, hop_length=HOP)[0]
    # The tuning is one number per song: every fourth frame estimates it within 0.01 of a semitone
    # in a sixth of the time (librosa's pitch tracking over every frame was the largest cost).
    tuning = librosa.estimate_tuning(S=stft[:, ::4] ** 2, sr=sr, bins_per_octave=12)
    chroma = librosa.feature.chroma_stft(S=stft**2, sr=sr, hop_length=HOP, tuning=tuning)
    mfcc = librosa.feature.mfcc(S=log_mel, n_mfcc=13)
    n = min(len(onset_env), stft.shape[1])
    times = librosa.frames_to_time(np.arange(n), sr=sr, hop_length=HOP)
    return AudioFrames(
        onset_env[:n],
        high_flux[:n],
        low_flux[:n],
        rms[:n],
        chroma[:, :n],
        mfcc[:, :n],
        times,
        flux.sum(axis=0)[:n],
    )


def dance_tempo(onset_env: np.ndarray) -> float:
    """The song's counting tempo in the dance range, by harmonic support in the onset autocorrelation.

    A pulse at the counting tempo is reinforced by its bar (x4), half-bar (x2) and off-beat (x0.5)
    periodicities; scoring every candidate in 70–140 BPM by that sum picks the level dancers count at
    and avoids the 3:2 and 4:3 confusions of a single autocorrelation peak.
    """
    import librosa

    env = onset_env - onset_env.mean()
    frames_per_min = 60.0 * SR / HOP
    ac = librosa.autocorrelate(env, max_size=int(4 * frames_per_min / DANCE_BPM[0]) + 2)
    ac = ac / (ac[0] + 1e-12)
    lags = np.arange(len(ac))
    cand = np.linspace(DANCE_BPM[0], DANCE_BPM[1], 561)
    period = frames_per_min / cand
    score = sum(w * np.interp(period * m, lags, ac) for m, w in ((1, 1.0), (2, 0.7), (4, 0.5), (0.5, 0.3)))
    return refine_tempo(onset_env, float(cand[int(np.argmax(score))]))


def refine_tempo(onset_env: np.ndarray, bpm: float, spread: float = 0.03) -> float:
    """Fine-tune a tempo by folding the onset envelope at candidate periods: the right period stacks
    every beat's onset on one phase, so the folded profile has the sharpest peak. A tempo off by 1 %
    drifts a full beat in under two minutes, which the beat tracker cannot absorb."""
    frames_per_min = 60.0 * SR / HOP
    env = onset_env - np.median(onset_env)
    t = np.arange(len(env), dtype=float)
    best, best_score = bpm, -np.inf
    for b in np.linspace(bpm * (1 - spread), bpm * (1 + spread), 121):
        period = frames_per_min / b
        bins = np.floor((t % period) / period * 24).astype(int)
        profile = np.bincount(bins, weights=env, minlength=24) / np.maximum(
            np.bincount(bins, minlength=24), 1
        )
        score = float(profile.max() - profile.mean())
        if score > best_score:
            best, best_score = float(b), score
    return best


def track_counts(frames: AudioFrames, duration_s: float) -> np.ndarray:
    """Count times (s) at the dance tempo, following tempo changes (librosa's dynamic tempo)."""
    import librosa

    env = frames.onset_env
    if len(env) < 8 or float(env.max()) <= 0:
        return np.arange(0.0, duration_s, 0.5)
    target = dance_tempo(env)
    # Local tempo, kept near the song's counting level, smoothed over ~8 s so only real changes stay.
    local = librosa.feature.tempo(
        onset_envelope=env, sr=SR, hop_length=HOP, aggregate=None, start_bpm=target, ac_size=8.0, std_bpm=0.25
    )
    local = np.where(local > target * 1.3, local / 2, np.where(local < target / 1.3, local * 2, local))
    local = np.where((local > target * 1.2) | (local < target / 1.2), target, local)
    local = median_filter(local, size=max(3, int(8.0 * SR / HOP) | 1), mode="nearest")
    # Within 4 % the tempogram's coarse resolution is noise, not a tempo change: keep the fine tempo.
    local = np.where(np.abs(local / target - 1.0) < 0.04, target, local)
    # Ellis's DP, the MIDI path's own (gunbu.music.grid.track_beats, its tightness): one tracker for
    # both inputs, and librosa.beat's numba kernels (2.5 s CPU to load) stay unimported. The local
    # score is the onset strength smoothed over 1/32 of a period, as in Ellis's paper.
    period_f = 60.0 * SR / HOP / local
    score = gaussian_filter1d(
        env / max(float(env.std()), 1e-12), float(np.mean(period_f)) / 32, mode="constant"
    )
    beats = track_beats(score, period_f, float(PARAMS.grid.tightness)) * (HOP / SR)
    period = 60.0 / target
    if len(beats) < 4:
        return np.arange(0.0, duration_s, period)
    # Extend the grid to the ends of the recording at the local period.
    head_p = float(np.median(np.diff(beats[:5])))
    tail_p = float(np.median(np.diff(beats[-5:])))
    head = np.arange(beats[0] - head_p, -0.5 * head_p, -head_p)[::-1]
    tail = np.arange(beats[-1] + tail_p, duration_s - 0.25 * tail_p, tail_p)
    counts = np.concatenate([head, beats, tail])
    return counts[(counts >= -1e-6) & (counts < duration_s)]


def sync(x: np.ndarray, frame_times: np.ndarray, counts_s: np.ndarray, how: str = "mean") -> np.ndarray:
    """Aggregate frame features (…, F) into one column per count (…, n): count k covers the frames
    from a quarter count before it to a quarter count before the next (an onset just ahead of the
    beat belongs to it, as in the MIDI path)."""
    f = x.shape[-1]
    c = np.asarray(counts_s, float)
    period = np.diff(c, prepend=c[0] - (c[1] - c[0] if len(c) > 1 else 0.5))
    b = np.clip(np.searchsorted(frame_times, c - 0.25 * period), 0, f - 1)
    b = np.maximum.accumulate(b)
    if how == "max":
        out = np.maximum.reduceat(x, b, axis=-1)
    else:
        lengths = np.diff(np.append(b, f)).clip(min=1)
        out = np.add.reduceat(x, b, axis=-1) / lengths
    return out


def _robust01(x: np.ndarray) -> np.ndarray:
    if len(x) == 0:
        return x
    lo, hi = np.percentile(x, 2), np.percentile(x, 98)
    if hi - lo < 1e-12:
        return np.zeros(len(x))
    value: np.ndarray = np.clip((x - lo) / (hi - lo), 0.0, 1.0)
    return value


def downbeat_phase(low_c: np.ndarray, chroma_c: np.ndarray, onset_c: np.ndarray) -> int:
    """Which of four counts starts the bar. Chords change at bar lines, so with the right phase the
    counts of each bar share their harmony (the mean cosine similarity of the chroma of the bar's
    counts is highest); kick energy, harmonic change and onsets on the first count break ties (a
    chord every two counts or a kick on 1 and 3 leave phases two apart alike in one cue only)."""
    n = len(low_c)
    if n < 8:
        return 0
    c = chroma_c / np.maximum(np.linalg.norm(chroma_c, axis=0, keepdims=True), 1e-9)
    change = np.zeros(n)
    change[1:] = 1.0 - np.sum(c[:, 1:] * c[:, :-1], axis=0)
    accent = _robust01(low_c) + 0.7 * _robust01(change) + 0.3 * _robust01(onset_c)
    pairs = [(i, j) for i in range(4) for j in range(i + 1, 4)]
    hom, acc = np.zeros(4), np.zeros(4)
    for p in range(4):
        starts = np.arange(p, n - 3, 4)
        hom[p] = np.mean([np.sum(c[:, starts + i] * c[:, starts + j], axis=0).mean() for i, j in pairs])
        acc[p] = accent[p::4].mean()
    score = hom / max(float(np.std(hom)), 1e-9) + 0.5 * acc / max(float(np.std(acc)), 1e-9)
    return int(np.argmax(score))


def count_energy(rms_c: np.ndarray, onset_c: np.ndarray) -> np.ndarray:
    """Intensity per count from loudness and onset density (the audio counterparts of velocity and
    notes), smoothed over a few counts and scaled to a peak of 1."""
    loud = _robust01(20 * np.log10(np.maximum(rms_c, 1e-6)))
    energy = np.clip(0.65 * loud + 0.35 * _robust01(onset_c), 0, 1)
    if len(energy) > 2:
        energy = gaussian_filter1d(energy, 1.5, mode="nearest")
    value: np.ndarray = energy / energy.max() if len(energy) and energy.max() > 0 else energy
    return value


def analyze_recording(rec: Recording, title: str = "") -> MusicAnalysis:
    """The ``gunbu.music/1`` analysis of a decoded recording."""
    frames = frame_features(rec)
    counts = track_counts(frames, rec.duration_s)
    return analyze_frames(frames, counts, float(rec.duration_s), title or rec.path.stem, rec.path.name)


def analyze_frames(
    frames: AudioFrames, counts: np.ndarray, duration: float, title: str, source: str
) -> MusicAnalysis:
    """The analysis from a recording's frame features and its count grid (the tracked beats)."""
    n = len(counts)
    t = frames.times_s
    onset_c = sync(frames.onset_env[None, :], t, counts)[0]
    low_c = sync(frames.low_flux[None, :], t, counts)[0]
    high_c = sync(frames.high_flux[None, :], t, counts, how="max")[0]
    rms_c = sync(frames.rms[None, :], t, counts)[0]
    chroma_c = sync(frames.chroma, t, counts)
    mfcc_c = sync(frames.mfcc, t, counts)
    phase = downbeat_phase(low_c, chroma_c, onset_c)
    bars = np.arange(phase, n, 4)
    if len(bars) == 0:
        bars = np.array([0])
    loud = _robust01(20 * np.log10(np.maximum(rms_c, 1e-6)))
    energy = count_energy(rms_c, onset_c)
    min_counts = int(PARAMS.structure.min_counts)
    if n >= 2 * min_counts and len(bars) >= 2:
        dyn = np.column_stack([loud, _robust01(onset_c), _robust01(np.log1p(high_c))])
        bounds, labels = recording_sections(chroma_c, mfcc_c, dyn, energy, bars)
    else:
        bounds, labels = [0, n], ["A"]
    eights = eight_starts(bounds, int(bars[0]), n)

    sections = sections_from_bounds(labels, bounds, counts, duration)
    accents = audio_accents(counts, high_c, rms_c, onset_c, eights, duration)
    reps = audio_repetitions(frames.onset_env, frames.chroma, t, counts, eights)
    # Median over eight-count spans: beat times are quantised to analysis frames (23 ms), so single
    # intervals would bias the tempo by a frame.
    span = min(8, n - 1)
    tempo = float(60.0 * span / np.median(counts[span:] - counts[:-span])) if n > 1 else 120.0
    return MusicAnalysis(
        duration_s=duration,
        tempo_bpm=tempo,
        counts_s=tuple(float(x) for x in counts),
        downbeats_s=tuple(float(counts[i]) for i in bars),
        eights=tuple(Eight(int(c), float(counts[c])) for c in eights),
        sections=sections,
        accents=tuple(accents),
        repetitions=tuple(reps),
        intensity=tuple(float(x) for x in energy),
        title=title,
        source=source,
        drive=recording_drive(
            sync(frames.high_flux[None, :], t, counts)[0], sync(frames.flux[None, :], t, counts)[0]
        ),
        extra={"front_end": "audio"},
    )


def analyze_audio(path: str | Path) -> MusicAnalysis:
    """Analyse a recording (wav, mp3, ogg, flac) into the same analysis as a MIDI file."""
    return analyze_recording(load_recording(path))


def analyze_audio_with_midi(audio_path: str | Path, midi: MusicAnalysis) -> MusicAnalysis:
    """MIDI for the features, the recording for the clock: the MIDI analysis warped onto the beats of
    the recording, so counts, sections and accents land where the recording has them."""
    rec = load_recording(audio_path)
    frames = frame_features(rec)
    rec_counts = track_counts(frames, rec.duration_s)
    m_counts = np.asarray(midi.counts_s)
    # Align count k of the MIDI with the recording's count k + offset, the offset chosen by the
    # cross-correlation of the two intensity curves on the count grid (like with like: the raw onset
    # envelope against the smoothed MIDI intensity left a count either way nearly tied).
    best, best_score = 0, -np.inf
    t = frames.times_s
    rec_int = count_energy(
        sync(frames.rms[None, :], t, rec_counts)[0], sync(frames.onset_env[None, :], t, rec_counts)[0]
    )
    midi_int = np.asarray(midi.intensity)
    for off in range(-16, 17):
        a = np.arange(max(0, -off), min(len(midi_int), len(rec_int) - off))
        if len(a) < 8:
            continue
        score = float(np.corrcoef(midi_int[a], rec_int[a + off])[0, 1])
        if score > best_score:
            best, best_score = off, score
    k = np.arange(len(m_counts)) + best
    period = float(np.median(np.diff(rec_counts))) if len(rec_counts) > 1 else 0.5
    warped = np.where(
        (k >= 0) & (k < len(rec_counts)),
        rec_counts[np.clip(k, 0, len(rec_counts) - 1)],
        rec_counts[0] + k * period,
    )

    def warp(t: float) -> float:
        return float(np.interp(t, m_counts, warped))

    return replace(
        midi,
        counts_s=tuple(float(x) for x in warped),
        downbeats_s=tuple(warp(t) for t in midi.downbeats_s),
        eights=tuple(
            Eight(e.start_count, float(warped[min(e.start_count, len(warped) - 1)])) for e in midi.eights
        ),
        sections=tuple(
            Section(
                s.label, warp(s.start_s) if s.start_count else 0.0, warp(s.end_s), s.start_count, s.end_count
            )
            for s in midi.sections
        ),
        accents=tuple(
            Accent(float(warped[min(a.count, len(warped) - 1)]), a.count, a.kinds, a.strength)
            for a in midi.accents
        ),
        duration_s=max(float(rec.duration_s), float(warped[-1])),
        source=Path(audio_path).name,
        extra={**midi.extra, "front_end": "audio+midi", "midi_offset_counts": best},
    )
