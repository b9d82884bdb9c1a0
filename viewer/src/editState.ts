// The studio's edits: the gunbu.edits/1 document (docs/EDITS_FORMAT.md) the page builds, its undo
// history, and the small geometry of dragging a dancer (snap, clearance). Pure functions on plain
// data: the panel (editMode.ts) calls them, the unit tests check them.
import type { Show, XZ } from './show';

export interface PlacePin { dancer: number; x: number; z: number }
export interface FormationPin { start_count: number; shape?: string; positions?: PlacePin[] }
export interface MovePin { dancer: number; start_count: number; move: string }
export interface FeaturedPin { start_count: number; end_count: number; dancers: number[] }
export interface UnisonPin { start_count: number; end_count: number }
export interface SectionPin { start_count: number; label?: string; boundary?: boolean }
export interface EditsDoc {
  format: 'gunbu.edits/1';
  song?: string;
  dancers?: { dancer: number; name?: string }[];
  formations?: FormationPin[];
  moves?: MovePin[];
  featured?: FeaturedPin[];
  unison?: UnisonPin[];
  sections?: SectionPin[];
}
export type PinList = 'formations' | 'moves' | 'featured' | 'unison' | 'sections' | 'dancers';

export const SNAP_M = 0.25;
export const SECTION_LABELS = ['intro', 'A', 'B', 'C', 'chorus', 'bridge', 'interlude', 'outro'];

export function emptyEdits(): EditsDoc {
  return { format: 'gunbu.edits/1' };
}

const copy = (d: EditsDoc): EditsDoc => JSON.parse(JSON.stringify(d)) as EditsDoc;

/** The document without empty lists, the way the server writes it back. */
export function tidy(d: EditsDoc): EditsDoc {
  const out = copy(d);
  for (const key of ['dancers', 'formations', 'moves', 'featured', 'unison', 'sections'] as const) {
    if (Array.isArray(out[key]) && out[key]!.length === 0) delete out[key];
  }
  return out;
}

/** Undo and redo over whole documents (an edit is small; a song has a few hundred at most). */
export class EditHistory {
  private past: EditsDoc[] = [];
  private future: EditsDoc[] = [];
  constructor(private doc: EditsDoc) {}
  get current(): EditsDoc {
    return copy(this.doc);
  }
  get canUndo(): boolean {
    return this.past.length > 0;
  }
  get canRedo(): boolean {
    return this.future.length > 0;
  }
  apply(change: (d: EditsDoc) => EditsDoc): EditsDoc {
    this.past.push(this.doc);
    this.future = [];
    this.doc = tidy(change(copy(this.doc)));
    return this.current;
  }
  undo(): EditsDoc {
    const prev = this.past.pop();
    if (prev) {
      this.future.push(this.doc);
      this.doc = prev;
    }
    return this.current;
  }
  redo(): EditsDoc {
    const next = this.future.pop();
    if (next) {
      this.past.push(this.doc);
      this.doc = next;
    }
    return this.current;
  }
}

export function snap(v: number, step = SNAP_M): number {
  return Math.round(v / step) * step;
}

/** The distance from `p` to the nearest other dancer of `positions` (dancer k is the one moved). */
export function clearance(positions: readonly XZ[], k: number, p: XZ): { distance: number; other: number } {
  let best = { distance: Infinity, other: -1 };
  positions.forEach((q, i) => {
    if (i === k) return;
    const d = Math.hypot(q[0] - p[0], q[1] - p[1]);
    if (d < best.distance) best = { distance: d, other: i };
  });
  return best;
}

function formationPin(d: EditsDoc, start: number): FormationPin {
  d.formations ??= [];
  let pin = d.formations.find((f) => f.start_count === start);
  if (!pin) {
    pin = { start_count: start };
    d.formations.push(pin);
    d.formations.sort((a, b) => a.start_count - b.start_count);
  }
  return pin;
}

/** Dancer `dancer` (1-based) stands at (x, z) in the formation that starts at `start`. */
export function pinPosition(d: EditsDoc, start: number, shape: string | undefined, dancer: number, x: number, z: number): EditsDoc {
  const pin = formationPin(d, start);
  if (shape && !pin.shape) pin.shape = shape;
  pin.positions = [...(pin.positions ?? []).filter((p) => p.dancer !== dancer), { dancer, x, z }];
  pin.positions.sort((a, b) => a.dancer - b.dancer);
  return d;
}

