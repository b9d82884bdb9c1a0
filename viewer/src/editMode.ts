// The studio's edit mode (served by `gunbu studio` on 127.0.0.1 with a per-run token): the panel
// (editPanel.ts) builds the gunbu.edits/1 document — dragged dancers, shapes, formation changes moved
// by eights, moves swapped, featured and unison spans, sections, names — sends it to be planned
// again, and puts the new plan into the page in place (the music keeps playing where it was). Save
// writes the edits file and the show folder; 3D preview bakes the new plan without saving.
import { t, tf } from './i18n';
import type { Show } from './show';
import { formationAt } from './formation';
import { countAt } from './music';
import { createEditMap, type EditMap } from './editMap';
import { buildPanel, el, type Panel, type StudioLibrary } from './editPanel';
import {
  EditHistory, addFeatured, addUnison, describePins, eightStart, emptyEdits, moveChange, pinMove, pinPosition,
  pinSection, pinShape, removePin, setName, type EditsDoc,
} from './editState';

export interface StudioHost {
  show: Show;
  time(): number;
  seek(tS: number): void;
  /** Redraw what reads the show (timeline, formation map) after it changed in place. */
  refresh(): void;
}

declare global {
  interface Window {
    __gunbuStudio?: { ready: boolean; edits(): EditsDoc; busy(): boolean; replans: number; map: EditMap };
  }
}

/** This run's token when the page was opened from the studio (never for a show.html on disk). */
export function studioToken(loc: Location): string | null {
  if (loc.protocol !== 'http:' || !['127.0.0.1', 'localhost'].includes(loc.hostname)) return null;
  return new URLSearchParams(loc.search).get('token');
}

type Api = (path: string, body?: unknown) => Promise<unknown>;

