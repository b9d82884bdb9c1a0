"""Rendering effect spans into light cues: colour, intensity and aim of every spot, count by count.

Each span's effect (data/lighting/effects.json) says which spots shine, when within its unit, in
which palette colours and where they point — at the dancers (following them through transitions,
``plan.positions(count)``), their centre, a sweep, a fan … — and the keyframes become cues in seconds
on the song's count grid. A follow-spot gets cues until its beam stays on its dancer at every frame.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from gunbu.choreo.model import Plan
from gunbu.lighting.cues import SNAP_S, LightCue, hex_to_rgb, rgb_to_hex
from gunbu.lighting.effects import Effect, EffectLibrary, Palette
from gunbu.lighting.params import LIGHTING
from gunbu.lighting.rig import RIG, Spot, beam_point_at_height, pan_tilt_to
from gunbu.lighting.spans import EffectSpan

P = LIGHTING.render
AIM_HEIGHT_M = P.aim_height_m  # spots on a dancer aim at the chest


@dataclass
class Key:
    count: float
    rgb: tuple[int, int, int]
    intensity: float
    target: np.ndarray | None  # [x, y, z] or None = keep aiming where the last cue pointed
    snap: bool
    effect: str


class Scene:
    """What rendering needs to know about the show: times, dancers' positions, the stage."""

    def __init__(self, plan: Plan, seed: int) -> None:
        self.plan = plan
        self.music = plan.music
        stage = plan.stage
        self.half_w = float(stage.width_m) / 2
        self.half_d = float(stage.depth_m) / 2
        self.rig = [s.placed(float(stage.width_m), float(stage.depth_m)) for s in RIG]
        self.rng = np.random.default_rng(seed + 7919)
        self.moving = [(int(t.start_count), int(t.end_count)) for t in plan.transitions]
        self._positions: dict[float, np.ndarray] = {}

    def t_s(self, count: float) -> float:
        return float(self.music.count_to_s(float(count)))

    def dancers(self, count: float) -> np.ndarray:
        """The dancers' floor positions at ``count`` (read-only; each count is looked up once)."""
        key = float(count)
        pos = self._positions.get(key)
        if pos is None:
            pos = np.asarray(self.plan.positions(key), dtype=float).reshape(-1, 2)
            pos.setflags(write=False)
            self._positions[key] = pos
        return pos

    def dancer_target(self, k: int, count: float) -> np.ndarray:
        x, z = self.dancers(count)[k]
        return np.array([x, AIM_HEIGHT_M, z])

    def tracking_counts(self, c0: float, c1: float) -> list[float]:
        """Where aim cues go: every count, every quarter count while dancers travel."""
        out = list(np.arange(c0, c1, 1.0))
        for a, b in self.moving:
            lo, hi = max(a, c0), min(b, c1)
            if hi > lo:
                out += list(np.arange(lo, hi + 1e-9, 0.25))
        return sorted(set(float(c) for c in out if c0 <= c < c1))


def spots_for(effect: Effect, rig: list[Spot]) -> list[Spot]:
    avail = [s for s in rig if s.group in effect.groups]
    if effect.lights >= len(avail):
        return avail
    idx = np.unique(np.round(np.linspace(0, len(avail) - 1, effect.lights)).astype(int))
    return [avail[i] for i in idx]


def _color(effect: Effect, palette: Palette, light_i: int, unit_k: int) -> tuple[int, int, int]:
    roles = effect.colors
    if effect.color_mode == "per_light":
        role = roles[light_i % len(roles)]
    elif effect.color_mode == "per_unit":
        role = roles[(unit_k + light_i) % len(roles)]
    else:
        role = roles[0]
    return hex_to_rgb(palette.color(role))


