// The studio's edit mode (served by `gunbu studio` on 127.0.0.1 with a per-run token): a panel that
// builds the gunbu.edits/1 document — dragged dancers, shapes, formation changes moved by eights,
// moves swapped, featured and unison spans, sections, names — sends it to be planned again, and
// puts the new plan into the page in place (the music keeps playing where it was). Save writes the
// edits file and the show folder. All text from the song or the user goes in with textContent.
import type { Show } from './show';
import { formationAt } from './formation';
import { countAt } from './music';
import { createEditMap, type EditMap } from './editMap';
import {
  EditHistory, SECTION_LABELS, addFeatured, addUnison, describePins, eightStart, emptyEdits, moveChange, pinMove,
  pinPosition, pinSection, pinShape, removePin, setName, type EditsDoc,
} from './editState';

export interface StudioHost {
  show: Show;
  time(): number;
  seek(tS: number): void;
  /** Redraw what reads the show (timeline, formation map) after it changed in place. */
  refresh(): void;
}

interface Library {
  moves: { name: string; counts: number; category: string; energy: number }[];
  shapes: { name: string; shape: string; positions: [number, number][] }[];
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

function el<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string> = {}, text = ''): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}

export async function startStudio(host: StudioHost, token: string): Promise<void> {
  const api = async (path: string, body?: unknown): Promise<unknown> => {
    const r = await fetch(path, {
      method: body === undefined ? 'GET' : 'POST',
      headers: { 'X-Gunbu-Token': token, 'Content-Type': 'application/json' },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    const doc = (await r.json()) as { error?: string };
    if (!r.ok) throw new Error(doc.error ?? `the studio answered ${r.status}`);
    return doc;
  };
  const show = host.show;
  const history = new EditHistory(((await api('/api/edits')) as EditsDoc) ?? emptyEdits());
  const library = (await api('/api/library')) as Library;

  const panel = el('aside', { id: 'studio', 'aria-label': 'studio: edit the show' });
  // Typing a name or a move must not play, seek or switch cameras (the viewer's shortcuts).
  panel.addEventListener('keydown', (e) => e.stopPropagation());
  const status = el('div', { id: 'studio-status' });
  const tools = el('div', { class: 'studio-row' });
  const undo = el('button', { id: 'studio-undo', title: 'undo (ctrl+z)' }, '↶ undo');
  const redo = el('button', { id: 'studio-redo', title: 'redo (ctrl+shift+z)' }, '↷ redo');
  const replan = el('button', { id: 'studio-replan' }, 're-plan');
  const save = el('button', { id: 'studio-save' }, 'save');
  const preview = el('button', { id: 'studio-preview', title: 'bake the new plan and show it in 3D (not saved)' }, '3D preview');
  tools.append(undo, redo, replan, preview, save);
  const canvas = el('canvas', { id: 'studio-map', width: '320', height: '260' });
  const readout = el('div', { id: 'studio-readout' });
  const shapes = el('div', { id: 'studio-shapes', class: 'studio-row' });
  const change = el('div', { class: 'studio-row' });
  const earlier = el('button', { id: 'studio-earlier' }, '◀ change 1 eight earlier');
  const later = el('button', { id: 'studio-later' }, 'later ▶');
  change.append(earlier, later);
  const moveRow = el('div', { class: 'studio-row' });
  const who = el('select', { id: 'studio-dancer', title: 'dancer' });
  show.dancers.forEach((d, i) => who.append(el('option', { value: String(i + 1) }, `${d.id} ${d.name ?? ''}`.trim())));
  const moveInput = el('input', { id: 'studio-move', list: 'studio-moves', placeholder: 'move for this eight…' });
  const moveList = el('datalist', { id: 'studio-moves' });
  for (const m of library.moves) moveList.append(el('option', { value: m.name }, `${m.counts} counts · ${m.category}`));
  const setMove = el('button', { id: 'studio-set-move' }, 'swap move');
  const current = el('div', { id: 'studio-current' });
  const movePreview = el('div', { id: 'studio-move-preview' });
  moveInput.addEventListener('input', () => {
    // A small preview of the chosen move: how long, what kind, how energetic, how many match.
    const q = moveInput.value.trim().toLowerCase();
    const m = library.moves.find((x) => x.name === moveInput.value.trim());
    const matches = q ? library.moves.filter((x) => x.name.includes(q)).length : library.moves.length;
    movePreview.textContent = m
      ? `${m.name}: ${m.counts} counts · ${m.category} · energy ${m.energy.toFixed(2)}`
      : `${matches} moves match`;
  });
  moveRow.append(who, moveInput, moveList, setMove, movePreview);
  const spanRow = el('div', { class: 'studio-row' });
  const eights = el('input', { id: 'studio-eights', type: 'number', min: '1', max: '16', value: '2', title: 'eights' });
  const feature = el('button', { id: 'studio-feature' }, 'feature dancer');
  const unison = el('button', { id: 'studio-unison' }, 'unison');
  spanRow.append(el('span', {}, 'from this eight, for'), eights, el('span', {}, 'eights:'), feature, unison);
  const sectionRow = el('div', { class: 'studio-row' });
  const label = el('select', { id: 'studio-label' });
  for (const l of SECTION_LABELS) label.append(el('option', { value: l }, l));
  const relabel = el('button', { id: 'studio-relabel' }, 'label section');
  const boundary = el('button', { id: 'studio-boundary' }, 'boundary here');
  const unbound = el('button', { id: 'studio-unbound' }, 'join with previous');
  sectionRow.append(label, relabel, boundary, unbound);
  const names = el('div', { id: 'studio-names', class: 'studio-row' });
  show.dancers.forEach((d, i) => {
    const input = el('input', { 'data-dancer': String(i + 1), placeholder: `name ${d.id}`, maxlength: '40', size: '6' });
    input.value = d.name ?? '';
    input.addEventListener('change', () => {
      who.options[i].textContent = `${d.id} ${input.value.trim()}`.trim();
      edit((doc) => setName(doc, i + 1, input.value));
    });
    names.append(input);
  });
  const pins = el('ul', { id: 'studio-pins' });
  panel.append(el('h2', {}, 'Studio'), tools, status, canvas, readout, shapes, change, current, moveRow, spanRow, sectionRow,
    el('h3', {}, 'Names'), names, el('h3', {}, 'Pins'), pins);
  document.getElementById('app')!.append(panel);
  document.body.classList.add('studio');

  let busy = false;
  let replans = 0;
  const say = (text: string, error = false) => {
    status.textContent = text;
    status.classList.toggle('error', error);
  };
  const nowCount = () => countAt(show.music.counts_s, host.time());

  const map = createEditMap(canvas, readout, show, (start, shape, dancer, x, z) =>
    edit((doc) => pinPosition(doc, start, shape, dancer, x, z)));

  for (const s of library.shapes) {
    const b = el('button', { class: 'studio-shape', 'data-shape': s.name, title: `${s.name} (${s.shape})` });
    const thumb = el('canvas', { width: '44', height: '34' });
    const g = thumb.getContext('2d');
    if (g) {
      g.fillStyle = '#ddd';
      const k = Math.min(40 / show.stage.width_m, 30 / show.stage.depth_m);
      for (const [x, z] of s.positions) g.fillRect(22 + x * k - 1.5, 17 + z * k - 1.5, 3, 3);
    }
    b.append(thumb, el('span', {}, s.name));
    b.addEventListener('click', () => {
      const f = formationAt(show, nowCount());
      if (f) edit((doc) => pinShape(doc, f.start_count, s.name));
    });
    shapes.append(b);
  }

  const drawPins = () => {
    pins.replaceChildren();
    for (const p of describePins(history.current)) {
      const li = el('li', {}, p.text);
      const x = el('button', { title: 'remove this pin' }, '×');
      x.addEventListener('click', () => edit((doc) => removePin(doc, p.list, p.index)));
      li.append(x);
      pins.append(li);
    }
    undo.disabled = !history.canUndo;
    redo.disabled = !history.canRedo;
  };

  /** Send the edits; the plan that comes back replaces the page's in place. */
  const plan = async (path: '/api/replan' | '/api/save', doc: EditsDoc) => {
    busy = true;
    say(path === '/api/save' ? 'saving…' : 'planning…');
    const t0 = performance.now();
    try {
      const next = (await api(path, doc)) as Show;
      Object.assign(show, next);
      replans++;
      host.refresh();
      map.update(nowCount(), true);
      say(path === '/api/save'
        ? 'saved the edits file and the show folder (reload the page to see the new 3D dance)'
        : `planned again in ${Math.round(performance.now() - t0)} ms`);
    } catch (e) {
      say((e as Error).message, true);
    } finally {
      busy = false;
    }
  };
  const edit = (change: (d: EditsDoc) => EditsDoc) => {
    const doc = history.apply(change);
    drawPins();
    void plan('/api/replan', doc);
  };

  undo.addEventListener('click', () => { void plan('/api/replan', history.undo()); drawPins(); });
  redo.addEventListener('click', () => { void plan('/api/replan', history.redo()); drawPins(); });
  replan.addEventListener('click', () => void plan('/api/replan', history.current));
  preview.addEventListener('click', async () => {
    busy = true;
    say('baking the 3D preview…');
    try {
      await api('/api/preview', {});
      const at = new URLSearchParams(location.search);
      at.set('t', host.time().toFixed(2));
      location.replace(`${location.pathname}?${at.toString()}`);
    } catch (e) {
      say((e as Error).message, true);
      busy = false;
    }
  });
  save.addEventListener('click', () => void plan('/api/save', history.current));
  const shiftChange = (delta: number) => {
    const f = formationAt(show, nowCount());
    if (f && f.start_count > 0) edit((doc) => moveChange(doc, f.start_count, f.name, delta));
  };
  earlier.addEventListener('click', () => shiftChange(-8));
  later.addEventListener('click', () => shiftChange(8));
  setMove.addEventListener('click', () => {
    const name = moveInput.value.trim();
    if (!library.moves.some((m) => m.name === name)) return say(`no move ${JSON.stringify(name)} in the library`, true);
    const start = eightStart(show, nowCount());
    edit((doc) => pinMove(doc, Number(who.value), start, name));
  });
  const span = () => {
    const start = eightStart(show, nowCount());
    const end = Math.min(start + 8 * Math.max(1, Number(eights.value) || 1), show.music.counts_s.length);
    return [start, end] as const;
  };
  feature.addEventListener('click', () => { const [a, b] = span(); edit((doc) => addFeatured(doc, a, b, [Number(who.value)])); });
  unison.addEventListener('click', () => { const [a, b] = span(); edit((doc) => addUnison(doc, a, b)); });
  const sectionStart = () => show.music.sections.find((s) => s.start_count <= nowCount() && nowCount() < s.end_count)?.start_count ?? 0;
  relabel.addEventListener('click', () => { const s = sectionStart(); edit((doc) => pinSection(doc, s, { label: label.value })); });
  boundary.addEventListener('click', () => { const c = eightStart(show, nowCount()); edit((doc) => pinSection(doc, c, { boundary: true })); });
  unbound.addEventListener('click', () => { const s = sectionStart(); if (s > 0) edit((doc) => pinSection(doc, s, { boundary: false })); });
  window.addEventListener('keydown', (e) => {
    if (!(e.ctrlKey || e.metaKey) || e.key.toLowerCase() !== 'z') return;
    e.preventDefault();
    (e.shiftKey ? redo : undo).click();
  });

  let shownEight = -1;
  const tick = () => {
    const c = nowCount();
    map.update(c);
    const eight = eightStart(show, c);
    if (eight !== shownEight) {
      shownEight = eight;
      const k = Number(who.value);
      const m = show.moves?.find((x) => x.dancer === k && x.start_count <= c && c < x.end_count);
      current.textContent = m ? `dancer ${k} at count ${Math.floor(c)}: ${m.move} (${m.role})${m.pin ? `, pinned by ${m.pin}` : ''}` : '';
    }
    requestAnimationFrame(tick);
  };
  who.addEventListener('change', () => { shownEight = -1; });
  const resume = Number(new URLSearchParams(location.search).get('t'));
  if (resume > 0) host.seek(resume); // back from a 3D preview: the music where it was
  drawPins();
  say('edit mode: drag dancers, pick shapes, swap moves; every edit is planned again');
  window.__gunbuStudio = { ready: true, edits: () => history.current, busy: () => busy, get replans() { return replans; }, map };
  tick();
}
