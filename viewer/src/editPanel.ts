// The studio panel's elements (editMode.ts wires them): tools, the formation editor's canvas, shape
// thumbnails, the move, span and section rows, names and the pins list. Text goes in with textContent.
import type { Show } from './show';
import { SECTION_LABELS } from './editState';
import { sectionName, t } from './i18n';

export interface StudioLibrary {
  moves: { name: string; label?: string; counts: number; category: string; energy: number }[];
  shapes: { name: string; shape: string; positions: [number, number][] }[];
}

export function el<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string> = {}, text = ''): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}

/** A pattern's places as a 44 × 34 px thumbnail. */
function thumbnail(show: Show, positions: [number, number][]): HTMLCanvasElement {
  const thumb = el('canvas', { width: '44', height: '34' });
  const g = thumb.getContext('2d');
  if (g) {
    g.fillStyle = '#ddd';
    const k = Math.min(40 / show.stage.width_m, 30 / show.stage.depth_m);
    for (const [x, z] of positions) g.fillRect(22 + x * k - 1.5, 17 + z * k - 1.5, 3, 3);
  }
  return thumb;
}

export function buildPanel(show: Show, library: StudioLibrary) {
  const button = (id: string, text: string, title = '') => el('button', { id, ...(title ? { title } : {}) }, text);
  const row = (...children: HTMLElement[]) => {
    const r = el('div', { class: 'studio-row' });
    r.append(...children);
    return r;
  };
  const p = {
    root: el('aside', { id: 'studio', 'aria-label': 'studio: edit the show' }),
    status: el('div', { id: 'studio-status' }),
    undo: button('studio-undo', t('undo'), 'undo (ctrl+z)'),
    redo: button('studio-redo', t('redo'), 'redo (ctrl+shift+z)'),
    replan: button('studio-replan', t('replan')),
    preview: button('studio-preview', t('preview3d'), 'bake the new plan and show it in 3D (not saved)'),
    save: button('studio-save', t('save')),
    canvas: el('canvas', { id: 'studio-map', width: '320', height: '260' }),
    readout: el('div', { id: 'studio-readout' }),
    shapes: el('div', { id: 'studio-shapes', class: 'studio-row' }),
    shapeButtons: [] as { name: string; button: HTMLButtonElement }[],
    earlier: button('studio-earlier', t('earlier')),
    later: button('studio-later', t('later')),
    current: el('div', { id: 'studio-current' }),
    who: el('select', { id: 'studio-dancer', title: 'dancer' }),
    moveInput: el('input', { id: 'studio-move', list: 'studio-moves', placeholder: t('movePlaceholder') }),
    moveList: el('datalist', { id: 'studio-moves' }),
    setMove: button('studio-set-move', t('swapMove')),
    movePreview: el('div', { id: 'studio-move-preview' }),
    eights: el('input', { id: 'studio-eights', type: 'number', min: '1', max: '16', value: '2', title: 'eights' }),
    feature: button('studio-feature', t('featureDancer')),
    unison: button('studio-unison', t('unison')),
    label: el('select', { id: 'studio-label' }),
    relabel: button('studio-relabel', t('labelSection')),
    boundary: button('studio-boundary', t('boundaryHere')),
    unbound: button('studio-unbound', t('joinPrevious')),
    names: [] as HTMLInputElement[],
    pins: el('ul', { id: 'studio-pins' }),
  };
  show.dancers.forEach((d, i) => p.who.append(el('option', { value: String(i + 1) }, `${d.id} ${d.name ?? ''}`.trim())));
  for (const m of library.moves) p.moveList.append(el('option', { value: m.name }, `${m.label ?? m.name} · ${m.category}`));
  for (const l of SECTION_LABELS) p.label.append(el('option', { value: l }, sectionName(l)));
  for (const s of library.shapes) {
    const b = el('button', { class: 'studio-shape', 'data-shape': s.name, title: `${s.name} (${s.shape})` });
    b.append(thumbnail(show, s.positions), el('span', {}, s.name));
    p.shapes.append(b);
    p.shapeButtons.push({ name: s.name, button: b });
  }
  const names = el('div', { id: 'studio-names', class: 'studio-row' });
  show.dancers.forEach((d, i) => {
    const input = el('input', { 'data-dancer': String(i + 1), placeholder: `${t('namePlaceholder')} ${d.id}`, maxlength: '40', size: '6' });
    input.value = d.name ?? '';
    names.append(input);
    p.names.push(input);
  });
  p.root.append(
    el('h2', {}, t('studio')),
    row(p.undo, p.redo, p.replan, p.preview, p.save),
    p.status, p.canvas, p.readout, p.shapes,
    row(p.earlier, p.later),
    p.current,
    row(p.who, p.moveInput, p.moveList, p.setMove, p.movePreview),
    row(el('span', {}, t('fromThisEight')), p.eights, el('span', {}, t('eightsColon')), p.feature, p.unison),
    row(p.label, p.relabel, p.boundary, p.unbound),
    el('h3', {}, t('names')), names, el('h3', {}, t('pins')), p.pins,
  );
  // Typing a name or a move must not play, seek or switch cameras (the viewer's shortcuts).
  p.root.addEventListener('keydown', (e) => e.stopPropagation());
  return p;
}

export type Panel = ReturnType<typeof buildPanel>;
