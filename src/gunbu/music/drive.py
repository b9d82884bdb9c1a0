"""A song's drive: how much of it a beat drives, on one scale for every song (Gunbu's addition).

The per-count ``intensity`` (METHOD §4.1) is scaled to the song's own loudest moment, so a piano
ballad and a dance track both reach 1 and both average about 0.7: it says where a song is calm or
busy, not whether the song is calm. The style a show dances (``--style auto``: lyrical jazz for a
ballad, krump or house for a driving track) needs the second, so the drive is an absolute measure
with a plain meaning: **the share of the song's counts on which a drum kit plays** (kick, snare or
hi-hat; toms, cymbals alone and hand percussion do not keep a beat). A ballad with no drums is 0, a
pop song whose drums enter at the first chorus about 0.7, a dance track 1.

A MIDI file says which notes are drums. A recording does not: a count is a drum count when at least
a quarter of its spectral flux (the onsets' energy) lies above 6 kHz, where hi-hats, snares and
cymbals sound and a piano, strings or a bass hardly reach (:data:`HIGH_FLUX_SHARE`). Checked
count by count against the MIDI drums on renders of 12 RWC dev songs (FluidR3 and TimGM6mb) and 16
POP909 piano arrangements (FluidR3): per-count AUC 0.95; song drives 0.77–0.98 for the RWC renders
(their MIDI: 0.81–0.98) and 0.02–0.25 for POP909 (0). Leave-one-song-out on that set puts the best
share at 0.275–0.3; a quarter is kept, because at 0.3 one render (RWC P037, TimGM6mb) already falls to
0.30. A sung recording adds sibilants above 6 kHz, so a ballad with vocals reads higher than its
piano alone (docs/MUSIC.md, 'Drive').
"""

from __future__ import annotations

import numpy as np

from gunbu.music.features import CountFeatures

# Drum classes of gunbu.music.features.drum_class that keep a beat: kick 0, snare 1, hi-hat 2.
BEAT_CLASSES = (0, 1, 2)
# A recording's count is a drum count when at least this share of its spectral flux is above 6 kHz.
HIGH_FLUX_SHARE = 0.25


def midi_drive(f: CountFeatures) -> float:
    """Share of counts with a kick, snare or hi-hat onset (MIDI: the drum notes are in the file)."""
    return _share(f.drums[:, list(BEAT_CLASSES)].sum(axis=1) > 0)


def recording_drive(high_flux_c: np.ndarray, flux_c: np.ndarray) -> float:
    """Share of counts whose spectral flux is at least :data:`HIGH_FLUX_SHARE` above 6 kHz (per count:
    the mean flux above 6 kHz and of the whole spectrum)."""
    share = np.asarray(high_flux_c) / np.maximum(np.asarray(flux_c), 1e-12)
    return _share(share >= HIGH_FLUX_SHARE)


def _share(drum_counts: np.ndarray) -> float:
    """The drive from a per-count drum mask (0 for a song without counts)."""
    return round(float(np.mean(drum_counts)), 4) if len(drum_counts) else 0.0