function client(token: string): Api {
  return async (path, body) => {
    const r = await fetch(path, {
      method: body === undefined ? 'GET' : 'POST',
      headers: { 'X-Gunbu-Token': token, 'Content-Type': 'application/json' },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    const doc = (await r.json()) as { error?: string };
    if (!r.ok) throw new Error(doc.error ?? `the studio answered ${r.status}`);
    return doc;
  };
}

class Studio {
  busy = false;
  replans = 0;
  readonly map: EditMap;
  shownEight = -1;

  constructor(
    private host: StudioHost,
    private api: Api,
    private history: EditHistory,
    private p: Panel,
  ) {
    this.map = createEditMap(
      p.canvas,
      p.readout,
      host.show,
      (start, shape, dancer, x, z) => this.edit((doc) => pinPosition(doc, start, shape, dancer, x, z)),
      (dancer) => {
        p.who.value = String(dancer);
        this.shownEight = -1;
      },
    );
  }

  get show(): Show {
    return this.host.show;
  }

  nowCount(): number {
    return countAt(this.show.music.counts_s, this.host.time());
  }

  say(text: string, error = false): void {
    this.p.status.textContent = text;
    this.p.status.classList.toggle('error', error);
  }

  drawPins(): void {
    this.p.pins.replaceChildren();
    for (const pin of describePins(this.history.current)) {
      const li = el('li', {}, pin.text);
      const x = el('button', { title: 'remove this pin' }, '×');
      x.addEventListener('click', () => this.edit((doc) => removePin(doc, pin.list, pin.index)));
      li.append(x);
      this.p.pins.append(li);
    }
    this.p.undo.disabled = !this.history.canUndo;
    this.p.redo.disabled = !this.history.canRedo;
  }

  /** Send the edits; the plan that comes back replaces the page's in place. */
  async plan(path: '/api/replan' | '/api/save', doc: EditsDoc): Promise<void> {
    this.busy = true;
    this.say(path === '/api/save' ? t('saving') : t('planning'));
    const t0 = performance.now();
    try {
      Object.assign(this.show, (await this.api(path, doc)) as Show);
      this.replans++;
      this.host.refresh();
      this.map.update(this.nowCount(), true);
      this.shownEight = -1;
      this.say(path === '/api/save'
        ? 'saved the edits file and the show folder (reload the page to see the new 3D dance)'
        : `planned again in ${Math.round(performance.now() - t0)} ms`);
    } catch (e) {
      this.say((e as Error).message, true);
    } finally {
      this.busy = false;
    }
  }

  edit(change: (d: EditsDoc) => EditsDoc): void {
    const doc = this.history.apply(change);
    this.drawPins();
    void this.plan('/api/replan', doc);
  }

  async preview(): Promise<void> {
    this.busy = true;
    this.say('baking the 3D preview…');
    try {
      await this.api('/api/preview', {});
      const at = new URLSearchParams(location.search);
      at.set('t', this.host.time().toFixed(2));
      location.replace(`${location.pathname}?${at.toString()}`);
    } catch (e) {
      this.say((e as Error).message, true);
      this.busy = false;
    }
  }

  /** The eights from the current one for the span the panel asks for. */
  span(): [number, number] {
    const start = eightStart(this.show, this.nowCount());
    const end = Math.min(start + 8 * Math.max(1, Number(this.p.eights.value) || 1), this.show.music.counts_s.length);
    return [start, end];
  }

  sectionStart(): number {
    const c = this.nowCount();
    return this.show.music.sections.find((s) => s.start_count <= c && c < s.end_count)?.start_count ?? 0;
  }

  /** What dancer `who` dances now, once per eight (and after a re-plan). */
  tick(): void {
    const c = this.nowCount();
    this.map.update(c);
    const eight = eightStart(this.show, c);
    if (eight !== this.shownEight) {
      this.shownEight = eight;
      const k = Number(this.p.who.value);
      const m = this.show.moves?.find((x) => x.dancer === k && x.start_count <= c && c < x.end_count);
      this.p.current.textContent = m
        ? tf('dancerAtCount', { k, c: Math.floor(c), m: m.label ?? m.move, r: m.role }) + (m.pin ? tf('pinnedByComma', { p: m.pin }) : '')
        : '';
    }
    requestAnimationFrame(() => this.tick());
  }
}

function wirePlanning(s: Studio, p: Panel, history: EditHistory): void {
  p.undo.addEventListener('click', () => { void s.plan('/api/replan', history.undo()); s.drawPins(); });
  p.redo.addEventListener('click', () => { void s.plan('/api/replan', history.redo()); s.drawPins(); });
  p.replan.addEventListener('click', () => void s.plan('/api/replan', history.current));
  p.save.addEventListener('click', () => void s.plan('/api/save', history.current));
  p.preview.addEventListener('click', () => void s.preview());
  window.addEventListener('keydown', (e) => {
    if (!(e.ctrlKey || e.metaKey) || e.key.toLowerCase() !== 'z') return;
    e.preventDefault();
    (e.shiftKey ? p.redo : p.undo).click();
  });
}

function wireFormations(s: Studio, p: Panel): void {
  for (const { name, button } of p.shapeButtons) {
    button.addEventListener('click', () => {
      const f = formationAt(s.show, s.nowCount());
      if (f) s.edit((doc) => pinShape(doc, f.start_count, name));
    });
  }
  const shiftChange = (delta: number) => {
    const f = formationAt(s.show, s.nowCount());
    if (f && f.start_count > 0) s.edit((doc) => moveChange(doc, f.start_count, f.name, delta));
  };
  p.earlier.addEventListener('click', () => shiftChange(-8));
  p.later.addEventListener('click', () => shiftChange(8));
}

function wireMoves(s: Studio, p: Panel, library: StudioLibrary): void {
  p.moveInput.addEventListener('input', () => {
    // A small preview of the chosen move: how long, what kind, how energetic, how many match.
    const q = p.moveInput.value.trim().toLowerCase();
    const m = library.moves.find((x) => x.name === p.moveInput.value.trim());
    const matches = q ? library.moves.filter((x) => x.name.includes(q)).length : library.moves.length;
    p.movePreview.textContent = m ? `${m.name}: ${m.counts} counts · ${m.category} · energy ${m.energy.toFixed(2)}` : `${matches} moves match`;
  });
  p.setMove.addEventListener('click', () => {
    const name = p.moveInput.value.trim();
    if (!library.moves.some((m) => m.name === name)) return s.say(`no move ${JSON.stringify(name)} in the library`, true);
    const start = eightStart(s.show, s.nowCount());
    s.edit((doc) => pinMove(doc, Number(p.who.value), start, name));
  });
  p.who.addEventListener('change', () => { s.shownEight = -1; });
  p.feature.addEventListener('click', () => { const [a, b] = s.span(); s.edit((doc) => addFeatured(doc, a, b, [Number(p.who.value)])); });
  p.unison.addEventListener('click', () => { const [a, b] = s.span(); s.edit((doc) => addUnison(doc, a, b)); });
}

function wireSections(s: Studio, p: Panel): void {
  p.relabel.addEventListener('click', () => { const c = s.sectionStart(); s.edit((doc) => pinSection(doc, c, { label: p.label.value })); });
  p.boundary.addEventListener('click', () => { const c = eightStart(s.show, s.nowCount()); s.edit((doc) => pinSection(doc, c, { boundary: true })); });
  p.unbound.addEventListener('click', () => { const c = s.sectionStart(); if (c > 0) s.edit((doc) => pinSection(doc, c, { boundary: false })); });
  p.names.forEach((input, i) => {
    input.addEventListener('change', () => {
      p.who.options[i].textContent = `${s.show.dancers[i].id} ${input.value.trim()}`.trim();
      s.edit((doc) => setName(doc, i + 1, input.value));
    });
  });
}

export async function startStudio(host: StudioHost, token: string): Promise<void> {
  const api = client(token);
  const history = new EditHistory(((await api('/api/edits')) as EditsDoc) ?? emptyEdits());
  const library = (await api('/api/library')) as StudioLibrary;
  const p = buildPanel(host.show, library);
  document.getElementById('app')!.append(p.root);
  document.body.classList.add('studio');
  const s = new Studio(host, api, history, p);
  wirePlanning(s, p, history);
  wireFormations(s, p);
  wireMoves(s, p, library);
  wireSections(s, p);
  const resume = Number(new URLSearchParams(location.search).get('t'));
  if (resume > 0) host.seek(resume); // back from a 3D preview: the music where it was
  s.drawPins();
  s.say(t('editModeHello'));
  window.__gunbuStudio = { ready: true, edits: () => history.current, busy: () => s.busy, get replans() { return s.replans; }, map: s.map };
  s.tick();
}
