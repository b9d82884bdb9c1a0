"""The five steps of METHOD §3.1, modelled on how people choreograph a group.

1. the number of dancers (1–64);
2. key motions from the music features: accents, repetitions (canon, drum-linked moves), the ending
   (:mod:`~gunbu.choreo.sections`);
3. formation candidates from the key motions (METHOD §3.3, :mod:`~gunbu.choreo.sections`) and the
   moves put on the formation places (:mod:`~gunbu.choreo.placement`);
4. the formation chosen among the candidates by eq. (1) from the dancers' current places, and the
   travel (same move, same counts for everybody, arriving on count 1 of the new section, §3.4;
   :mod:`~gunbu.choreo.formations`);
5. every count still empty filled through the move network (Dijkstra, exact counts, §3.6;
   :mod:`~gunbu.choreo.fill`), and the returning hook danced as its first time
   (:mod:`~gunbu.choreo.hooks`).

Every placement carries its reason, and the plan keeps a list of :class:`Decision` for ``--explain``.
"""

from __future__ import annotations

import numpy as np

from gunbu.choreo.context import PlanContext
from gunbu.choreo.devices import mirrored_halves
from gunbu.choreo.fill import fill_timeline
from gunbu.choreo.formations import choose_formations
from gunbu.choreo.hooks import hook_decisions, hook_sources, repeat_hooks
from gunbu.choreo.keymotions import move_table
from gunbu.choreo.levels import level_slots, stage_levels
from gunbu.choreo.model import Decision, Plan
from gunbu.choreo.pins import check_names, corrected_music, place_pins
from gunbu.choreo.placement import place_key_motions
from gunbu.choreo.rules import Rules, default_rules
from gunbu.choreo.sections import design_sections
from gunbu.choreo.stamina import keep_stamina
from gunbu.choreo.style import choose_style, style_vocabulary
from gunbu.choreo.texture import read_textures
from gunbu.choreo.timeline import Timeline
from gunbu.edits import Edits
from gunbu.errors import InputError
from gunbu.motion import Library
from gunbu.music.model import MusicAnalysis
from gunbu.stage import Stage

MAX_DANCERS = 64


def plan(
    music: MusicAnalysis,
    n_dancers: int,
    library: Library,
    stage: Stage,
    seed: int = 0,
    rules: Rules | None = None,
    style: str | tuple[str, ...] | None = "auto",
    edits: Edits | None = None,
) -> Plan:
    """The whole choreography of ``music`` for ``n_dancers`` (METHOD §3.1's five steps), around the
    user's pins when ``edits`` are given (:mod:`gunbu.choreo.pins`).

    ``style``: the genres of a captured library to dance (``"pop,lock"``), or ``"auto"`` (from the
    song's tempo and intensity, :mod:`~gunbu.choreo.style`); a library without genres ignores it.
    """
    n = check_dancers(n_dancers)  # step 1
    check_names(edits, n)
    music, section_pins = corrected_music(music, edits)  # the user's sections, before anything reads them
    check_music(music)
    rules = rules or default_rules()
    genres, style_decision = choose_style(music, style, library, rules)
    library = style_vocabulary(library, genres, rules)
    ctx = PlanContext(music, n, stage, move_table(library), rules, seed, edits)
    designs = design_sections(read_textures(music, rules), ctx)  # steps 2 and 3(a)
    fp = choose_formations(designs, ctx)  # steps 3(b) and 4
    tl = Timeline(n, music.n_counts)
    graph = library.move_graph()
    decisions = list(fp.decisions) + ([style_decision] if style_decision else [])
    pinned, move_pins = place_pins(tl, designs, fp.transitions, graph, ctx)  # no-op without edits
    decisions += pinned + [
        Decision(p.start_count, p.end_count, "pin", f"{p.ref}: {p.what}") for p in section_pins
    ]
    decisions += place_key_motions(tl, designs, fp.spans, fp.transitions, ctx)
    returns = hook_sources(designs, rules)
    fill_timeline(tl, designs, graph, ctx, skip=set(returns))  # step 5
    transitions = list(fp.transitions)
    # Gunbu: jump budget and breaths (issue 18 item 4), first before the hooks copy their first time,
    # then for what the returns filled, leaving each hook's first time as its returns repeat it.
    decisions += keep_stamina(tl, graph, ctx, transitions)
    hooks = repeat_hooks(tl, designs, returns, graph, ctx)
    decisions += keep_stamina(tl, graph, ctx, transitions, hooks)
    decisions += mirrored_halves(tl, fp.spans, ctx)  # Gunbu's group devices
    decisions += stage_levels(tl, designs, fp.spans, ctx)
    decisions += hook_decisions(tl, hooks)  # stated on the finished timeline
    decisions.sort(key=lambda x: (x.start_count, x.end_count, x.rule))
    return Plan(
        n_dancers=n,
        music=music,
        stage=stage,
        seed=int(seed),
        slots=sorted(level_slots(tl.slots, ctx), key=lambda s: (s.dancer, s.start_count)),
        formations=fp.spans,
        transitions=transitions,
        decisions=decisions,
        style=genres,
        pins=[*section_pins, *fp.pins, *move_pins],
        names=dict(edits.names) if edits is not None else {},
    )


def check_dancers(n_dancers: object) -> int:
    if isinstance(n_dancers, bool) or not isinstance(n_dancers, int | np.integer):
        raise InputError(
            f"number of dancers must be a whole number from 1 to {MAX_DANCERS}, got {n_dancers!r}"
        )
    n = int(n_dancers)
    if not 1 <= n <= MAX_DANCERS:
        raise InputError(
            f"number of dancers must be from 1 to {MAX_DANCERS}, got {n}; choose --dancers 1..{MAX_DANCERS}"
        )
    return n


def check_music(music: MusicAnalysis) -> None:
    if music.n_counts < 1 or not music.sections:
        raise InputError(
            "the song has no counts to dance to (no beat grid or sections); give a song with a beat"
        )
    if music.sections[0].start_count != 0 or music.sections[-1].end_count != music.n_counts:
        raise InputError("the music analysis' sections must cover counts 0..n_counts; re-run the analysis")
    for a, b in zip(music.sections[:-1], music.sections[1:], strict=True):
        if a.end_count != b.start_count or a.end_count <= a.start_count:
            raise InputError(
                f"the music analysis' sections are not contiguous at count {a.end_count}; re-run the analysis"
            )
