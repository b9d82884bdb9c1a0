"""Designing the light show from the music and the dance (METHOD §4.1).

As for the dance: key effects first — at section starts, accents, a soloist's moment, a formation
that opens, and the final accent (:mod:`~gunbu.lighting.keys`) — then the spans between keys filled
through the effect network with Dijkstra's method (:mod:`~gunbu.lighting.fill`), choosing effects
whose speed fits the dancers' motion energy: intense dancing gets rapidly changing effects, dancers
who hardly move get calm ones. The spans are rendered into cues (:mod:`~gunbu.lighting.render`):
spots aim at the dancers' positions (``plan.positions(count)``) and follow them through transitions.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from gunbu.choreo.model import Plan
from gunbu.errors import InputError
from gunbu.lighting.cues import SNAP_S, LightCue, LightTrack, rgb_to_hex, visible_changes
from gunbu.lighting.dynamics import apply_dynamics
from gunbu.lighting.effects import Effect, EffectLibrary, load_effects, palettes_for
from gunbu.lighting.fill import fill_gap
from gunbu.lighting.keys import key_effects
from gunbu.lighting.params import LIGHTING
from gunbu.lighting.render import Key, Scene, refine_follow, render_span, spots_for, to_cues
from gunbu.lighting.spans import EffectSpan
from gunbu.music.model import MusicAnalysis


def normalized_energy(motion_energy: np.ndarray, n_counts: int) -> np.ndarray:
    """Motion energy per count as its rank within the song, 0 (calmest) … 1 (most intense)."""
    e = np.asarray(motion_energy, dtype=float).reshape(-1)
    if len(e) != n_counts:
        raise InputError(
            f"motion energy has {len(e)} values for a song of {n_counts} counts; "
            "give one value per count (BakedShow.energy_per_count)"
        )
    if n_counts == 0:
        return e
    e = np.where(np.isfinite(e), e, 0.0)
    order = np.argsort(e, kind="stable")
    ranks = np.empty(n_counts)
    ranks[order] = np.arange(n_counts)
    # ties share their mean rank, so a flat stretch reads as one level
    _, inverse = np.unique(e, return_inverse=True)
    mean_rank = np.bincount(inverse, weights=ranks) / np.bincount(inverse)
    return mean_rank[inverse] / max(n_counts - 1, 1)


def plan_effects(plan: Plan, motion_energy: np.ndarray, seed: int = 0) -> list[EffectSpan]:
    """Key effects and the fills between them, covering counts 0 .. n_counts."""
    music = plan.music
    n = int(music.n_counts)
    energy = normalized_energy(motion_energy, n)
    lib = load_effects()
    rng = np.random.default_rng(seed)
    keys = key_effects(plan, energy, lib, rng)
    eights = tuple(int(e.start_count) for e in music.eights)
    spans: list[EffectSpan] = []
    cursor = 0
    prev: Effect | None = None
    for k in keys + [None]:
        stop = n if k is None else k.start_count
        nxt = None if k is None else lib.get(k.effect)
        spans += fill_gap(prev, nxt, cursor, stop, energy, lib, eights)
        if k is not None:
            spans.append(k)
            cursor = k.end_count
            prev = nxt
    return spans


def design_lights(plan: Plan, motion_energy: np.ndarray, seed: int = 0) -> list[LightTrack]:
    """Ten light tracks of cues for the plan (METHOD §4.1)."""
    music = plan.music
    if music.n_counts == 0:
        raise InputError("the song has no counts; lighting needs the count grid of the music analysis")
    spans = plan_effects(plan, motion_energy, seed)
    lib = load_effects()
    scene = Scene(plan, seed)
    rng = np.random.default_rng(seed)
    palettes = palettes_for([s.label for s in music.sections], rng)
    per_spot: dict[int, list[Key]] = {s.id: [] for s in scene.rig}
    for n, span in enumerate(spans):
        label = music.section_at(span.start_count).label
        keys = render_span(span, scene, palettes[label], lib)
        effect = lib.get(span.effect)
        if effect.overlay and n > 0:
            # the spots the overlay leaves alone carry on with the span before, without a restart
            prev = spans[n - 1]
            carried = dataclasses.replace(prev, end_count=span.end_count)
            cont = render_span(carried, scene, palettes[music.section_at(prev.start_count).label], lib)
            own = {s.id for s in spots_for(effect, scene.rig)}
            for sid in keys:
                if sid not in own:
                    keys[sid] = [k for k in cont[sid] if k.count >= span.start_count - 1e-9]
        for sid, lst in keys.items():
            if (
                span.effect == "follow_solo"
                and lst
                and lst[0].intensity > 0.5 * lib.get(span.effect).intensity_on
            ):
                spot = next(s for s in scene.rig if s.id == sid)
                lst = refine_follow(lst, spot, scene, span)
            per_spot[sid] += lst
    end_s = float(max(music.duration_s, scene.t_s(music.n_counts)))
    tracks = []
    for spot in scene.rig:
        tracks.append(
            LightTrack(
                spot.id,
                spot.position_m.copy(),
                spot.beam_angle_deg,
                to_cues(per_spot[spot.id], spot, scene, end_s),
            )
        )
    # The levels of the whole song: the chorus brightest, the quietest passages darkest, builds.
    apply_dynamics(tracks, music)
    _mark_unmarked_accents(tracks, music, lib)
    return tracks


def _mark_unmarked_accents(tracks: list[LightTrack], music: MusicAnalysis, lib: EffectLibrary) -> None:
    """Issue 7: every accent of strength ≥ 0.5 has a visible light change within one count.  Where a
    calm accent effect blended into what was already lit, the front centre spots flash white on it
    (or blink to black for half a count where they were already bright)."""
    changes = np.sort(np.concatenate([visible_changes(t) for t in tracks] + [np.zeros(0)]))
    flash = [t for t in tracks if t.id in LIGHTING.keys.flash_spots]
    for a in music.accents:
        if a.strength < LIGHTING.keys.accent_min_strength:
            continue
        t = float(a.t_s)
        one = music.count_to_s(a.count + 1) - music.count_to_s(a.count)
        if len(changes) and np.min(np.abs(changes - t)) <= one:
            continue
        for tr in flash:
            before = tr.state_at(t - SNAP_S)
            after_t = t + one / 2
            after = tr.state_at(after_t)
            new = [
                LightCue(
                    round(t - SNAP_S, 6),
                    rgb_to_hex(before["rgb"][0]),
                    float(before["intensity"][0]),
                    float(before["pan_deg"][0]),
                    float(before["tilt_deg"][0]),
                    "accent_flash",
                ),
                # a flash where it was dim, a blink to black where it was already bright
                LightCue(
                    round(t, 6),
                    "#ffffff",
                    1.0 if before["intensity"][0] < 0.6 else 0.0,
                    float(before["pan_deg"][0]),
                    float(before["tilt_deg"][0]),
                    "accent_flash",
                ),
                LightCue(
                    round(after_t, 6),
                    rgb_to_hex(after["rgb"][0]),
                    float(after["intensity"][0]),
                    float(after["pan_deg"][0]),
                    float(after["tilt_deg"][0]),
                    "accent_flash",
                ),
            ]
            keep = [c for c in tr.cues if not (t - SNAP_S - 1e-4 <= c.t_s <= after_t + 1e-4)]
            tr.cues = sorted(keep + new, key=lambda c: c.t_s)
