"""Baseline shows for the same song, built from the same parts and measured the same way.

- ``unison`` — what the paper criticises (METHOD §1): one dance copied onto every dancer, at fixed
  positions for the whole song. The dance is a chain through the move network (the same
  :class:`gunbu.motion.MoveGraph` fill Gunbu uses between key motions), one chain per section, at the
  section's energy, identical for all dancers; no key motions, no formation changes.
- ``random`` — random moves and random formations: every dancer tiles the song with moves drawn at
  random, a random formation of the pattern library at every section change, and the dancers
  assigned to its places by a random permutation (no eq. (1), so paths may cross and bodies meet).

Both are :class:`gunbu.choreo.Plan` objects, baked with :func:`gunbu.show.bake` and measured with
the same :func:`gunbu.metrics.evaluate.measure` as a Gunbu show (in memory; a folder for
``gunbu evaluate`` is :func:`gunbu.export.write_show_folder`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from gunbu.choreo.model import FormationSpan, MoveSlot, Plan, TransitionSpan
from gunbu.errors import InputError
from gunbu.metrics.evaluate import measure, read_beats_file, show_from_baked
from gunbu.metrics.group import path_crossings
from gunbu.motion import Library, MoveGraph
from gunbu.music.model import MusicAnalysis
from gunbu.progress import Progress
from gunbu.show import BakedShow, bake, build_document, read_show_json
from gunbu.stage import Formation, Stage, Transition, generate, min_clearance, patterns

BASELINES = ("unison", "random")
UNISON_SHAPES = ("staggered", "spread", "line")  # a plain "window" block, the stock group-dance look
TRAVEL_COUNTS = 4  # the random baseline travels for half an eight before each new section
MIN_SECTION_COUNTS = 8


def _rng(seed: int, *parts: object) -> np.random.Generator:
    tag = sum((i + 1) * ord(c) for i, c in enumerate("/".join(str(p) for p in parts)))
    return np.random.default_rng([int(seed) & 0xFFFFFFFF, tag])


def _section_energy(music: MusicAnalysis, start: int, end: int) -> float:
    vals = list(music.intensity[start:end])
    return float(np.clip(np.mean(vals), 0.0, 1.0)) if vals else 0.5


def _fixed_formation(n: int, stage: Stage) -> Formation:
    for shape in UNISON_SHAPES:
        try:
            return generate(n, shape, stage)
        except InputError:
            continue
    raise InputError(f"no formation of the stage library fits {n} dancers on this stage")


def _fill_chain(
    graph: MoveGraph,
    library: Library,
    n_counts: int,
    before: str | None,
    energy: float,
    rng: np.random.Generator,
) -> list[str]:
    seq = list(graph.fill(n_counts, before, None, energy, rng))
    if sum(library.get(m).counts for m in seq) != n_counts:
        raise InputError(f"the move network found no chain of exactly {n_counts} counts for the baseline")
    return seq


def _plan(
    music: MusicAnalysis,
    n_dancers: int,
    stage: Stage,
    seed: int,
    slots: list[MoveSlot],
    formations: list[FormationSpan],
    transitions: list[TransitionSpan],
) -> Plan:
    """A baseline's plan: its slots in dancer order, then time."""
    return Plan(
        n_dancers=n_dancers,
        music=music,
        stage=stage,
        seed=int(seed),
        slots=sorted(slots, key=lambda x: (x.dancer, x.start_count)),
        formations=formations,
        transitions=transitions,
    )


def unison_plan(music: MusicAnalysis, n_dancers: int, library: Library, stage: Stage, seed: int = 0) -> Plan:
    """Everyone the same moves at fixed positions (see the module docstring)."""
    graph = library.move_graph()
    formation = _fixed_formation(n_dancers, stage)
    slots: list[MoveSlot] = []
    before = None
    for s in music.sections:
        rng = _rng(seed, "unison", s.start_count)
        chain = _fill_chain(
            graph,
            library,
            s.end_count - s.start_count,
            before,
            _section_energy(music, s.start_count, s.end_count),
            rng,
        )
        c = s.start_count
        for name in chain:
            length = library.get(name).counts
            for k in range(n_dancers):
                slots.append(
                    MoveSlot(k, name, c, c + length, "fill", "unison baseline: one dance for everyone")
                )
            c += length
            before = name
    span = FormationSpan(0, music.n_counts, formation, "unison baseline: fixed positions")
    return _plan(music, n_dancers, stage, seed, slots, [span], [])


def _random_tiling(
    library: Library, names: list[str], start: int, end: int, rng: np.random.Generator
) -> list[tuple[str, int, int]]:
    counts = {n: library.get(n).counts for n in names}
    out = []
    c = start
    while c < end:
        fit = [n for n in names if counts[n] <= end - c]
        if not fit:
            raise InputError("the move library has no 1-count move to fill the random baseline")
        name = fit[int(rng.integers(len(fit)))]
        out.append((name, c, c + counts[name]))
        c += counts[name]
    return out


def _straight_transition(
    start: np.ndarray, end: np.ndarray, formation: Formation, assignment: np.ndarray
) -> Transition:
    n = len(start)
    lengths = np.linalg.norm(end - start, axis=1)
    return Transition(
        start=start.copy(),
        end=end.copy(),
        formation=formation,
        assignment=assignment.copy(),
        crossings=path_crossings([np.vstack([a, b]) for a, b in zip(start, end, strict=True)]),
        total_distance_m=float(lengths.sum()),
        longest_distance_m=float(lengths.max()) if n else 0.0,
        min_clearance_m=float(min_clearance(start, end)) if n > 1 else math.inf,
        fix="none",
        window=np.tile([0.0, 1.0], (n, 1)),
        detour_m=np.zeros((n, 2)),  # straight paths
    )


