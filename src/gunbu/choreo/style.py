"""Which genres of the captured library a show dances (issue 19: ``--style``), Gunbu's addition to
METHOD §3.1 step 2: the key motions and the fill (§3.6) draw from the chosen genres' moves only.

``--style auto`` reads the song: its tempo (folded into the AIST++ music's 60–140 BPM) and its drive
(:mod:`gunbu.music.drive`, the share of counts a drum kit plays) against each genre's ranges in
``rules.toml`` ``[style]``; the best-fitting genres are
danced and ``--explain`` says why. Floor work (moves of level ``floor``) only where a floor genre
(break) is asked for by name: a group on a stage does not go to the floor unasked.
"""

from __future__ import annotations

from gunbu.choreo.model import Decision
from gunbu.choreo.rules import Rules
from gunbu.errors import InputError
from gunbu.genres import parse_style
from gunbu.motion import Library
from gunbu.music.model import MusicAnalysis


def fold_tempo(bpm: float) -> float:
    """The tempo a dancer counts in 60–140 BPM (a 150 BPM song is danced in half time, 75)."""
    t = float(bpm)
    while t > 140.0:
        t /= 2.0
    while 0 < t < 60.0:
        t *= 2.0
    return t


def _miss(value: float, lo_hi: tuple[float, float]) -> float:
    lo, hi = float(lo_hi[0]), float(lo_hi[1])
    if lo <= value <= hi:
        return 0.0
    return (lo - value if value < lo else value - hi) / max(hi - lo, 1e-6)


def rank_genres(tempo_bpm: float, drive: float | None, rules: Rules) -> list[tuple[str, int, float]]:
    """The auto pool's genres best first: (genre, ranges that fit, how far the others miss); a drive
    of None (not known) ranks by the tempo alone."""
    out = []
    for g in rules.style.auto_pool:
        fit = rules.style.genres[g]
        misses = (_miss(tempo_bpm, fit.tempo_bpm), 0.0 if drive is None else _miss(drive, fit.drive))
        out.append((g, sum(m == 0.0 for m in misses), float(sum(misses))))
    out.sort(key=lambda x: (-x[1], x[2], x[0]))
    return out


def choose_style(
    music: MusicAnalysis, style: str | tuple[str, ...] | None, library: Library, rules: Rules
) -> tuple[tuple[str, ...], Decision | None]:
    """The genres to dance and the decision that says why (None for a library without genres)."""
    have = set(library.genres())
    asked = parse_style(style)
    if not have:
        return (), None
    end = int(music.n_counts)
    if asked:
        missing = [g for g in asked if g not in have]
        if missing:
            raise InputError(f"--style {missing[0]}: the move library has no {missing[0]} moves")
        return asked, Decision(0, end, "style", f"style {', '.join(asked)}: asked for with --style")
    tempo = fold_tempo(music.tempo_bpm)
    ranked = [r for r in rank_genres(tempo, music.drive, rules) if r[0] in have]
    chosen = tuple(sorted(g for g, _, _ in ranked[: max(1, rules.style.auto_genres)]))
    drive = (
        "drive not known, tempo alone"
        if music.drive is None
        else f"drums on {music.drive:.0%} of the counts (drive {music.drive:.2f})"
    )
    why = (
        f"style auto: {', '.join(chosen)} (tempo {music.tempo_bpm:.0f} BPM, counted as {tempo:.0f}; "
        f"{drive}; the genres whose tempo and drive ranges fit best, rules.toml [style])"
    )
    return chosen, Decision(0, end, "style", why)


def style_vocabulary(library: Library, genres: tuple[str, ...], rules: Rules) -> Library:
    """The part of ``library`` a show of ``genres`` dances: those genres' moves (floor work only for a
    floor genre) and every move without a genre (finishing poses, a user's own moves)."""
    if not genres:
        return library
    wanted = set(genres)
    floor = bool(wanted & set(rules.style.floor_genres))
    names = []
    for n in library.names():
        t = library.tags_of(n)
        if t.genre is None or (t.genre in wanted and (floor or t.level != "floor")):
            names.append(n)
    return library.subset(names)
