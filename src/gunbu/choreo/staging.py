"""Staging the formations for the house (Gunbu's, beyond METHOD §3.3–3.4).

What a choreographer adds to eq. (1)'s formation timeline, each number in rules.toml
``[formation.audience]`` and ``[formation.timing]``:

- every formation is opened into windows (nobody hidden from the front-centre seat,
  :mod:`gunbu.stage.audience`) and kept mirror symmetric unless its shape is asymmetric by nature;
- each section stands at its own depth (the chorus forward, the intro and the bridge back);
- the front-centre place goes round the group, or to the featured dancer, who steps out of the group
  while it frames them;
- travels take the counts the music gives them (a calm passage glides, an energetic one snaps) and
  are staged: ripples, the front row first, peel-offs (:mod:`gunbu.stage.timing`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from gunbu.choreo.rules import Rules, WideRules
from gunbu.choreo.sections import SectionDesign
from gunbu.stage import Formation, Stage, Transition, plan_transition
from gunbu.stage.audience import (
    audience_ready,
    front_centre_places,
    hidden_mask,
    seen_whole,
    windows_opened,
)
from gunbu.stage.timing import designed
from gunbu.stage.transition import plan_pinned


def audience_pool(pool: list[Formation], stage: Stage, rules: Rules) -> list[Formation]:
    """The pattern pool opened into windows, mirror symmetric unless the shape is asymmetric by rule."""
    ready = audience_ready(pool, stage)
    asym = set(rules.formation.audience.asymmetric_shapes)
    keep = [f for f in ready if "lr_symmetric" in f.families or f.shape in asym]
    return keep or ready


def placed_in_depth(f: Formation, label: str, stage: Stage, rules: Rules) -> tuple[Formation, str]:
    """``f`` moved up- or downstage for a ``label`` section (rules ``[formation.audience.depth]``), with
    the reason; ``f`` itself when the section stands mid-stage or the move would hide someone."""
    share = float(rules.formation.audience.depth.get(label, 0.0))
    p = np.asarray(f.positions, dtype=float)
    room = stage.half_z_m - p[:, 1].max() if share > 0 else stage.half_z_m + p[:, 1].min()
    dz = round(share * max(0.0, float(room)), 2)
    if abs(dz) < 0.1:
        return f, ""
    where = "downstage" if dz > 0 else "upstage"
    fams = frozenset(f.families - {"fb_symmetric"})
    g = windows_opened(Formation(f"{f.name}~{where}", f.shape, p + np.array([0.0, dz]), fams), stage)
    if g is None:
        return f, ""
    return g, f"{abs(dz):.1f} m {where} for the {label} (rules [formation.audience.depth])"


def acceptable(tr: Transition, stage: Stage) -> bool:
    """Every guarantee of a change: no crossing paths, clearance, nobody hidden where the dancers arrive
    (up to ``[windows] max_dancers``: a crowd beyond it stands as drawn, as in :func:`audience_pool`)."""
    return (
        int(tr.crossings) == 0
        and float(tr.min_clearance_m) >= stage.min_clearance_m - 1e-9
        and (not seen_whole(len(tr.end)) or not hidden_mask(tr.end, stage).any())
    )


def stepped_out(
    f: Formation, stage: Stage, step_m: float, group_back: bool = False
) -> tuple[Formation, list[int]] | None:
    """``f`` with its front-centre place (or, in a group without one, its front-centre mirror pair: a
    featured duo) moved ``step_m`` further downstage: the featured dancers step out of the group, which
    frames them. Where the front of the stage leaves less than the step, the group steps back (as far
    as the back of the stage allows) to make the room. With ``group_back`` the featured dancers stay at
    the formation's front and the group steps back by the step instead (the shorter travel where the
    formation already stands forward). With the places that stepped out; None when there is no such
    place or no room."""
    places = list(front_centre_places(f.positions, stage))
    if not places:
        return None
    if "~featured" in f.name:  # a returning hook: its featured place is already out in front
        return f, places
    p = np.array(f.positions, dtype=float)
    rest = np.setdiff1d(np.arange(len(p)), places)
    others = p[rest, 1]
    front = max(float(p[places[0], 1]), float(others.max()) if len(others) else -np.inf)
    # Out in front of everybody, by a step where the stage has room (by half a step at least).
    z = min(stage.half_z_m, front + (0.0 if group_back and len(others) else step_m))
    if len(others):
        back = min(step_m - (z - float(others.max())), float(others.min()) + stage.half_z_m)
        if back > 1e-9:
            p[rest, 1] -= round(back, 2)
        if z - float(p[rest, 1].max()) < 0.5 * step_m - 1e-9:
            return None
    p[places, 1] = z
    g: Formation | None = Formation(
        f"{f.name}~featured{'~group-back' if group_back else ''}",
        f.shape,
        p,
        frozenset(f.families - {"fb_symmetric"}),
    )
    # Nearer the house the featured dancers' shadows widen: the rows behind open their windows again.
    g = windows_opened(g, stage) if g is not None and hidden_mask(p, stage).any() else g
    if g is None or g.min_spacing_m() < stage.min_spacing_m - 1e-9 or hidden_mask(g.positions, stage).any():
        return None
    if set(front_centre_places(g.positions, stage)) != set(places):
        return None
    return g, places


def featured_opening(
    f: Formation, label: str, stage: Stage, rules: Rules
) -> tuple[Formation, tuple[int, ...], str] | None:
    """``f`` with its front-centre dancer (or duo) stepped out when the song opens on a featured
    section (rules ``[formation.audience] featured_labels``), the dancers and the reason; else None."""
    au = rules.formation.audience
    out = stepped_out(f, stage, au.featured_step_m) if label in au.featured_labels else None
    if out is None:
        return None
    g, places = out
    who = tuple(int(k) for k in places)
    return g, who, f"{label}: {_names(who)} featured: step out front centre, the group frames them"


def kept_for_chorus(
    d: SectionDesign, nxt: SectionDesign | None, held_since: int, current: str, rules: Rules
) -> str:
    """Why the formation stays at the start of ``d`` ("" when it may change): ``d`` comes just before a
    featured section (the chorus) and a change there would stand too short for the chorus to change
    and feature its dancer, while the formation standing now leaves it time to."""
    featured = rules.formation.audience.featured_labels
    if nxt is None or nxt.texture.label not in featured or d.texture.label in featured:
        return ""
    stand = rules.structure.min_hold_counts + rules.travel.min_counts
    gap = nxt.start_count - d.start_count
    if gap >= stand or nxt.start_count - held_since < stand:
        return ""
    return (
        f"{d.texture.label} at count {d.start_count}: {current} kept, so that the {nxt.texture.label} at "
        f"count {nxt.start_count} can change and feature a dancer (a change here would stand only {gap} "
        "counts before it, METHOD §3.2(3))"
    )


def step_out_in_place(
    f: Formation, stage: Stage, rules: Rules, reach_m: float
) -> tuple[Transition, tuple[int, ...], str] | None:
    """The front-centre dancer (or duo) of ``f`` stepping out where the group stands (the group
    stepping back where the front of the stage is short): the change, the dancers and the reason;
    None when that breaks a guarantee or is out of ``reach_m``."""
    if "~featured" in f.name:
        return None
    here = np.asarray(f.positions, dtype=float)
    for back in (False, True):
        out = stepped_out(f, stage, rules.formation.audience.featured_step_m, group_back=back)
        if out is None:
            continue
        g, places = out
        tr = plan_transition(here, [g], stage, shift_m=0.0)
        if not acceptable(tr, stage) or float(tr.longest_distance_m) > reach_m:
            continue
        who = _standing_on(tr.end, g.positions[places])
        if who:
            how = ", the group stepping back" if back else ""
            return (
                tr,
                who,
                f"{_names(who)} featured: step out front centre where the group stands{how}, which frames them",
            )
    return None


class Centre:
    """Who stands front centre over the song: the place goes round the group (the dancer who has held it
    least, the nearest first) or to the featured dancer."""

    def __init__(self, n: int, step_m: float) -> None:
        self.step_m = step_m
        self.held = np.zeros(n, dtype=int)
        self.featured = np.zeros(n, dtype=int)

    def record(self, tr_end: np.ndarray, stage: Stage) -> tuple[int, ...]:
        who = front_centre_places(tr_end, stage)
        self.held[list(who)] += 1
        return who

    def turn_order(self, here: np.ndarray, place_xz: np.ndarray, featured: bool) -> list[int]:
        """Dancers to offer the front-centre place, best first."""
        count = self.featured if featured else self.held
        near = np.linalg.norm(here - place_xz, axis=1)
        return sorted(range(len(here)), key=lambda k: (int(count[k]), int(self.held[k]), float(near[k]), k))

    def _centre_places(self, f: Formation, stage: Stage, featured: bool) -> list[tuple[Formation, list[int]]]:
        """The formation with its front-centre place(s): for a featured dancer stepped out in front,
        else with the group stepped back behind them (the shorter travel where ``f`` stands forward),
        else as it is."""
        out: list[tuple[Formation, list[int]]] = []
        for back in (False, True) if featured else ():
            got = stepped_out(f, stage, self.step_m, group_back=back)
            if got is not None and not any(np.allclose(got[0].positions, g.positions) for g, _ in out):
                out.append(got)
        return out or [(f, list(front_centre_places(f.positions, stage)))]

    def rotate(
        self,
        here: np.ndarray,
        tr: Transition,
        stage: Stage,
        reach_m: float,
        featured: bool,
        others: Sequence[Formation] = (),
    ) -> tuple[Transition, tuple[int, ...], str]:
        """``tr``, or the same formation (else one of ``others``, the other candidates within reach) with
        the next dancer of the turn order front centre (eq. (1) for the others) when that keeps every
        guarantee and the reach; with the dancers front centre (the featured duo in a group without a
        centre place) and the reason."""
        now_at = front_centre_places(tr.end, stage)
        now = now_at[0] if now_at else None
        forms = []
        for f in [tr.formation, *[o for o in others if o.pattern != tr.formation.pattern]]:
            forms += [(g, places) for g, places in self._centre_places(f, stage, featured) if places]
        if not forms:
            return tr, (), ""
        g0, p0 = forms[0]
        order = self.turn_order(here, g0.positions[p0[0]], featured)
        if not featured and now_at and max(self.held[k] for k in now_at) == self.held[order[0]]:
            return tr, now_at, f"{_names(now_at)} front centre by eq. (1) (their turn)"
        # Everybody in turn order (each try costs one assignment), eq. (1)'s own choice last.
        offer = [k for k in order if k != now] + ([now] if now is not None else [])
        for d in offer:
            for g, places in forms:
                cand = plan_pinned(here, g, stage, d, at_xz=g.positions[places[0]])
                if cand is None or not acceptable(cand, stage) or cand.longest_distance_m > reach_m:
                    continue
                who = _standing_on(cand.end, g.positions[places])
                names = _names(who)
                instead = (
                    ""
                    if g.pattern == tr.formation.pattern
                    else f" (in {g.name} rather than {tr.formation.name})"
                )
                if featured:
                    frame = "steps back and frames" if "~group-back" in g.name else "frames"
                    return (
                        cand,
                        who,
                        f"{names} featured: step out front centre, the group {frame} them{instead}",
                    )
                how = "by eq. (1)" if d == now else "in turn"
                return cand, who, f"{names} front centre {how}{instead}"
        return tr, now_at, f"{_names(now_at)} front centre by eq. (1)" if now_at else ""


def _names(who: Sequence[int]) -> str:
    return " and ".join(f"dancer {k + 1}" for k in who)


def _standing_on(end: np.ndarray, spots: np.ndarray) -> tuple[int, ...]:
    """The dancers who arrive on ``spots`` (or on their mirror images: a mirrored variant)."""
    s = np.asarray(spots, dtype=float)
    s = np.concatenate([s, s * np.array([-1.0, 1.0])])
    d = np.linalg.norm(end[:, None, :] - s[None, :, :], axis=2).min(axis=1)
    return tuple(int(k) for k in np.flatnonzero(d < 0.05))


def music_counts(
    energy: float, median: float, high: float, need: int, t_free: int, rules: Rules
) -> tuple[int, str]:
    """The counts of a travel from the music (rules ``[formation.timing]``) and why."""
    tm = rules.formation.timing
    if energy >= high:
        want, why = tm.brisk_counts, "the most energetic quarter of the song: a quick change"
    elif energy >= median:
        want, why = tm.lively_counts, "a lively section"
    else:
        want, why = tm.calm_counts, "a calm section glides in"
    t = max(rules.travel.min_counts, min(t_free, max(need, want)))
    return t, f"{t} counts ({why}; the paths need {need})"


def design_timing(
    tr: Transition, counts: int, stage: Stage, rules: Rules, turn: int, label: str, t_free: int
) -> tuple[Transition, str, int, int]:
    """The first timing design from ``turn`` on (rules ``[formation.timing] designs``) that fits in
    ``counts`` or, when the paths leave no slack there, in up to ``[formation.timing] stage_extra_counts``
    more of the ``t_free`` counts free before the section; else everybody together. Returns
    (transition, design name, counts, next turn)."""
    tm = rules.formation.timing
    if label in tm.unison_labels or tr.window.size and np.any(tr.window != (0.0, 1.0)):
        return tr, "together", counts, turn
    step = rules.travel.step_m_per_count * (1.0 + rules.travel.step_tolerance)
    k = len(tm.designs)
    for t in range(counts, min(t_free, counts + tm.stage_extra_counts, rules.travel.max_counts) + 1):
        for i in range(k):
            kind = tm.designs[(turn + i) % k]
            out = designed(tr, kind, t, stage, tm.min_move_counts, step)
            if out is not None:
                return out, kind, t, (turn + i + 1) % k
    return tr, "together", counts, turn


def widened(pool: list[Formation], stage: Stage, n: int, wide: WideRules) -> list[Formation]:
    """A few dancers' patterns scaled up to use the stage (rules.toml [formation.wide])."""
    if n > wide.max_dancers or n < 2:
        return pool
    half_w = wide.stage_share * float(stage.width_m) / 2
    half_d = wide.stage_share * float(stage.depth_m) / 2
    out = []
    for f in pool:
        p = np.asarray(f.positions, dtype=float)
        c = (p.max(axis=0) + p.min(axis=0)) / 2
        ext = np.abs(p - c).max(axis=0)
        limits = [lim / e for lim, e in ((half_w, ext[0]), (half_d, ext[1])) if e > 1e-6]
        scale = min([wide.max_scale, *limits]) if limits else 1.0
        if scale > wide.min_scale:
            f = f.with_positions(c + (p - c) * scale)
        out.append(f)
    return out