def _target_fn(
    effect: Effect, span: EffectSpan, scene: Scene, spot: Spot, light_i: int, n_lights: int
) -> Callable[[float], np.ndarray]:
    """Where light ``light_i`` of the span points at a count."""
    n_d = scene.plan.n_dancers
    c0, c1 = span.start_count, span.end_count
    start = scene.dancers(c0)
    aim = effect.aim
    if aim in ("dancers", "accent_group", "follow"):
        pool = list(span.dancers) if aim in ("accent_group", "follow") and span.dancers else list(range(n_d))
        order = sorted(pool, key=lambda k: (start[k][0], k))  # left to right, like the lights
        k = (
            order[int(round(light_i * (len(order) - 1) / max(n_lights - 1, 1)))]
            if len(order) > 1
            else order[0]
        )
        return lambda c: scene.dancer_target(k, c)
    if aim == "centre":
        return lambda c: np.array([0.0, 0.0, 0.0])
    if aim == "group_centroid":
        return lambda c: np.array(
            [*scene.dancers(c).mean(axis=0)[:1], AIM_HEIGHT_M, scene.dancers(c).mean(axis=0)[1]]
        )
    if aim == "audience":
        return lambda c: np.array([spot.position_m[0], 1.5, scene.half_d + 6.0])
    unit = effect.unit_counts * span.rate
    if aim == "sweep":
        width = 0.8 * scene.half_w
        phase = (light_i % 2) * 0.5

        def sweep(c: float) -> np.ndarray:
            x = (c - c0) / unit + phase
            tri = 1 - 4 * abs((x % 1.0) - 0.5)  # -1 .. 1 .. -1 over one unit
            zc = float(scene.dancers(c)[:, 1].mean())
            return np.array([width * tri, 0.0, zc])

        return sweep
    if aim == "cross":
        side = -1.0 if spot.position_m[0] < 0 else 1.0

        def cross(c: float) -> np.ndarray:
            k = int((c - c0) // unit)
            zc = float(scene.dancers(c)[:, 1].mean())
            flip = 1.0 if k % 2 == 0 else -1.0
            return np.array([-side * 0.5 * scene.half_w, 0.0, zc + flip * 0.3 * scene.half_d])

        return cross
    if aim == "fan":
        xs = np.linspace(-0.9 * scene.half_w, 0.9 * scene.half_w, max(n_lights, 2))
        end_pt = np.array([xs[light_i % len(xs)], 0.0, 0.5 * scene.half_d])

        def fan(c: float) -> np.ndarray:
            p = float(min(max((c - c0) / max(c1 - c0, 1), 0.0), 1.0))
            centre = scene.dancers(c).mean(axis=0)
            return (1 - p) * np.array([centre[0], 0.0, centre[1]]) + p * end_pt

        return fan
    # scatter (ballyhoo): a new floor point each unit, from the seeded generator
    points = scene.rng.uniform(
        [-scene.half_w * 0.9, -scene.half_d * 0.9],
        [scene.half_w * 0.9, scene.half_d * 0.9],
        size=(int(math.ceil((c1 - c0) / unit)) + 2, 2),
    )
    return lambda c: np.array([points[int((c - c0) // unit)][0], 0.0, points[int((c - c0) // unit)][1]])


def render_span(span: EffectSpan, scene: Scene, palette: Palette, lib: EffectLibrary) -> dict[int, list[Key]]:
    """Keyframes per spot id for one effect span (spots the effect does not use go dark or dim)."""
    effect = lib.get(span.effect)
    c0, c1 = float(span.start_count), float(span.end_count)
    used = spots_for(effect, scene.rig)
    bright = palette.brightness if span.role not in ("accent", "ending") else max(palette.brightness, 0.9)
    unit = max(effect.unit_counts * span.rate, 0.125)
    out: dict[int, list[Key]] = {}
    for i, spot in enumerate(used):
        target = _target_fn(effect, span, scene, spot, i, len(used))
        events: list[tuple[float, float, tuple[int, int, int]]] = []  # (count, intensity, rgb)
        n_units = int(math.ceil((c1 - c0) / unit - 1e-9))
        offset = (i * effect.step_counts * span.rate) % unit if effect.step_counts else 0.0
        full = len(effect.shine) == 1 and effect.shine[0][0] <= 0 and effect.shine[0][1] >= effect.unit_counts
        for k in range(-1 if offset else 0, n_units):
            u0 = c0 + k * unit + offset
            rgb = _color(effect, palette, i, k)
            if full:
                events.append((u0, effect.intensity_on * bright, rgb))
                continue
            events.append((u0, effect.intensity_off * bright, rgb))
            for a, b in effect.shine:
                events.append((u0 + a * span.rate, effect.intensity_on * bright, rgb))
                events.append((u0 + b * span.rate, effect.intensity_off * bright, rgb))
        # the state at the span start is the state of the last event at or before it
        events.sort(key=lambda ev: ev[0])
        before = [ev for ev in events if ev[0] <= c0 + 1e-9]
        first = before[-1] if before else events[0]
        events = [(c0, first[1], first[2])] + [ev for ev in events if c0 + 1e-9 < ev[0] < c1 - 1e-9]
        if effect.ramp == "in":
            events = [(c0, 0.0, events[0][2]), (c1 - 1e-3, effect.intensity_on * bright, events[0][2])]
        times = {ev[0] for ev in events} | set(scene.tracking_counts(c0, c1))
        if effect.aim == "sweep":  # a cue each quarter of the sweep, so the beam is seen to travel
            times |= {float(c) for c in np.arange(c0, c1 - 1e-9, unit / 4)}
        if effect.aim == "follow":
            # hold the beam on the dancer to the end of the span, so the next effect's first cue does
            # not drag it off during the last interval
            times.add(float(scene.music.s_to_count(scene.t_s(c1) - P.follow_end_s)))
        ev_t = np.array([ev[0] for ev in events])
        keys: list[Key] = []
        ts = sorted(times)
        t_arr = np.array(ts, dtype=float)
        js = np.maximum(np.searchsorted(ev_t, t_arr + 1e-9, side="right") - 1, 0).tolist()
        at_event = np.abs(ev_t[None, :] - t_arr[:, None]).min(axis=1) < 1e-9 if len(ev_t) else t_arr < 0
        for t, j, is_event in zip(ts, js, at_event.tolist(), strict=True):
            if effect.snap or j + 1 >= len(events):
                inten, rgb = events[j][1], events[j][2]
            else:  # fading effects: extra aim cues must not change the fade's shape
                w = (t - ev_t[j]) / max(ev_t[j + 1] - ev_t[j], 1e-9)
                inten = events[j][1] * (1 - w) + events[j + 1][1] * w
                c0_rgb, c1_rgb = events[j][2], events[j + 1][2]
                rgb = (
                    _mix(c0_rgb[0], c1_rgb[0], w),
                    _mix(c0_rgb[1], c1_rgb[1], w),
                    _mix(c0_rgb[2], c1_rgb[2], w),
                )
            keys.append(
                Key(
                    t, rgb, float(min(max(inten, 0.0), 1.0)), target(t), effect.snap and is_event, effect.name
                )
            )
        out[spot.id] = keys
    # Spots the effect leaves out: dark, or a dim wash on the group for follow-spots and group lights.
    dim = effect.intensity_off * bright if effect.aim in ("follow", "accent_group") else 0.0
    for spot in scene.rig:
        if spot.id in out:
            continue
        rgb = hex_to_rgb(palette.primary)
        keys = [
            Key(c, rgb, dim, _centroid_target(scene, c), effect.snap and c == c0, effect.name)
            for c in [c0] + [c for c in scene.tracking_counts(c0, c1) if c > c0]
        ]
        out[spot.id] = keys
    return out


def _centroid_target(scene: Scene, count: float) -> np.ndarray:
    p = scene.dancers(count).mean(axis=0)
    return np.array([p[0], AIM_HEIGHT_M, p[1]])


def refine_follow(keys: list[Key], spot: Spot, scene: Scene, span: EffectSpan) -> list[Key]:
    """Add cues until the follow-spot's beam is within ``follow_tolerance_m`` of its dancer at every frame."""
    if not span.dancers:
        return keys
    k = span.dancers[0]
    for _ in range(6):
        times = np.array([scene.t_s(x.count) for x in keys])
        pans, tilts = zip(*(pan_tilt_to(spot, _aimed(x)) for x in keys), strict=True)
        t0, t1 = scene.t_s(span.start_count), scene.t_s(span.end_count)
        fps = P.follow_check_fps
        frames = np.arange(math.ceil(t0 * fps), math.floor(t1 * fps - 1e-9) + 1)
        frame_t = frames / fps
        pan_f = np.interp(frame_t, times, pans)
        tilt_f = np.interp(frame_t, times, tilts)
        bad = []
        for t, p, q in zip(frame_t, pan_f, tilt_f, strict=True):
            c = float(scene.music.s_to_count(float(t)))
            hit = beam_point_at_height(spot, float(p), float(q), AIM_HEIGHT_M)
            x, z = scene.dancers(c)[k]
            if not np.all(np.isfinite(hit)) or math.hypot(hit[0] - x, hit[2] - z) > P.follow_tolerance_m:
                bad.append(c)
        if not bad:
            return keys
        proto = keys[0]
        extra = [
            Key(c, proto.rgb, _interp_intensity(keys, c), scene.dancer_target(k, c), False, proto.effect)
            for c in bad[::2] or bad
        ]
        keys = sorted(keys + extra, key=lambda x: x.count)
    return keys


def _mix(a: int, b: int, w: float) -> int:
    """A colour channel ``w`` of the way from ``a`` to ``b``."""
    return int(round(a * (1 - w) + b * w))


def _aimed(key: Key) -> np.ndarray:
    assert key.target is not None  # a follow-spot aims at its dancer at every key
    return key.target


def _interp_intensity(keys: list[Key], c: float) -> float:
    ts = [x.count for x in keys]
    return float(np.interp(c, ts, [x.intensity for x in keys]))


def to_cues(keys: list[Key], spot: Spot, scene: Scene, end_s: float) -> list[LightCue]:
    """Keyframes → cues in seconds: a dark first cue, hold cues before snaps, the final blackout."""
    keys = sorted(keys, key=lambda k: k.count)
    cues: list[LightCue] = []
    pan, tilt = spot.home_pan_deg, 0.0
    first_t = scene.t_s(keys[0].count) if keys else 0.0
    cues.append(LightCue(min(0.0, first_t), "#000000", 0.0, pan, tilt, "dark"))
    for k in keys:
        t = scene.t_s(k.count)
        if k.target is not None:
            pan, tilt = pan_tilt_to(spot, k.target)
        cue = LightCue(
            round(t, 6), rgb_to_hex(k.rgb), round(k.intensity, 4), round(pan, 3), round(tilt, 3), k.effect
        )
        prev = cues[-1]
        if k.snap and t - SNAP_S > prev.t_s + 1e-4:
            cues.append(
                LightCue(
                    round(t - SNAP_S, 6), prev.color, prev.intensity, prev.pan_deg, prev.tilt_deg, prev.effect
                )
            )
        if abs(cue.t_s - cues[-1].t_s) < 1e-4:
            cues[-1] = cue  # same instant: the later state wins
        else:
            cues.append(cue)
    last = cues[-1]
    if end_s - SNAP_S > last.t_s + 1e-4:
        cues.append(
            LightCue(
                round(end_s - SNAP_S, 6), last.color, last.intensity, last.pan_deg, last.tilt_deg, last.effect
            )
        )
    cues.append(
        LightCue(
            round(max(end_s, last.t_s + 1e-3), 6), "#000000", 0.0, last.pan_deg, last.tilt_deg, "blackout_end"
        )
    )
    return _drop_redundant(cues)


def _drop_redundant(cues: list[LightCue]) -> list[LightCue]:
    """Leave out cues that the linear interpolation of their neighbours already reproduces (a dancer
    standing still needs no tracking cue); what the light does is unchanged: every dropped cue lies
    on the line between the kept cues around it."""
    if len(cues) < 3:
        return cues

    def on_line(a: LightCue, b: LightCue, c: LightCue) -> bool:
        span = b.t_s - a.t_s
        if span <= 1e-9 or c.effect != a.effect:
            return False
        w = (c.t_s - a.t_s) / span
        ra, rb, rc = hex_to_rgb(a.color), hex_to_rgb(b.color), hex_to_rgb(c.color)
        return (
            abs(a.intensity + w * (b.intensity - a.intensity) - c.intensity) < 1e-3
            and all(abs(ra[i] + w * (rb[i] - ra[i]) - rc[i]) < 1.0 for i in range(3))
            and abs(a.pan_deg + w * (b.pan_deg - a.pan_deg) - c.pan_deg) < 0.05
            and abs(a.tilt_deg + w * (b.tilt_deg - a.tilt_deg) - c.tilt_deg) < 0.05
        )

    out = [cues[0]]
    dropped: list[LightCue] = []
    for k in range(1, len(cues) - 1):
        c, b = cues[k], cues[k + 1]
        if all(on_line(out[-1], b, x) for x in dropped + [c]):
            dropped.append(c)
        else:
            out.append(c)
            dropped = []
    out.append(cues[-1])
    return out
