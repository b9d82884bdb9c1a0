// Rehearsal logic, free of the page: the speeds, a loop over a section or an A–B range of eights,
// stepping one count, each dancer's move at a count and the names dancers are called by.
import type { Move, Music, Show } from './show';
import { lastAtOrBefore, sectionAt } from './music';

/** The rehearsal speeds, slowest first (the audio element's playbackRate, pitch preserved). */
export const SPEEDS = [0.25, 0.5, 0.75, 1] as const;

/** The next speed down, from the slowest back to full speed (the `s` key). */
export function slowerSpeed(rate: number): number {
  const i = SPEEDS.findIndex((s) => Math.abs(s - rate) < 1e-6);
  if (i <= 0) return SPEEDS[SPEEDS.length - 1];
  return SPEEDS[i - 1];
}

/** A span of show time played over and over; the end is exclusive. */
export interface LoopRange {
  startS: number;
  endS: number;
  /** 0-based eights of the range, first and last (inclusive). */
  firstEight: number;
  lastEight: number;
}

/** 0-based index of the eight sounding at a time (0 before the first eight). */
export function eightIndexAt(music: Music, tS: number): number {
  return Math.max(lastAtOrBefore(music.eights.map((e) => e.start_s), tS + 1e-6), 0);
}

/** Where an eight ends: the next eight's start, else the song's end. */
function eightEndS(music: Music, index: number): number {
  return music.eights[index + 1]?.start_s ?? music.duration_s;
}

/** The loop over eights a..b (0-based, either order, clamped to the song); null when there are none. */
export function eightsLoop(music: Music, a: number, b: number): LoopRange | null {
  const n = music.eights.length;
  if (n === 0) return null;
  const first = Math.min(Math.max(Math.min(a, b), 0), n - 1);
  const last = Math.min(Math.max(Math.max(a, b), 0), n - 1);
  return { startS: music.eights[first].start_s, endS: eightEndS(music, last), firstEight: first, lastEight: last };
}

/** The loop over the section sounding at a time, on whole eights (null without sections or eights). */
export function sectionLoop(music: Music, tS: number): LoopRange | null {
  const section = sectionAt(music.sections, tS);
  if (!section || music.eights.length === 0) return null;
  const first = eightIndexAt(music, section.start_s);
  const last = eightIndexAt(music, Math.max(section.end_s - 1e-3, section.start_s));
  return eightsLoop(music, first, last);
}

/**
 * Where the clock must jump to keep a loop, or null to let it run: back to the start once it
 * reaches the end, and into the range when it is played from before or after it.
 */
export function loopJump(loop: LoopRange | null, tS: number): number | null {
  if (!loop) return null;
  if (tS >= loop.endS - 1e-3 || tS < loop.startS - 0.25) return loop.startS;
  return null;
}

/**
 * The time of the count one step from t: the next count after it, or the count before the one
 * sounding (from just after a count goes to that count itself, as a step back from a beat should).
 */
export function stepCount(countsS: readonly number[], tS: number, direction: 1 | -1): number {
  const n = countsS.length;
  if (n === 0) return tS;
  const i = lastAtOrBefore(countsS, tS + 1e-3);
  if (direction > 0) return countsS[Math.min(i + 1, n - 1)];
  if (i < 0) return countsS[0];
  const onBeat = tS - countsS[i] < 0.05;
  return countsS[Math.max(onBeat ? i - 1 : i, 0)];
}

/** Each dancer's moves in order, by dancer id, for moveAt. */
export function movesByDancer(show: Show): Map<number, Move[]> {
  const by = new Map<number, Move[]>();
  for (const m of show.moves ?? []) {
    const list = by.get(m.dancer) ?? [];
    list.push(m);
    by.set(m.dancer, list);
  }
  for (const list of by.values()) list.sort((a, b) => a.start_count - b.start_count);
  return by;
}

/** The move a dancer is dancing at a (fractional) count, or null between moves. */
export function moveAt(moves: readonly Move[] | undefined, count: number): Move | null {
  if (!moves || moves.length === 0) return null;
  const i = lastAtOrBefore(
    moves.map((m) => m.start_count),
    count + 1e-6,
  );
  const m = i >= 0 ? moves[i] : null;
  return m && count < m.end_count ? m : null;
}

/** A move's name as people say it: words, not the library's snake_case. */
export function plainMove(name: string): string {
  return name.replace(/_/g, ' ');
}

/** What a dancer is called: "1 Aki" with a name, else the number. */
export function dancerCall(d: { label: string; name?: string }): string {
  const n = String(Number(d.label) || d.label);
  return d.name ? `${n} ${d.name}` : n;
}

/** The next state of a dancer's focus: none → highlight (others dimmed) → isolate (others hidden) → none. */
export type Focus = { dancer: number; mode: 'highlight' | 'isolate' } | null;
export function nextFocus(focus: Focus, dancer: number): Focus {
  if (!focus || focus.dancer !== dancer) return { dancer, mode: 'highlight' };
  if (focus.mode === 'highlight') return { dancer, mode: 'isolate' };
  return null;
}