/** The formation starting at `start` takes `shape` (its dragged places go: they were for another shape). */
export function pinShape(d: EditsDoc, start: number, shape: string): EditsDoc {
  const pin = formationPin(d, start);
  pin.shape = shape;
  delete pin.positions;
  return d;
}

/** The formation change at `start` comes `delta` counts earlier (< 0) or later, with its shape and places. */
export function moveChange(d: EditsDoc, start: number, shape: string | undefined, delta: number): EditsDoc {
  const old = (d.formations ?? []).find((f) => f.start_count === start);
  d.formations = (d.formations ?? []).filter((f) => f.start_count !== start);
  const pin = formationPin(d, Math.max(1, start + delta));
  pin.shape = old?.shape ?? shape;
  if (old?.positions) pin.positions = old.positions;
  return d;
}

export function pinMove(d: EditsDoc, dancer: number, start: number, move: string): EditsDoc {
  d.moves = [...(d.moves ?? []).filter((m) => !(m.dancer === dancer && m.start_count === start)), { dancer, start_count: start, move }];
  d.moves.sort((a, b) => a.start_count - b.start_count || a.dancer - b.dancer);
  return d;
}

export function addFeatured(d: EditsDoc, start: number, end: number, dancers: number[]): EditsDoc {
  d.featured = [...(d.featured ?? []), { start_count: start, end_count: end, dancers: [...dancers].sort((a, b) => a - b) }];
  return d;
}

export function addUnison(d: EditsDoc, start: number, end: number): EditsDoc {
  d.unison = [...(d.unison ?? []), { start_count: start, end_count: end }];
  return d;
}

/** A section pin at `start`: a label, a new boundary (true) or no boundary (false). */
export function pinSection(d: EditsDoc, start: number, change: { label?: string; boundary?: boolean }): EditsDoc {
  const rest = (d.sections ?? []).filter((s) => s.start_count !== start);
  d.sections = [...rest, { start_count: start, ...change }].sort((a, b) => a.start_count - b.start_count);
  return d;
}

export function setName(d: EditsDoc, dancer: number, name: string): EditsDoc {
  const rest = (d.dancers ?? []).filter((x) => x.dancer !== dancer);
  d.dancers = name.trim() ? [...rest, { dancer, name: name.trim().slice(0, 40) }].sort((a, b) => a.dancer - b.dancer) : rest;
  return d;
}

export function removePin(d: EditsDoc, list: PinList, index: number): EditsDoc {
  const items = d[list] as unknown[] | undefined;
  if (items) items.splice(index, 1);
  return d;
}

/** Every pin in words, for the panel's list (with what to remove it). */
export function describePins(d: EditsDoc): { list: PinList; index: number; text: string }[] {
  const out: { list: PinList; index: number; text: string }[] = [];
  (d.sections ?? []).forEach((s, i) =>
    out.push({ list: 'sections', index: i, text: s.boundary === false ? `no section boundary at count ${s.start_count}` : `section ${s.label ?? '(boundary)'} from count ${s.start_count}` }),
  );
  (d.formations ?? []).forEach((f, i) => {
    const placed = (f.positions ?? []).map((p) => `${p.dancer} at (${p.x.toFixed(2)}, ${p.z.toFixed(2)})`).join(', ');
    out.push({ list: 'formations', index: i, text: `formation ${f.shape ?? ''} at count ${f.start_count}${placed ? `: ${placed}` : ''}` });
  });
  (d.moves ?? []).forEach((m, i) => out.push({ list: 'moves', index: i, text: `dancer ${m.dancer}: ${m.move} at count ${m.start_count}` }));
  (d.featured ?? []).forEach((f, i) => out.push({ list: 'featured', index: i, text: `featured ${f.dancers.join(', ')}: counts ${f.start_count}–${f.end_count - 1}` }));
  (d.unison ?? []).forEach((u, i) => out.push({ list: 'unison', index: i, text: `unison: counts ${u.start_count}–${u.end_count - 1}` }));
  return out;
}

/** The eight (its first count) holding `count`. */
export function eightStart(show: Show, count: number): number {
  let start = 0;
  for (const e of show.music.eights) if (e.start_count <= count) start = e.start_count;
  return start;
}
