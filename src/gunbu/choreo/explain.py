"""The ``gunbu generate --explain`` timeline: eight by eight, who dances what and why."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the plan's own explain() calls this module
    from gunbu.choreo.model import Plan


def eight_blocks(plan: Plan) -> list[tuple[int, int]]:
    """[start, end) of every eight (and of the pickup before the first one), covering the song."""
    n = plan.n_counts
    starts = sorted({e.start_count for e in plan.music.eights if 0 <= e.start_count < n})
    if not starts or starts[0] != 0:
        starts = [0, *starts]
    bounds = [*starts, n]
    return [(a, b) for a, b in zip(bounds[:-1], bounds[1:], strict=True) if b > a]


def _dancer_ranges(dancers: list[int]) -> str:
    """1-based dancer numbers, runs joined: [0, 1, 2, 4] -> '1-3,5'."""
    out = []
    run: list[int] = []
    for k in sorted(dancers):
        if run and k == run[-1] + 1:
            run.append(k)
            continue
        if run:
            out.append(f"{run[0] + 1}" if len(run) == 1 else f"{run[0] + 1}-{run[-1] + 1}")
        run = [k]
    if run:
        out.append(f"{run[0] + 1}" if len(run) == 1 else f"{run[0] + 1}-{run[-1] + 1}")
    return ",".join(out)


def explain_plan(plan: Plan) -> str:
    m = plan.music
    lines = [
        f"Gunbu plan: {m.title or 'song'} — {m.tempo_bpm:.1f} BPM, {plan.n_counts} counts, "
        f"{plan.n_dancers} dancers, seed {plan.seed}",
        "counts are 0-based song counts; dancers are numbered 1..N from the audience's left in the first formation",
        "",
        "Formations and travels:",
    ]
    events = [
        (
            f.start_count,
            0,
            f"  {f.start_count:>4}–{f.end_count - 1:<4} formation "
            f"{f.formation.name} [{f.formation.shape}]: {f.reason}",
        )
        for f in plan.formations
    ]
    events += [
        (
            t.start_count,
            1,
            f"  {t.start_count:>4}–{t.end_count - 1:<4} travel {t.travel_move}: {t.reason}; "
            f"crossings {t.transition.crossings}, clearance {float(t.transition.min_clearance_m):.2f} m",
        )
        for t in plan.transitions
    ]
    lines += [e for _, _, e in sorted(events)]
    lines += ["", "Timeline (move[role] start–end per group of dancers doing the same):"]
    section = None
    for a, b in eight_blocks(plan):
        sec = m.section_at(a)
        if sec is not section:
            section = sec
            lines.append(f"[{sec.label}] counts {sec.start_count}–{sec.end_count - 1}")
        form = plan.formation_at(a)
        where = form.formation.name if form else "travelling"
        first_eight = min((e.start_count for e in m.eights), default=0)
        what = "pickup" if a < first_eight else "eight "
        lines.append(f"  {what} {a:>4}–{b - 1:<4} ({where})")
        rows: dict[tuple, list[int]] = {}
        for k in range(plan.n_dancers):
            seq = tuple(
                (s.move, s.role, s.start_count, s.end_count)
                for s in plan.slots_for(k)
                if s.start_count < b and s.end_count > a
            )
            rows.setdefault(seq, []).append(k)
        for seq, dancers in sorted(rows.items(), key=lambda kv: kv[1][0]):
            moves = "  ".join(f"{mv}[{role}] {s}–{e - 1}" for mv, role, s, e in seq)
            lines.append(f"    dancers {_dancer_ranges(dancers):<10} {moves}")
        said: set[str] = set()
        for dec in plan.decisions:
            if a <= dec.start_count < b and dec.rule not in ("formation",):
                named = "dancer" in dec.reason  # the reason already says who
                who = (
                    f" (dancers {_dancer_ranges(list(dec.dancers))})"
                    if dec.dancers and not named and len(dec.dancers) < plan.n_dancers
                    else ""
                )
                line = f"      why {dec.rule}: {dec.reason}{who}"
                if line not in said:  # the waves of one canon say the same thing once
                    said.add(line)
                    lines.append(line)
    return "\n".join(lines + _move_legend(plan)) + "\n"


def _move_legend(plan: Plan) -> list[str]:
    """Each move of the plan once, its id (what --edits pins) beside its name on the sheets."""
    from gunbu.move_labels import move_label

    used = sorted({s.move for k in range(plan.n_dancers) for s in plan.slots_for(k)})
    used += sorted({t.travel_move for t in plan.transitions} - set(used))
    named = [(m, move_label(m)) for m in used]
    if all(label == m.replace("_", " ") for m, label in named):  # authored moves read as their ids
        return []
    width = max(len(m) for m, _ in named)
    return ["", "Moves (id as --edits pins it, name as the sheets print it):"] + [
        f"  {m:<{width}}  {label}" for m, label in named
    ]