def random_plan(music: MusicAnalysis, n_dancers: int, library: Library, stage: Stage, seed: int = 0) -> Plan:
    """Random moves, random formations, random assignment (see the module docstring)."""
    rng = _rng(seed, "random")
    pool = patterns(n_dancers, stage)
    if not pool:
        raise InputError(f"no formation patterns for {n_dancers} dancers on this stage")
    moves = [m for m in library.names() if not library.get(m).tags.travels]
    travels = [m for m in library.names() if library.get(m).tags.travels]
    first = pool[int(rng.integers(len(pool)))]
    current = np.asarray(first.positions, dtype=float)[rng.permutation(n_dancers)]
    spans: list[tuple[int, Formation]] = [(0, first.with_positions(current))]
    transitions: list[TransitionSpan] = []
    last_change = 0
    for s in music.sections[1:]:
        b = s.start_count
        if (
            b - last_change < MIN_SECTION_COUNTS + TRAVEL_COUNTS
            or music.n_counts - b < TRAVEL_COUNTS
            or not travels
        ):
            continue
        others = [f for f in pool if f.name != spans[-1][1].name] or pool  # a change, when there is a choice
        f = others[int(rng.integers(len(others)))]
        perm = rng.permutation(n_dancers)  # no eq. (1): whoever goes wherever
        end = np.asarray(f.positions, dtype=float)[perm]
        tr = _straight_transition(current, end, f, perm)
        move = travels[int(rng.integers(len(travels)))]
        transitions.append(TransitionSpan(b - TRAVEL_COUNTS, b, move, tr, "random baseline: random travel"))
        spans.append((b, f.with_positions(end)))
        current = end
        last_change = b
    formations = []
    for i, (start, form) in enumerate(spans):
        stop = transitions[i].start_count if i < len(transitions) else music.n_counts
        formations.append(FormationSpan(start, stop, form, "random baseline: random formation"))
    slots: list[MoveSlot] = []
    for k in range(n_dancers):
        krng = _rng(seed, "random-moves", k)
        cuts = [0]
        for t in transitions:
            cuts += [t.start_count, t.end_count]
        cuts.append(music.n_counts)
        for i in range(0, len(cuts), 2):
            a, b = cuts[i], cuts[i + 1]
            for name, c0, c1 in _random_tiling(library, moves, a, b, krng):
                slots.append(MoveSlot(k, name, c0, c1, "fill", "random baseline: random move"))
        for t in transitions:
            slots.append(MoveSlot(k, t.travel_move, t.start_count, t.end_count, "travel", t.reason))
    return _plan(music, n_dancers, stage, seed, slots, formations, transitions)


def baseline_plan(
    kind: str, music: MusicAnalysis, n_dancers: int, library: Library, stage: Stage, seed: int = 0
) -> Plan:
    if kind == "unison":
        return unison_plan(music, n_dancers, library, stage, seed)
    if kind == "random":
        return random_plan(music, n_dancers, library, stage, seed)
    raise InputError(f"unknown baseline {kind!r}; choose one of {', '.join(BASELINES)}")


def bake_show(plan: Plan, library: Library, fps: int = 30) -> tuple[dict[str, Any], BakedShow]:
    """Bake ``plan``; return its gunbu.show/1 document (no lights, audio or GLB) and the baked show."""
    baked = bake(plan, library, fps=fps)
    return build_document(plan, baked, [], {"dancers": "dancers/"}), baked


def plan_like(outdir: str | Path, kind: str) -> tuple[Plan, Library, int]:
    """The baseline plan for the song, dancers, stage and seed of the show in ``outdir``; (plan, library, fps)."""
    show_json = Path(outdir) / "show.json"
    if not show_json.is_file():
        raise InputError(
            f"{outdir}: no show.json, so not a Gunbu show; give a folder written by 'gunbu generate'"
        )
    doc = read_show_json(show_json)
    music = MusicAnalysis.from_dict(doc["music"])
    st = doc["stage"]
    stage = Stage(
        width_m=st["width_m"],
        depth_m=st["depth_m"],
        min_spacing_m=st["min_spacing_m"],
        body_radius_m=st["body_radius_m"],
    )
    library = Library.load_builtin()
    plan = baseline_plan(kind, music, len(doc["dancers"]), library, stage, int(doc.get("seed", 0)))
    return plan, library, int(doc["fps"])


def evaluate_baseline(
    outdir: str | Path,
    kind: str,
    beats_file: str | Path | None = None,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Generate the ``kind`` baseline of the show in ``outdir`` and measure it like the show.

    The baseline is measured in memory, on its baked animation (the show itself is read from its
    files): the numbers agree with a written folder's to the precision of the BVH text.
    """
    if kind not in BASELINES:
        raise InputError(f"unknown baseline {kind!r}; choose one of {', '.join(BASELINES)}")
    beats = read_beats_file(beats_file) if beats_file is not None else None
    plan, library, fps = plan_like(outdir, kind)
    if progress is not None:
        progress.info(f"baseline {kind}: baking {plan.n_dancers} dancers")
    doc, baked = bake_show(plan, library, fps)
    result = measure(show_from_baked(doc, baked, f"{kind} baseline of {outdir}"), beats)
    result["meta"]["baseline"] = kind
    return result
