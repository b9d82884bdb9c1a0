"""Steps 3(b) and 4 of METHOD §3.1: the formation of every section and the travel between them.

At each structure change the candidates are the patterns of the families the section's moves ask for
(METHOD §3.3), eq. (1) picks the one the dancers reach with the least total travel and no crossing
paths (:func:`gunbu.stage.plan_transition`), and everybody travels with the same move in the same
counts, arriving on count 1 of the new section (§3.4). A formation stands at least two eights
(§3.2(3)); strong accents keep their key motions (a travel never swallows them); a returning hook
comes back in its formation (Gunbu's addition).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

import gunbu.choreo.allocation as alloc
from gunbu.choreo.context import PlanContext
from gunbu.choreo.keymotions import MoveInfo, hit_offset
from gunbu.choreo.model import Decision, FormationSpan, PinNote, TransitionSpan
from gunbu.choreo.rules import Rules, counts_text
from gunbu.choreo.sections import SectionDesign, shape_list
from gunbu.choreo.seeding import rng_for
from gunbu.choreo.staging import (
    Centre,
    audience_pool,
    candidates,
    design_timing,
    featured_opening,
    free_travel_counts,
    kept_for_chorus,
    music_counts,
    placed_in_depth,
    reachable_transition,
    same_places,
    step_out_in_place,
    widened,
)
from gunbu.choreo.texture import calm_between
from gunbu.choreo.travel import choose_travel_move, local_tempo_bpm, rank_travel_kinds, travel_counts
from gunbu.stage import Formation, Transition, patterns


@dataclass
class FormationPlan:
    spans: list[FormationSpan]
    transitions: list[TransitionSpan]
    decisions: list[Decision]
    pins: list[PinNote] = field(default_factory=list)  # what the user's pins decided (gunbu.choreo.pins)


def strong_key_spans(
    designs: list[SectionDesign], moves: dict[str, MoveInfo], rules: Rules
) -> list[tuple[int, int, int]]:
    """(start, end, accent count) of the key motion every strong accent needs; travel must leave them free."""
    strong = rules.accents.strong
    out = []
    for d in designs:
        t = d.texture
        for a in (*t.far_accents, *t.close_accents):
            if a.strength < strong:
                continue
            m = moves[d.accent_move[a.count - t.start_count]]
            s = max(0, a.count - hit_offset(m))
            out.append((s, s + m.counts, a.count))
    return out


def choose_formations(designs: list[SectionDesign], ctx: PlanContext) -> FormationPlan:
    """The formation timeline of the whole song: the opening formation, then one change per section
    where the rules allow it (see the module docstring)."""
    chooser = _Chooser(designs, ctx)
    if ctx.edits is not None and ctx.edits.pins_planning:
        from gunbu.choreo.pins import choose_with_pins  # the user's pins (gunbu.edits/1)

        return choose_with_pins(chooser, designs, ctx)
    chooser.open(designs[0])
    previous_start = 0
    for i, d in enumerate(designs[1:], start=1):
        # `entered`: where the section before this one began
        entered, previous_start = previous_start, d.start_count
        before = len(chooser.transitions)
        nxt = designs[i + 1] if i + 1 < len(designs) else None
        why = kept_for_chorus(d, nxt, chooser.held_since, chooser.current.name, ctx.rules)
        if why and not chooser.featured_at:  # while nobody is featured, the chorus gets its change
            chooser.held(d.start_count, why)
            continue
        chooser.change_at(d, entered)
        if len(chooser.transitions) == before:
            chooser.late_change(d, entered)
        chooser.step_out_within(d)
    return chooser.result()


class _Chooser:
    """The state of the formation timeline while it is chosen section by section."""

    def __init__(self, designs: list[SectionDesign], ctx: PlanContext) -> None:
        music, n, stage, moves, rules = ctx.music, ctx.n, ctx.stage, ctx.moves, ctx.rules
        self.music, self.n, self.stage, self.moves, self.rules, self.seed = (
            music,
            n,
            stage,
            moves,
            rules,
            ctx.seed,
        )
        # The pattern library for n dancers, read once (it holds a pattern of every shape family).
        self.pool = audience_pool(
            widened(list(patterns(n, stage)), stage, n, rules.formation.wide), stage, rules
        )
        energies = sorted(d.texture.energy for d in designs)
        self.energy_median, self.intensity = float(np.median(energies)), np.asarray(music.intensity, float)
        self.energy_high = float(np.quantile(energies, 0.75)) if len(energies) > 3 else 2.0
        self.centre = Centre(n, rules.formation.audience.featured_step_m)
        self.design_turn = 0
        self.featured_at: dict[int, tuple[int, ...]] = {}  # arrival count -> the featured dancers
        self.same_m = rules.formation.same_places_m
        self.min_hold = rules.structure.min_hold_counts
        self.min_travel = rules.travel.min_counts
        self.max_travel = rules.travel.max_counts
        self.step_m = rules.travel.step_m_per_count
        self.limit = rules.formation.max_candidates
        self.repeat_labels = set(rules.structure.repeat_labels)
        self.key_spans = strong_key_spans(designs, moves, rules)
        self.decisions: list[Decision] = []
        self.transitions: list[TransitionSpan] = []
        self.spans: list[tuple[int, Formation, str]] = []  # (start, placed formation, reason)
        self.hook_formation: dict[str, Formation] = {}
        self.held_since = 0

    def open(self, d0: SectionDesign) -> None:
        rng = rng_for(self.seed, "formation", d0.key)
        cands = candidates(self.pool, d0.shapes, rng, self.limit, None)
        first, depth_why = placed_in_depth(
            cands[int(rng.integers(len(cands)))], d0.texture.label, self.stage, self.rules
        )
        order = alloc.stage_order(first.positions)
        # Dancer 1 stands on the audience's left: number the first formation's places as the audience reads them.
        self.current = first.with_positions(np.asarray(first.positions, dtype=float)[order])
        self.spans.append((0, self.current, f"{d0.texture.label}: {first.name} ({d0.shape_rule})"))
        where = f"; {depth_why}" if depth_why else ""
        self.decisions.append(
            Decision(0, 0, "formation", f"opening formation {first.name}; {d0.shape_rule}{where}")
        )
        self.feature_opening(d0)
        self.centre.record(np.asarray(self.current.positions, dtype=float), self.stage)
        if d0.texture.label in self.repeat_labels:
            self.hook_formation[d0.texture.label] = first

    def feature_opening(self, d0: SectionDesign) -> None:
        """A song that opens on a featured section (a chorus) opens with its front-centre dancer (or
        duo) stepped out in front of the group (:func:`~gunbu.choreo.staging.featured_opening`)."""
        out = featured_opening(self.current, d0.texture.label, self.stage, self.rules)
        if out is not None:
            self.current, who, why = out
            self.spans[-1] = (0, self.current, f"{self.spans[-1][2]}; featured")
            self.centre.featured[list(who)] += 1
            self.featured_at[0] = who
            self.decisions.append(Decision(0, d0.end_count, "featured", why, who))

    def late_change(self, d: SectionDesign, entered: int) -> None:
        """A featured section (the chorus) that could not change on its first count (an accent in the
        way, the formation stood too short) changes later in it: on the first eight (else count) where
        the travel is free and the new formation still stands its time in the section."""
        if d.texture.label not in self.rules.formation.audience.featured_labels:
            return
        eights = {int(x.start_count) for x in self.music.eights}
        first = max(self.held_since + self.min_hold + self.min_travel, d.start_count + 1)
        best, kept = self.min_travel - 1, len(self.decisions)
        for e in sorted(range(first, d.end_count - self.min_hold + 1), key=lambda c: (c not in eights, c)):
            t_free = free_travel_counts(
                e, min(e - self.held_since - self.min_hold, self.max_travel), self.key_spans
            )[0]
            if t_free <= best:
                continue  # no more reach than a count already tried
            best, before = t_free, len(self.transitions)
            self.change_at(replace(d, texture=replace(d.texture, start_count=e)), entered)
            if len(self.transitions) > before:
                return
            del self.decisions[kept:]  # the section's own held decision says why it kept its formation

    def step_out_within(self, d: SectionDesign) -> None:
        """While the song has featured nobody, a featured section whose change featured nobody (held, or
        no room on arrival) has its front-centre dancer step out later in it (on an eight when the
        accents let the travel end there, else on the first count they do), once the formation has
        stood its time, and only where the step-out formation stands its own two eights in the section
        (METHOD §3.2(3); an eight out in front made a formation shorter than the rule)."""
        if d.texture.label not in self.rules.formation.audience.featured_labels or self.featured_at:
            return
        eights = {int(x.start_count) for x in self.music.eights}
        first = max(self.held_since + self.min_hold + self.min_travel, d.start_count + 1)
        for e in sorted(range(first, d.end_count - self.min_hold + 1), key=lambda c: (c not in eights, c)):
            room = min(e - self.held_since - self.min_hold, self.max_travel)
            t_free, _ = free_travel_counts(e, room, self.key_spans)
            reach_m = t_free * self.step_m * (1.0 + self.rules.travel.step_tolerance)
            out = step_out_in_place(self.current, self.stage, self.rules, reach_m)
            if t_free < self.min_travel or out is None:
                continue
            tr, who, why = out
            self.centre.record(tr.end, self.stage)
            self.centre.featured[list(who)] += 1
            self.featured_at[e] = who
            self.decisions.append(Decision(e, d.end_count, "featured", f"{d.texture.label}: {why}", who))
            sub = replace(d, texture=replace(d.texture, start_count=e))
            rng = rng_for(self.seed, "formation", d.key, e)
            self.travel(sub, tr, t_free, e, f"{tr.formation.name}: {why}", rng)
            return

    def held(self, b: int, why: str) -> None:
        self.decisions.append(Decision(b, b, "held", why))

    def change_at(self, d: SectionDesign, entered: int) -> None:
        """A change of formation at the start of ``d``, or a decision saying why the formation stays."""
        b, label = d.start_count, d.texture.label
        window = self.travel_window(d)
        if window is None:
            return
        t_free, arrive = window
        # METHOD §3.4: a travel is walked at a comfortable step; the time free before the section bounds
        # how far the dancers can go, so only formations within that reach are candidates.
        reach_m = t_free * self.step_m * (1.0 + self.rules.travel.step_tolerance)
        rng = rng_for(self.seed, "formation", d.key, b)
        hook = self.hook_formation.get(label) if label in self.repeat_labels else None
        here = np.asarray(self.current.positions, dtype=float)
        offer = self.tries(d, hook, here, rng, entered)
        if offer is None:
            return
        tries, variation = offer
        # Each section stands at its own depth (rules [formation.audience.depth]); a returning hook
        # already stands where it stood.
        depth_why: dict[str, str] = {}
        if hook is None:
            placed = [[placed_in_depth(f, label, self.stage, self.rules) for f in lst] for lst in tries]
            depth_why = {g.name: why for lst in placed for g, why in lst if why}
            tries = [[g for g, _ in lst] for lst in placed]
        tr, n_cands, wide = reachable_transition(here, tries, self.stage, reach_m)
        if tr is None:
            self.held(
                b,
                f"{label} at count {b}: no candidate formation is within "
                f"{reach_m:.1f} m ({t_free} counts free to travel at {self.step_m:.1f} m per count, "
                f"METHOD §3.4); {self.current.name} kept",
            )
            return
        if float(tr.total_distance_m) < self.rules.formation.min_change_m_per_dancer * self.n:
            self.held(
                b,
                f"{label} at count {b}: the best candidate is where the "
                f"dancers already stand; {self.current.name} kept",
            )
            return
        if variation:
            assert hook is not None
            shape_why = f"returns in {tr.formation.name}, a variation of its formation {hook.name} (the hook)"
        elif hook is not None:
            shape_why = f"returns in {tr.formation.name} (the hook)"
        elif wide < 2:
            shape_why = f"{tr.formation.name} by eq. (1) among {n_cands} candidates ({d.shape_rule})"
        else:
            shape_why = (
                f"{tr.formation.name} by eq. (1) among {n_cands} patterns within {reach_m:.1f} m: no "
                f"{shape_list(d.shapes)} formation is reachable in the {t_free} counts free to travel"
            )
        if tr.formation.name in depth_why:
            shape_why += f", {depth_why[tr.formation.name]}"
        featured = label in self.rules.formation.audience.featured_labels
        others = tries[wide] if hook is None and wide < len(tries) else []
        tr, who, centre_why = self.centre.rotate(here, tr, self.stage, reach_m, featured, others)
        self.centre.record(tr.end, self.stage)
        if centre_why:
            shape_why += f"; {centre_why}"
        if featured and who and "~featured" in tr.formation.name:
            self.centre.featured[list(who)] += 1
            self.featured_at[arrive] = who
            self.decisions.append(Decision(b, d.end_count, "featured", f"{label}: {centre_why}", who))
        self.travel(d, tr, t_free, arrive, shape_why, rng)

    def travel_window(self, d: SectionDesign) -> tuple[int, int] | None:
        """(counts free to travel, arrival count) before ``d``, or None (and a decision) when the
        formation must stay: too little song left, stood too short, or a strong accent in the way."""
        b, label = d.start_count, d.texture.label
        if self.music.n_counts - b < self.min_hold:
            self.held(
                b,
                f"{label} at count {b}: fewer than {counts_text(self.min_hold)} left, "
                f"formation {self.current.name} kept (METHOD §3.2(3))",
            )
            return None
        room = b - self.held_since - self.min_hold
        if room < self.min_travel:
            self.held(
                b,
                f"{label} at count {b}: {self.current.name} has stood only "
                f"{b - self.held_since} counts; with {counts_text(self.min_hold)} of standing (METHOD §3.2(3)) "
                f"and {self.min_travel} counts of travel it cannot change before count "
                f"{self.held_since + self.min_hold + self.min_travel}; kept",
            )
            return None
        t_free, blocked = free_travel_counts(b, min(room, self.max_travel), self.key_spans)
        arrive = b
        if t_free < self.max_travel and blocked is not None:
            # "Start the travel earlier": when a strong accent just before the section leaves too few counts,
            # the dancers may arrive before its key motion (within half an eight) and dance it in place.
            early = [
                s0 for s0, _e, _c in self.key_spans if b - self.rules.travel.early_arrival_counts <= s0 < b
            ]
            if early:
                a0 = min(early)
                room0 = a0 - self.held_since - self.min_hold
                t0, _ = free_travel_counts(a0, min(room0, self.max_travel), self.key_spans)
                if t0 > t_free:
                    arrive, t_free = a0, t0
        if t_free < self.min_travel:
            self.held(
                b,
                f"{label} at count {b}: the accent at count {blocked} leaves "
                f"no counts to travel; {self.current.name} kept",
            )
            return None
        return t_free, arrive

    def tries(
        self,
        d: SectionDesign,
        hook: Formation | None,
        here: np.ndarray,
        rng: np.random.Generator,
        entered: int,
    ) -> tuple[list[list[Formation]], bool] | None:
        """(candidate lists for eq. (1), widest last; whether a hook returns in a variation), or None
        when a returning hook already stands in its formation."""
        b, label, current = d.start_count, d.texture.label, self.current
        if hook is not None and (
            hook.pattern == current.pattern
            or same_places(np.asarray(hook.positions, dtype=float), here, self.same_m)
        ):
            if self.held_since >= entered:
                self.decisions.append(
                    Decision(b, b, "hook", f"{label} returns: already in its formation {hook.name}")
                )
                return None
            # METHOD §3.2(3): the structure changed since the formation came (it stood through other
            # sections), so the returning hook shows a variation of its formation: same families, new places.
            moved = self.moved_pool(here)
            fams = tuple(sorted(hook.families))
            return [
                candidates(moved, fams, rng, self.limit, current.pattern),
                candidates(moved, fams, rng, len(moved), current.pattern),
            ], True
        if hook is not None:
            return [[hook, hook.mirrored()]], False
        # A new formation must stand somewhere else: drop patterns on the places already taken.
        moved = self.moved_pool(here)
        cands = candidates(moved, d.shapes, rng, self.limit, current.pattern)
        # When the seeded subset is out of reach, the nearer patterns of the same families, then any
        # pattern within reach (a change of formation at a structure change, METHOD §3.2(3)).
        return [
            cands,
            candidates(moved, d.shapes, rng, len(moved), current.pattern),
            [f for f in moved if f.pattern != current.pattern],
        ], False

    def moved_pool(self, here: np.ndarray) -> list[Formation]:
        return [
            f for f in self.pool if not same_places(np.asarray(f.positions, dtype=float), here, self.same_m)
        ] or self.pool

    def travel(
        self,
        d: SectionDesign,
        tr: Transition,
        t_free: int,
        arrive: int,
        shape_why: str,
        rng: np.random.Generator,
    ) -> None:
        """Commit the change to ``tr.formation``: the travel's counts and move, the decisions."""
        b, label, n = d.start_count, d.texture.label, self.n
        longest = float(tr.longest_distance_m)
        t, counts_why = music_counts(
            d.texture.energy,
            self.energy_median,
            self.energy_high,
            travel_counts(longest, self.rules),
            t_free,
            self.rules,
        )
        tr, design, staged_t, self.design_turn = design_timing(
            tr, t, self.stage, self.rules, self.design_turn, label, t_free
        )
        if staged_t != t:
            counts_why += f", {staged_t} to stage it"
            t = staged_t
        tempo = local_tempo_bpm(self.music.counts_s, b, self.music.tempo_bpm)
        m_per_count = longest / t
        # No jumps into a calm part, nor landing in a quiet section (an early arrival lands before it).
        calm = d.texture.calm or calm_between(self.intensity, self.music.sections, arrive, arrive)
        kinds = rank_travel_kinds(tempo, d.texture.energy, m_per_count, self.rules, calm=calm)
        move, kind = choose_travel_move(self.moves, kinds, d.texture.energy, rng)
        why_travel = (
            f"{kind} travel ({tempo:.0f} BPM, energy {d.texture.energy:.2f}, longest path "
            f"{longest:.1f} m in {t} counts = {m_per_count:.2f} m/count)"
        )
        staged = "" if design == "together" else f"; staged: {tr.note}"
        self.transitions.append(TransitionSpan(arrive - t, arrive, move, tr, why_travel + staged, kind))
        self.spans.append((arrive, tr.formation.with_positions(tr.end), f"{label}: {shape_why}"))
        self.decisions.append(
            Decision(
                b,
                b,
                "formation",
                f"{label} at count {b}: {shape_why}; total travel "
                f"{float(tr.total_distance_m):.1f} m, {int(tr.crossings)} crossings, "
                f"clearance {float(tr.min_clearance_m):.2f} m, fix {tr.fix}",
            )
        )
        when = (
            f"on count 1 of {label}"
            if arrive == b
            else f"{b - arrive} counts before {label}, so the strong accent there is danced in place"
        )
        self.decisions.append(
            Decision(
                arrive - t,
                arrive,
                "travel",
                f"{move}: {why_travel}; {counts_why}; "
                + (
                    f"everybody travels the same counts, arriving {when} (METHOD §3.4)"
                    if design == "together"
                    else f"staged as a {tr.note} (the last arriving {when})"
                ),
                tuple(range(n)),
            )
        )
        if label in self.repeat_labels and label not in self.hook_formation:
            self.hook_formation[label] = tr.formation
        self.current = self.spans[-1][1]
        self.held_since = arrive

    def result(self) -> FormationPlan:
        out_spans = []
        for i, (start, form, why) in enumerate(self.spans):
            end = self.transitions[i].start_count if i < len(self.transitions) else self.music.n_counts
            out_spans.append(FormationSpan(start, end, form, why, self.featured_at.get(start, ())))
        return FormationPlan(out_spans, self.transitions, self.decisions)