def reachable_transition(
    here: np.ndarray, tries: list[list[Formation]], stage: Stage, reach_m: float
) -> tuple[Transition | None, int, int]:
    """METHOD eq. (1) among the candidates whose longest path is within ``reach_m`` and that keep every
    guarantee (no crossing, clearance, nobody hidden on arrival): the best candidate that fails is
    dropped and eq. (1) asked again, first on ``tries[0]``, then on the wider lists. No small shifts are
    searched: a formation stands where the choreographer placed it. Returns (transition, number of
    candidates in its list, index of that list) or (None, 0, len(tries))."""
    for i, cands in enumerate(tries):
        left = list(cands)
        while left:
            tr = plan_transition(here, left, stage, shift_m=0.0)
            if float(tr.longest_distance_m) <= reach_m and acceptable(tr, stage):
                return tr, len(cands), i
            gone = tr.formation.pattern
            rest = [c for c in left if c.pattern != gone]
            if len(rest) == len(left):
                break
            left = rest
    return None, 0, len(tries)


def free_travel_counts(b: int, t_max: int, key_spans: list[tuple[int, int, int]]) -> tuple[int, int | None]:
    """(counts, blocking accent): the longest travel ending at ``b`` (≤ ``t_max``) that leaves every strong
    accent's key motion free (the planner never lets a travel swallow them)."""
    t, blocked = t_max, None
    while t > 0:
        hit = [c for s, e, c in key_spans if s < b and e > b - t]
        if not hit:
            break
        blocked = hit[0]
        t -= 1
    return t, blocked


def same_places(a: np.ndarray, b: np.ndarray, tol_m: float) -> bool:
    """True when every place of ``a`` has a place of ``b`` within ``tol_m`` (the same picture on stage)."""
    if a.shape != b.shape:
        return False
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    return bool((d.min(axis=1) < tol_m).all() and (d.min(axis=0) < tol_m).all())


def candidates(
    pool: list[Formation], shapes: tuple[str, ...], rng: np.random.Generator, limit: int, exclude: str | None
) -> list[Formation]:
    """The patterns of ``pool`` (``gunbu.stage.patterns``) in any of ``shapes``' families (METHOD §3.3),
    other than the pattern ``exclude`` when others are there."""
    wanted = set(shapes)
    cands = [f for f in pool if f.families & wanted] or list(pool)
    # A pattern shifted or mirrored by the transition fix is still the same pattern.
    others = [c for c in cands if c.pattern != exclude]
    cands = others or cands
    if len(cands) > limit:
        # A seeded subset goes to eq. (1): seeds then give different, equally valid formations.
        idx = sorted(rng.choice(len(cands), size=limit, replace=False).tolist())
        cands = [cands[i] for i in idx]
    return cands
