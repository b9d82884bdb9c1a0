"""Fuzzing the readers (issue 17): damaged MIDI, BVH and audio files are read or refused with one
line — never a traceback, never over the time limit. Hypothesis draws the edits of the seed files of
``bench/fuzz_corpus.py`` (shared with ``bench/bench_fuzz.py``, the long run of 10,000 inputs); the
corpus of the adversarial run's cases runs whole. The suite's share: well under a minute."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

BENCH = Path(__file__).resolve().parents[1] / "bench"
spec = importlib.util.spec_from_file_location("fuzz_corpus", BENCH / "fuzz_corpus.py")
assert spec is not None and spec.loader is not None
fc = importlib.util.module_from_spec(spec)
sys.modules["fuzz_corpus"] = fc
spec.loader.exec_module(fc)

SEEDS = fc.seeds()
PER_INPUT_S = 10.0  # far below the bench's 30 s: these inputs are small


def check(outcome) -> None:  # noqa: ANN001
    assert outcome.result in ("ok", "clean"), f"{outcome.kind} {outcome.result}: {outcome.detail}"
    assert outcome.cpu_seconds < PER_INPUT_S, f"{outcome.kind} took {outcome.cpu_seconds:.1f} s of CPU"


@pytest.mark.parametrize(("name", "kind", "data"), fc.corpus(), ids=[c[0] for c in fc.corpus()])
def test_the_adversarial_corpus_is_read_or_refused_cleanly(
    tmp_path: Path, name: str, kind: str, data: bytes
) -> None:
    outcome = fc.run_one(kind, data, tmp_path)
    check(outcome)
    if "3 hours" in name or "56 minutes" in name or "25 minutes" in name or "200,000" in name:
        assert outcome.result == "clean" and ("lasts" in outcome.detail or "frames" in outcome.detail)


edits = st.lists(
    st.tuples(
        st.sampled_from(("flip", "set", "insert", "delete", "cut")), st.floats(0, 1), st.integers(0, 255)
    ),
    min_size=1,
    max_size=6,
)


def apply(data: bytes, ops: list[tuple[str, float, int]]) -> bytes:
    buf = bytearray(data)
    for op, where, value in ops:
        if not buf:
            break
        i = min(int(where * len(buf)), len(buf) - 1)
        if op == "flip":
            buf[i] ^= 1 << (value % 8)
        elif op == "set":
            buf[i] = value
        elif op == "insert":
            buf[i:i] = fc.INTERESTING[value % len(fc.INTERESTING)]
        elif op == "delete":
            del buf[i : i + 1 + value % 16]
        else:
            del buf[i:]
    return bytes(buf)


FUZZ = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@FUZZ
@given(ops=edits, which=st.integers(0, 1))
def test_damaged_midi_files(tmp_path: Path, ops: list[tuple[str, float, int]], which: int) -> None:
    check(fc.run_one("midi", apply(SEEDS["midi"][which], ops), tmp_path))


@FUZZ
@given(ops=edits, which=st.integers(0, 1))
def test_damaged_bvh_files(tmp_path: Path, ops: list[tuple[str, float, int]], which: int) -> None:
    check(fc.run_one("bvh", apply(SEEDS["bvh"][which], ops), tmp_path))


@FUZZ
@given(seed=st.integers(0, 2**32 - 1), which=st.integers(0, 1))
def test_bvh_files_with_tokens_replaced(tmp_path: Path, seed: int, which: int) -> None:
    data = fc.mutate_tokens(SEEDS["bvh"][which], np.random.default_rng(seed))
    check(fc.run_one("bvh", data, tmp_path))


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(ops=edits, which=st.integers(0, 1))
def test_damaged_wav_files(tmp_path: Path, ops: list[tuple[str, float, int]], which: int) -> None:
    check(fc.run_one("audio", apply(SEEDS["audio"][which], ops[:3]), tmp_path))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    channels=st.integers(0, 9),
    rate=st.sampled_from([0, 1, 8000, 44100, 2**31 - 1]),
    bits=st.sampled_from([0, 8, 16, 24, 32, 64]),
    claim=st.sampled_from([0, 1, 2**31, 2**32 - 1]),
)
def test_wav_headers_that_lie(tmp_path: Path, channels: int, rate: int, bits: int, claim: int) -> None:
    import struct

    body = fc.wav_bytes(seconds=1.0)[44:]
    fmt = struct.pack(
        "<HHIIHH", 1, channels, rate, (rate * channels * bits // 8) & 0xFFFFFFFF, channels * bits // 8, bits
    )
    data = b"fmt " + struct.pack("<I", 16) + fmt + b"data" + struct.pack("<I", claim) + body
    check(
        fc.run_one("audio", b"RIFF" + struct.pack("<I", (claim + 36) & 0xFFFFFFFF) + b"WAVE" + data, tmp_path)
    )
