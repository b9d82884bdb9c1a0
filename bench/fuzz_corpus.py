"""Inputs for fuzzing Gunbu's readers (issue 17), shared by ``bench/bench_fuzz.py`` (the long run) and
``tests/test_fuzz.py`` (hypothesis, within the suite's time): seed files, a corpus of the cases the
adversarial run found, mutators, and :func:`run_one`, which feeds one input to a reader and sorts
the outcome.

Outcomes: ``ok`` (read), ``clean`` (a one-line GunbuError: the reader refused it), ``traceback`` (any
other exception: a bug), ``multiline`` (a GunbuError whose message is not one line: a bug too).
"""

from __future__ import annotations

import functools
import io
import signal
import struct
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import mido
import numpy as np

from gunbu.errors import GunbuError

KINDS = ("midi", "bvh", "audio")
SUFFIX = {"midi": ".mid", "bvh": ".bvh", "audio": ".wav"}
TIME_LIMIT_S = 30.0  # CPU seconds: an input that takes longer fails the limits, whatever its outcome


# -- seed inputs ---------------------------------------------------------------------------------


def midi_bytes(
    beats: int = 32,
    tempo_us: int = 500_000,
    tpb: int = 96,
    gap_beats: int = 0,
    all_at_zero: bool = False,
) -> bytes:
    """A small song: a kick and a snare on the beats and a chord every bar (format 1)."""
    mid = mido.MidiFile(type=1, ticks_per_beat=tpb)
    meta = mido.MidiTrack([mido.MetaMessage("set_tempo", tempo=tempo_us, time=0)])
    meta.append(mido.MetaMessage("time_signature", numerator=4, denominator=4, time=0))
    notes = mido.MidiTrack([mido.MetaMessage("track_name", name="Drums", time=0)])
    for b in range(beats):
        wait = 0 if all_at_zero else (tpb // 2 if b else 0) + (gap_beats * tpb if b == beats - 1 else 0)
        notes.append(
            mido.Message("note_on", channel=9, note=36 if b % 2 == 0 else 38, velocity=100, time=wait)
        )
        notes.append(
            mido.Message(
                "note_off", channel=9, note=36 if b % 2 == 0 else 38, time=0 if all_at_zero else tpb // 2
            )
        )
        if b % 4 == 0:
            for k, pitch in enumerate((60, 64, 67)):
                notes.append(mido.Message("note_on", channel=0, note=pitch, velocity=80, time=0))
                notes.append(mido.Message("note_off", channel=0, note=pitch, time=0 if k < 2 else 0))
    mid.tracks += [meta, notes]
    buf = io.BytesIO()
    mid.save(file=buf)
    return buf.getvalue()


def with_meta(data: bytes, meta: bytes) -> bytes:
    """``data`` (a file of :func:`midi_bytes`) with a raw meta event first in its second track."""
    buf = bytearray(data)
    i = buf.index(b"MTrk", 14)
    event = b"\x00\xff" + meta
    buf[i + 4 : i + 8] = (int.from_bytes(buf[i + 4 : i + 8], "big") + len(event)).to_bytes(4, "big")
    buf[i + 8 : i + 8] = event
    return bytes(buf)


def bvh_text(frames: int = 8, frame_time: str = "0.0333333", nested: int = 0, joints: int = 3) -> bytes:
    """A chain of ``joints`` joints (hips, spine, …) or ``nested`` more, with ``frames`` rows."""
    names = ["hips", "spine", "chest", "neck", "head"][: max(1, joints)] + [f"j{k}" for k in range(nested)]
    lines = ["HIERARCHY", f"ROOT {names[0]}", "{", "  OFFSET 0 0 0"]
    lines.append("  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation")
    for name in names[1:]:
        lines += [f"JOINT {name}", "{", "  OFFSET 0 10 0", "  CHANNELS 3 Zrotation Xrotation Yrotation"]
    lines += ["End Site", "{", "  OFFSET 0 5 0", "}"] + ["}"] * len(names)
    n_channels = 6 + 3 * (len(names) - 1)
    rng = np.random.default_rng(frames)
    distinct = [
        " ".join(f"{v:.4f}" for v in rng.uniform(-20, 20, n_channels)) for _ in range(min(frames, 64))
    ]
    rows = [distinct[k % len(distinct)] for k in range(frames)]
    lines += ["MOTION", f"Frames: {frames}", f"Frame Time: {frame_time}", *rows, ""]
    return "\n".join(lines).encode("ascii")


def wav_bytes(
    seconds: float = 2.0,
    rate: int = 8000,
    amplitude: float = 0.5,
    claim_bytes: int | None = None,
    bits: int = 16,
) -> bytes:
    """A PCM wav of noise; ``claim_bytes`` puts another data size in its header (a lying header)."""
    n = int(seconds * rate)
    rng = np.random.default_rng(n)
    samples = (rng.uniform(-amplitude, amplitude, n) * (2 ** (bits - 1) - 1)).astype(
        "<i2" if bits == 16 else "<i4"
    )
    body = samples.tobytes()
    size = len(body) if claim_bytes is None else claim_bytes
    fmt = struct.pack("<HHIIHH", 1, 1, rate, rate * bits // 8, bits // 8, bits)
    data = b"fmt " + struct.pack("<I", 16) + fmt + b"data" + struct.pack("<I", size & 0xFFFFFFFF) + body
    return b"RIFF" + struct.pack("<I", (size + 36) & 0xFFFFFFFF) + b"WAVE" + data


def seeds() -> dict[str, list[bytes]]:
    """Valid inputs of each kind, which the mutators start from."""
    return {
        "midi": [midi_bytes(), midi_bytes(beats=16, tempo_us=400_000, tpb=480)],
        "bvh": [bvh_text(), bvh_text(frames=3, joints=5)],
        "audio": [wav_bytes(), wav_bytes(seconds=1.0, rate=11025)],
    }


@functools.cache
def corpus() -> list[tuple[str, str, bytes]]:
    """(name, kind, bytes): the cases of issue 17's adversarial run, each refused or read cleanly."""
    hour_beats = 2 * 3600  # beats of an hour at 120 BPM
    return [
        ("midi: 3 hours, a note every beat", "midi", midi_bytes(beats=3 * hour_beats)),
        ("midi: two notes 3 hours apart", "midi", midi_bytes(beats=2, gap_beats=3 * hour_beats)),
        ("midi: the slowest tempo (56 minutes)", "midi", midi_bytes(beats=200, tempo_us=0xFFFFFF)),
        ("midi: every note at time 0", "midi", midi_bytes(all_at_zero=True)),
        ("midi: 0 ticks per beat", "midi", midi_bytes()[:12] + b"\x00\x00" + midi_bytes()[14:]),
        ("midi: cut short", "midi", midi_bytes()[:40]),
        ("midi: a key signature that does not exist", "midi", with_meta(midi_bytes(), b"\x59\x02\xfc\x02")),
        ("midi: text", "midi", b"this is not a MIDI file\n" * 10),
        ("bvh: 200,000 frames", "bvh", bvh_text(frames=200_000, joints=2)),
        ("bvh: 100,000 nested joints", "bvh", bvh_text(frames=1, nested=100_000)),
        ("bvh: Frame Time 1e9", "bvh", bvh_text(frame_time="1e9")),
        ("bvh: Frame Time 1e-9", "bvh", bvh_text(frame_time="1e-9")),
        ("bvh: Frame Time nan", "bvh", bvh_text(frame_time="nan")),
        ("bvh: zero frames", "bvh", bvh_text(frames=0)),
        ("audio: 0 samples", "audio", wav_bytes(seconds=0.0)),
        ("audio: silence", "audio", wav_bytes(amplitude=0.0)),
        ("audio: a header claiming 2 GB", "audio", wav_bytes(claim_bytes=2**31)),
        ("audio: 25 minutes of noise", "audio", wav_bytes(seconds=25 * 60, rate=1000)),
        ("audio: text named .wav", "audio", b"not a recording\n" * 50),
    ]


# -- mutators ------------------------------------------------------------------------------------

INTERESTING = [
    b"0",
    b"-1",
    b"1e9",
    b"1e-9",
    b"nan",
    b"inf",
    b"\xff\xff\xff\xff",
    b"\x00\x00\x00\x00",
    b"{",
    b"}",
]


def mutate(data: bytes, rng: np.random.Generator, n_edits: int = 0) -> bytes:
    """A few random edits: flip, overwrite with an interesting value, insert, delete, cut or repeat."""
    buf = bytearray(data)
    for _ in range(n_edits or int(rng.integers(1, 6))):
        if not buf:
            buf += b"\x00"
        op = int(rng.integers(0, 7))
        i = int(rng.integers(0, len(buf)))
        if op == 0:
            buf[i] ^= 1 << int(rng.integers(0, 8))
        elif op == 1:
            buf[i] = int(rng.integers(0, 256))
        elif op == 2:
            v = INTERESTING[int(rng.integers(0, len(INTERESTING)))]
            buf[i : i + len(v)] = v
        elif op == 3:
            buf[i:i] = bytes(rng.integers(0, 256, int(rng.integers(1, 9)), dtype=np.uint8))
        elif op == 4:
            del buf[i : i + int(rng.integers(1, 17))]
        elif op == 5:
            del buf[i:]
        else:
            j = min(len(buf), i + int(rng.integers(1, 65)))
            buf[j:j] = buf[i:j] * int(rng.integers(1, 4))
    return bytes(buf)


def mutate_tokens(text: bytes, rng: np.random.Generator) -> bytes:
    """BVH-aware edits: replace one whitespace-separated token by an interesting one, or drop it."""
    tokens = text.split(b" ")
    for _ in range(int(rng.integers(1, 4))):
        i = int(rng.integers(0, len(tokens)))
        if rng.random() < 0.2:
            del tokens[i]
            if not tokens:
                break
        else:
            tokens[i] = INTERESTING[int(rng.integers(0, len(INTERESTING)))]
    return b" ".join(tokens)


# -- running one input ---------------------------------------------------------------------------


def read_midi(path: Path) -> None:
    from gunbu.music import analyze

    analyze(path)


def read_bvh(path: Path) -> None:
    from gunbu.motion import bvh

    skel, motion = bvh.read_bvh(path)
    bvh.forward_kinematics(skel, motion)


def read_audio(path: Path) -> None:
    from gunbu.limits import check_recording
    from gunbu.music.audio import load_recording

    check_recording(path, str(path))
    load_recording(path)


READERS: dict[str, Callable[[Path], None]] = {"midi": read_midi, "bvh": read_bvh, "audio": read_audio}


@dataclass(frozen=True)
class Outcome:
    kind: str
    result: str  # ok, clean, traceback, multiline, slow
    seconds: float  # wall clock
    cpu_seconds: float  # this process's CPU: what a busy machine does not inflate
    detail: str = ""


class _TooSlow(BaseException):
    pass


@contextmanager
def _deadline(seconds: float) -> Iterator[None]:
    def fire(signum: int, frame: object) -> None:
        raise _TooSlow()

    # CPU time of this process (ITIMER_PROF): a busy machine does not make an input "slow".
    previous = signal.signal(signal.SIGPROF, fire)
    signal.setitimer(signal.ITIMER_PROF, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.signal(signal.SIGPROF, previous)


def run_one(kind: str, data: bytes, folder: Path, time_limit_s: float = TIME_LIMIT_S) -> Outcome:
    """Write ``data`` as a file of ``kind`` into ``folder`` and read it with Gunbu's reader."""
    path = folder / f"input{SUFFIX[kind]}"
    path.write_bytes(data)
    t0, c0 = time.perf_counter(), time.process_time()

    def outcome(result: str, detail: str = "") -> Outcome:
        return Outcome(kind, result, time.perf_counter() - t0, time.process_time() - c0, detail)

    try:
        with _deadline(time_limit_s):
            READERS[kind](path)
    except _TooSlow:
        return outcome("slow", f"over {time_limit_s:g} s")
    except GunbuError as exc:
        msg = str(exc)
        return outcome("clean" if "\n" not in msg and msg else "multiline", msg[:200])
    except Exception as exc:  # noqa: BLE001 - a bug in a reader: what the fuzzing is for
        return outcome("traceback", f"{type(exc).__name__}: {exc}"[:300])
    return outcome("ok")
