"""audio.*: the song the viewer plays — rendered from its MIDI, or the user's recording.

From MIDI: FluidSynth with the best General MIDI SoundFont installed renders the song as raw float
samples into a pipe, and LAME (the ``lameenc`` wheel) encodes them to MP3 block by block while the
synthesiser is still playing: constant 160 kbit/s (1.2 MB a minute, under the 6 MB per 4 minutes of
issue 8) at LAME's quality 7, about eight times faster than libsndfile's MP3 encoder (issue 16).
FluidSynth renders on :data:`SYNTH_CORES` thread.
:class:`MidiRender` does this on a background thread, so ``gunbu generate`` starts it before the
analysis and the render overlaps everything else. MP3 plays in Chromium, Firefox and Safari.

Loudness: the synthesiser plays at :data:`STREAM_GAIN`, which puts the peak of General MIDI songs a
few dB under full scale; a song whose peak lands outside [:data:`ACCEPT_DBFS`, 0) dBFS (it would clip,
or is very quiet) is rendered a second time with the gain that puts its peak at :data:`PEAK_DBFS`.
FluidSynth keeps playing silence after the last note: blocks under :data:`SILENCE_DBFS` below the
peak are held back and only :data:`TAIL_S` of them is kept at the end. FluidSynth's float samples
are not clipped, so the second pass re-encodes the samples of the first, kept in a temporary file,
with the new gain: the synthesiser (most of the sound's CPU) plays each song once.

Without a synthesiser or a SoundFont, or when rendering fails, the result is None with a note: the
show is still built, silent.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np

from gunbu.errors import InputError
from gunbu.export import audio_cache
from gunbu.formats import is_audio, plays_in_browsers
from gunbu.options import ShowOptions
from gunbu.progress import Progress

SOUNDFONT_DIRS = (
    Path("/usr/share/sounds/sf2"),
    Path("/usr/share/sounds/sf3"),
    Path("/usr/share/soundfonts"),
    Path("/usr/local/share/soundfonts"),
)
# Best first: the full General MIDI sets (FluidR3 141 MB, GeneralUser, MuseScore's), then whatever
# Debian's default-GM.sf2 alternative points at, then the small TimGM6mb (6 MB) Debian also ships.
SOUNDFONT_NAMES = (
    "FluidR3_GM.sf2",
    "GeneralUser GS.sf2",
    "GeneralUser-GS.sf2",
    "MuseScore_General.sf3",
    "MuseScore_General.sf2",
    "FluidR3_GM.sf3",
    "default-GM.sf2",
    "TimGM6mb.sf2",
)
# 44.1 kHz. 32 kHz would save 29 % of FluidSynth's CPU (RWC P004: 10.0 s against 14.1 s, loaded
# machine), but the recording front end then put the demo song 'paper2', rendered and delayed 1.5 s,
# 0.7 s off its MIDI's clock (tests/audio/test_audio_input.py): not adopted until that is understood.
SAMPLE_RATE_HZ = 44100
CHANNELS = 2
# FluidSynth's master gain for the first (streamed) render: RWC-MDB-P-2001 No. 4 peaks between -4.3
# and -0.5 dBFS with it on TimGM6mb (runs differ), the demo songs lower.
STREAM_GAIN = 0.3
PEAK_DBFS = -1.0  # a second render puts the peak here
ACCEPT_DBFS = -12.0  # a streamed render peaking between this and 0 dBFS is kept as it is
MP3_KBPS = 160
# LAME's speed/quality trade-off (0 best, 9 fastest). 7 skips the psychoacoustic noise shaping, which
# at 160 kbit/s on a General MIDI render is not heard: 1.7 s of CPU for RWC P004 (241 s) against 2.9 s
# at 5 and 15 s for libsndfile's encoder (loaded machine, issue 16).
MP3_QUALITY = 7
# FluidSynth's rendering threads (synth.cpu-cores): one. A second thread halves the synthesiser's
# own wall time on an idle 2-core machine, but it waits for the first by spinning: twice the
# synthesiser's CPU (RWC P004: 22 s against 10 s), taken from the stages and the formation sheet
# running beside it. A whole `gunbu generate` with sound (RWC P004, 7 dancers, loaded machine):
# 28.8 s wall / 23.2 s CPU on one thread, 39.0 s / 28.8 s on two (issue 16).
SYNTH_CORES = 1
# FluidSynth loads only the samples the song plays (synth.dynamic-sample-loading): the render
# process holds 50 MB instead of all of FluidR3's 141 MB (174 MB), and the same sound (demo 'paper2':
# 128 dB signal-to-difference, one 64-frame block longer before the tail is cut).
RENDER_TIMEOUT_S = 600.0
BLOCK_FRAMES = 16384
# FluidSynth keeps rendering silence for seconds after the last note; cut the tail below this level
# (relative to the peak), keeping a short fade room after it.
SILENCE_DBFS = -60.0
TAIL_S = 0.3


def find_soundfont() -> Path | None:
    """``$GUNBU_SOUNDFONT`` if set, else the best General MIDI SoundFont in the usual folders."""
    env = os.environ.get("GUNBU_SOUNDFONT")
    if env:
        return Path(env) if Path(env).is_file() else None
    for name in SOUNDFONT_NAMES:
        for d in SOUNDFONT_DIRS:
            if (d / name).is_file():
                return (d / name).resolve()
    return None


def find_synthesizer() -> str | None:
    return shutil.which("fluidsynth")


def _note(progress: Progress | None, text: str) -> None:
    if progress is not None:
        progress.info(text)
    else:
        sys.stderr.write(text + "\n")


class Mp3Writer:
    """Interleaved float blocks → a constant-bit-rate MP3 file (LAME through ``lameenc``)."""

    def __init__(self, path: Path, rate: int, channels: int) -> None:
        import lameenc  # only when a song is given sound (not for --no-audio)

        self.enc = lameenc.Encoder()
        self.enc.set_bit_rate(MP3_KBPS)
        self.enc.set_in_sample_rate(rate)
        self.enc.set_channels(channels)
        self.enc.set_quality(MP3_QUALITY)
        self.file = open(path, "wb")  # noqa: SIM115 - closed in close()

    def write(self, block: np.ndarray, gain: float = 1.0) -> None:
        pcm = np.multiply(block, np.float32(32767.0 * gain), dtype=np.float32)
        np.clip(pcm, -32768, 32767, out=pcm)
        pcm = pcm.astype("<i2")
        self.file.write(self.enc.encode(pcm.tobytes()))

    def close(self) -> None:
        try:
            self.file.write(self.enc.flush())
        finally:
            self.file.close()


class _TailCutter:
    """Holds back quiet blocks; they are written once a louder block follows, or cut at the end."""

    def __init__(self, out: Mp3Writer, rate: int, gain: float = 1.0, peak: float = 0.0) -> None:
        self.out, self.gain, self.peak = out, gain, peak
        self.tail_frames = int(TAIL_S * rate)
        self.held: list[np.ndarray] = []

    def add(self, block: np.ndarray) -> None:
        level = float(np.abs(block).max()) if block.size else 0.0
        self.peak = max(self.peak, level)
        if level <= self.peak * 10 ** (SILENCE_DBFS / 20):
            self.held.append(block)
            return
        for b in self.held:
            self.out.write(b, self.gain)
        self.held = []
        self.out.write(block, self.gain)

    def finish(self) -> None:
        if self.held:
            self.out.write(np.concatenate(self.held)[: self.tail_frames], self.gain)
        self.out.close()


class MidiRender:
    """``midi`` rendered to ``out`` (an MP3) on a background thread; :meth:`result` waits for it.

    ``own_process``: the thread runs the render in a second Python process (:func:`child_main`):
    LAME holds the interpreter lock while it encodes, so on a thread of the show's process its 1.7 s
    of CPU (4 minutes of sound) would wait for, and hold up, the stages (issue 16).

    Never raises for a missing synthesiser or SoundFont, or a failed render: :meth:`result` gives
    None and notes why, and the show builds without sound.
    """

    def __init__(
        self,
        midi: Path,
        out: Path,
        timeout_s: float = RENDER_TIMEOUT_S,
        own_process: bool = False,
        cached: bool = False,
    ) -> None:
        self.midi, self.out, self.timeout_s = Path(midi), Path(out), timeout_s
        self.own_process, self.cached = own_process, cached
        self.from_cache = False
        self.notes: list[str] = []
        self.path: Path | None = None
        self._stop = threading.Event()
        self._proc: subprocess.Popen[bytes] | None = None
        self._thread = threading.Thread(target=self._run, name="gunbu-audio", daemon=True)
        self._thread.start()

    def result(self, progress: Progress | None = None) -> Path | None:
        self._thread.join()
        for text in self.notes:
            _note(progress, text)
        if self.from_cache and progress is not None:
            progress.detail(
                f"the sound of {self.midi.name} as rendered before (GUNBU_NO_CACHE=1 renders it again)"
            )
        return self.path

    def cancel(self) -> None:
        """Stop the synthesiser and the encoder (a failed or interrupted run)."""
        self._stop.set()
        deadline = time.monotonic() + 30.0
        while self._thread.is_alive() and time.monotonic() < deadline:
            proc = self._proc  # the thread may start FluidSynth after the first look
            if proc is not None and proc.poll() is None:
                _kill(proc)
            self._thread.join(timeout=0.1)
        proc = self._proc
        if proc is not None and proc.poll() is None:
            _kill(proc)
            proc.wait(timeout=10)
        self.out.unlink(missing_ok=True)

    def _run(self) -> None:
        kept = kept_render(self.midi) if self.cached else None
        if kept is not None and kept.is_file() and audio_cache.fetch(kept, self.out):
            self.path, self.from_cache = self.out, True
            return
        self._render_song()
        if kept is not None and self.path is not None and not self._stop.is_set():
            audio_cache.store(self.path, kept)

    def _render_song(self) -> None:
        if self.own_process:
            try:
                return self._run_child()
            except OSError:  # no second process here (a restricted sandbox): render on this thread
                pass
        self._run_here()

    def _run_child(self) -> None:
        """The render in a second process, its own session (a cancel stops FluidSynth with it)."""
        code = "import sys; from gunbu.export.audio import child_main; sys.exit(child_main(sys.argv[1:]))"
        cmd = [sys.executable, "-c", code, str(self.midi), str(self.out), repr(self.timeout_s)]
        proc = subprocess.Popen(
            cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
            start_new_session=True,
        )  # fmt: skip
        self._proc = proc
        out, _ = proc.communicate()
        if self._stop.is_set():
            return
        self.notes += [line for line in out.decode("utf-8", "replace").splitlines() if line.strip()]
        if proc.returncode == 0 and self.out.is_file():
            self.path = self.out
        elif not self.notes:
            self.notes.append(f"no sound: rendering {self.midi.name} failed; the show is silent")

    def _run_here(self) -> None:
        synth, soundfont = find_synthesizer(), find_soundfont()
        if synth is None:
            self.notes.append(
                "no sound: FluidSynth is not installed (apt install fluidsynth); the show is silent"
            )
            return
        if soundfont is None:
            self.notes.append(
                "no sound: no General MIDI SoundFont found (apt install fluid-soundfont-gm, or set "
                "GUNBU_SOUNDFONT); the show is silent"
            )
            return
        try:
            with tempfile.TemporaryFile(prefix="gunbu-render-") as spool:
                peak = self._render(synth, soundfont, STREAM_GAIN, spool)
                if peak <= 0 and not self._stop.is_set():
                    raise RuntimeError("the rendered song is silent")
                if not 10 ** (ACCEPT_DBFS / 20) <= peak < 1.0 and not self._stop.is_set():
                    self._encode_again(spool, 10 ** (PEAK_DBFS / 20) / peak)
            if not self._stop.is_set():
                self.path = self.out
        except Exception as e:  # OSError, RuntimeError, lameenc's errors: never fail the show
            self.out.unlink(missing_ok=True)
            if not self._stop.is_set():
                self.notes.append(f"no sound: rendering {self.midi.name} failed: {e}; the show is silent")

    def _render(self, synth: str, soundfont: Path, gain: float, spool: BinaryIO) -> float:
        """One FluidSynth run at ``gain`` streamed into the MP3 and, as raw floats, into ``spool``;
        returns the peak (1.0 = full scale)."""
        cmd = [synth, "-ni", "-q", "-g", f"{gain:.6f}", "-r", str(SAMPLE_RATE_HZ), "-O", "float"]
        cmd += ["-o", f"synth.cpu-cores={SYNTH_CORES}", "-o", "synth.dynamic-sample-loading=1"]
        cmd += ["-T", "raw", "-F", "-", str(soundfont), str(self.midi)]
        proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self._proc = proc
        timer = threading.Timer(self.timeout_s, proc.kill)
        timer.start()
        cutter = _TailCutter(Mp3Writer(self.out, SAMPLE_RATE_HZ, CHANNELS), SAMPLE_RATE_HZ)
        n = 0
        try:
            assert proc.stdout is not None
            for block in _float_blocks(proc.stdout, CHANNELS):
                if self._stop.is_set():
                    proc.kill()
                    break
                cutter.add(block)
                spool.write(block.tobytes())
                n += len(block)
        finally:
            timer.cancel()
            cutter.finish()
            err = proc.stderr.read() if proc.stderr is not None else b""
            code = proc.wait()
        if self._stop.is_set():
            return 0.0
        if code != 0 or n == 0:
            lines = err.decode("utf-8", "replace").strip().splitlines()
            why = lines[-1] if lines else f"exit status {code}"
            raise RuntimeError(f"fluidsynth failed ({why})" if code >= 0 else "fluidsynth was stopped")
        return cutter.peak

    def _encode_again(self, spool: BinaryIO, gain: float) -> None:
        """The MP3 encoded again from the first render's samples at ``gain`` (FluidSynth's floats are
        not clipped: the same samples a second render at the new gain gives, without playing it)."""
        spool.seek(0)
        cutter = _TailCutter(Mp3Writer(self.out, SAMPLE_RATE_HZ, CHANNELS), SAMPLE_RATE_HZ, gain)
        try:
            for block in _float_blocks(spool, CHANNELS):
                if self._stop.is_set():
                    break
                cutter.add(block)
        finally:
            cutter.finish()


def kept_render(midi: Path) -> Path | None:
    """Where the render of ``midi`` is kept (:mod:`gunbu.export.audio_cache`); None without the tools
    (the render then says why the show is silent) or with the cache off."""
    synth, soundfont = find_synthesizer(), find_soundfont()
    if synth is None or soundfont is None:
        return None
    try:  # the runtime library's version (a library upgraded under the same binary plays anew)
        version = subprocess.run(
            [synth, "--version"], stdin=subprocess.DEVNULL, capture_output=True, timeout=10, check=True
        ).stdout.decode("utf-8", "replace")
    except (OSError, subprocess.SubprocessError):
        return None
    settings = (
        f"{SAMPLE_RATE_HZ} {CHANNELS} {STREAM_GAIN} {PEAK_DBFS} {ACCEPT_DBFS} {MP3_KBPS} "
        f"{MP3_QUALITY} {SYNTH_CORES} {BLOCK_FRAMES} {SILENCE_DBFS} {TAIL_S}\0{version}"
    )
    return audio_cache.sound_path(Path(midi), synth, soundfont, settings)


def _float_blocks(stream: Any, channels: int) -> Iterator[np.ndarray]:
    """(frames, channels) float32 blocks read from a raw native-endian float stream."""
    size = BLOCK_FRAMES * channels * 4
    rest = b""
    while True:
        chunk = stream.read(size)  # whole blocks: small reads made the encoding thread twice as costly
        if not chunk:
            break
        data = rest + chunk
        whole = len(data) - len(data) % (channels * 4)
        rest = data[whole:]
        if whole:
            yield np.frombuffer(data[:whole], dtype=np.float32).reshape(-1, channels)


def start_render(song: Path, folder: Path, opts: ShowOptions) -> MidiRender | None:
    """The MIDI song's render into ``folder/audio.mp3`` started in a second process (issue 16: it
    overlaps the analysis and the plan), or copied from the user's cache folder when this song was
    rendered before with the same tools (:mod:`gunbu.export.audio_cache`); None when the show's
    sound is not rendered from MIDI."""
    if opts.no_audio or opts.audio is not None or is_audio(song) or not opts.render_audio:
        return None
    return MidiRender(song, folder / "audio.mp3", own_process=True, cached=True)


def child_main(argv: list[str]) -> int:
    """The render process of :meth:`MidiRender._run_child`: ``MIDI OUT TIMEOUT_S``; the notes on
    stdout, exit status 0 when ``OUT`` was written."""
    midi, out, timeout_s = argv
    render = MidiRender(Path(midi), Path(out), float(timeout_s))
    path = render.result()
    sys.stdout.write("".join(f"{text}\n" for text in render.notes))
    return 0 if path is not None else 1


def _kill(proc: subprocess.Popen[bytes]) -> None:
    """Stop ``proc`` and, when it leads its own session (the render process), FluidSynth with it."""
    try:
        if hasattr(os, "killpg") and os.getpgid(proc.pid) == proc.pid:
            os.killpg(proc.pid, signal.SIGKILL)
            return
    except OSError:  # gone already
        return
    proc.kill()


def render_audio(midi_path: str | Path, out_dir: str | Path, progress: Progress | None = None) -> Path | None:
    """Render ``midi_path`` to ``out_dir/audio.mp3`` and wait; None (with a note) when it cannot be done."""
    return MidiRender(Path(midi_path), Path(out_dir) / "audio.mp3").result(progress)


def encode_mp3(recording: Path, mp3_path: Path) -> Path:
    """Peak-normalise a recording libsndfile reads, trim its silent tail and write it as MP3."""
    import soundfile as sf  # 0.25 s to import: only when a recording is re-encoded

    info = sf.info(str(recording))
    with sf.SoundFile(str(recording)) as f:
        peak = max((float(np.abs(b).max()) for b in f.blocks(65536, dtype="float32") if b.size), default=0.0)
    if peak <= 0:
        raise RuntimeError("the recording is silent")
    channels = min(info.channels, 2)
    cutter = _TailCutter(
        Mp3Writer(mp3_path, info.samplerate, channels), info.samplerate, 10 ** (PEAK_DBFS / 20) / peak, peak
    )
    with sf.SoundFile(str(recording)) as f:
        for b in f.blocks(65536, dtype="float32", always_2d=True):
            cutter.add(b[:, :2] if channels == 2 else b[:, :1])
    cutter.finish()
    return mp3_path


def recording_for_viewer(recording: Path, folder: Path) -> Path:
    """The user's recording as ``folder/audio.*``: copied when every browser plays its format, else
    re-encoded as MP3 (an AIFF recording: Chrome and Firefox do not play AIFF)."""
    if plays_in_browsers(recording):
        out = folder / f"audio{recording.suffix.lower()}"
        shutil.copyfile(recording, out)
        return out
    out = folder / "audio.mp3"
    try:
        return encode_mp3(recording, out)
    except Exception as e:  # soundfile.LibsndfileError and friends
        out.unlink(missing_ok=True)
        raise InputError(
            f"{recording}: cannot re-encode the recording for the viewer ({e.__class__.__name__}); "
            "give it as wav, mp3, ogg or flac"
        ) from None
