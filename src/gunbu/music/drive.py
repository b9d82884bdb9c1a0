"""A song's drive: how much of it a beat drives, on one scale for every song (Gunbu's addition).

The per-count ``intensity`` (METHOD §4.1) is scaled to the song's own loudest moment, so a piano
ballad and a dance track both reach 1 and both average about 0.7: it says where a song is calm or
busy, not whether the song is calm. The style a show dances (``--style auto``: lyrical jazz for a
ballad, krump or house for a driving track) needs the second, so the drive is an absolute measure
with a plain meaning: **the share of the song's counts on which a drum kit plays** (kick, snare or
hi-hat; toms, cymbals alone and hand percussion do not keep a beat). A ballad with no drums is 0, a
pop song whose drums enter at the first chorus about 0.7, a dance track 1.
"""

from __future__ import annotations

import numpy as np

from gunbu.music.features import CountFeatures

# Drum classes of gunbu.music.features.drum_class that keep a beat: kick 0, snare 1, hi-hat 2.
BEAT_CLASSES = (0, 1, 2)


def midi_drive(f: CountFeatures) -> float:
    """Share of counts with a kick, snare or hi-hat onset (MIDI: the drum notes are in the file)."""
    if f.drums.size == 0 or len(f.drums) == 0:
        return 0.0
    kit = f.drums[:, list(BEAT_CLASSES)].sum(axis=1) > 0
    return round(float(np.mean(kit)), 4)
