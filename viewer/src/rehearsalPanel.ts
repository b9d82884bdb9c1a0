// The rehearsal aids on the page: mirror, loop (a section or eights A–B), one count at a time, the
// side list of dancers with the move each is dancing, the move on hover, and one dancer
// highlighted (the others dimmed) or isolated (the others hidden). The logic is in rehearsal.ts.
import * as THREE from 'three';
import type { Show } from './show';
import type { ShowClock } from './clock';
import type { DancerView } from './dancers';
import { t } from './i18n';
import {
  dancerCall,
  eightIndexAt,
  eightsLoop,
  loopJump,
  moveAt,
  movesByDancer,
  nextFocus,
  plainMove,
  sectionLoop,
  stepCount,
  type Focus,
  type LoopRange,
} from './rehearsal';

export interface RehearsalOptions {
  show: Show;
  clock: ShowClock;
  scene: THREE.Scene;
  camera: THREE.Camera;
  canvas: HTMLCanvasElement;
  dancers: DancerView[];
}

export interface RehearsalState {
  mirrored: boolean;
  loop: LoopRange | null;
  markA: number | null;
  focus: Focus;
}

export interface Rehearsal {
  readonly state: RehearsalState;
  update(tS: number, count: number): void;
  /** Where a dancer's hips are on the canvas, in CSS pixels from its left and top edges. */
  screenOf(index: number): { x: number; y: number } | null;
  /** How a dancer is drawn now, read back from the scene: whole, dimmed or hidden. */
  shown(index: number): 'full' | 'dimmed' | 'hidden';
}

const $ = (id: string) => document.getElementById(id);

/** Others dimmed to this opacity while one dancer is highlighted. */
const DIMMED = 0.18;

function applyFocus(dancers: DancerView[], focus: Focus): void {
  dancers.forEach((d, i) => {
    const other = focus !== null && focus.dancer !== i;
    d.body.visible = !(other && focus?.mode === 'isolate');
    d.tag.visible = d.body.visible;
    const dim = other && focus?.mode === 'highlight';
    for (const m of d.materials) {
      m.userData.full ??= { opacity: m.opacity, transparent: m.transparent };
      const full = m.userData.full as { opacity: number; transparent: boolean };
      const opacity = dim ? DIMMED : full.opacity;
      if (m.opacity === opacity) continue;
      m.opacity = opacity;
      m.transparent = dim || full.transparent;
      m.needsUpdate = true;
    }
    d.tag.material.opacity = dim ? 0.35 : 1;
  });
}

/** The side list: one row per dancer, the colour, the number and name, the move and role now. */
function buildList(root: HTMLElement, show: Show, onPick: (i: number) => void): HTMLElement[] {
  root.replaceChildren();
  const hint = document.createElement('div');
  hint.className = 'dl-hint';
  hint.textContent = t('focusHelp');
  const rows = show.dancers.map((d, i) => {
    const row = document.createElement('button');
    row.className = 'dl-row';
    row.dataset.dancer = String(i);
    const swatch = document.createElement('span');
    swatch.className = 'dl-swatch';
    swatch.style.background = d.color;
    const who = document.createElement('span');
    who.className = 'dl-who';
    who.textContent = dancerCall(d);
    const move = document.createElement('span');
    move.className = 'dl-move';
    row.append(swatch, who, move);
    row.addEventListener('click', () => {
      onPick(i);
      row.blur();
    });
    return row;
  });
  root.append(...rows, hint);
  return rows;
}

/** The loop's name beside the buttons and its band on the timeline. */
function showLoop(state: RehearsalState, band: HTMLElement, durationS: number): void {
  const l = state.loop;
  const status = $('loop-status');
  if (status) {
    const marked = state.markA !== null ? `A = ${t('eight')} ${state.markA + 1}` : '';
    status.textContent = l ? `${t('loopOf')} ${l.firstEight + 1}–${l.lastEight + 1}` : marked;
  }
  $('loop-section')?.classList.toggle('on', l !== null);
  document.body.classList.toggle('looping', l !== null);
  const duration = Math.max(durationS, 1e-3);
  if (l) {
    band.style.left = `${(l.startS / duration) * 100}%`;
    band.style.width = `${((l.endS - l.startS) / duration) * 100}%`;
  }
  band.classList.toggle('hidden', l === null);
}

/** The buttons of index.html and the keys, both to the same actions. */
function bindKeys(actions: Record<string, () => void>): void {
  const buttons: Record<string, string> = {
    mirror: 'm',
    'loop-section': 'l',
    'loop-a': '[',
    'loop-b': ']',
    'loop-off': '\\',
    'step-back': ',',
    'step-forward': '.',
  };
  for (const [id, key] of Object.entries(buttons)) {
    const el = $(id);
    el?.addEventListener('click', () => actions[key]());
    el?.addEventListener('pointerup', () => el.blur());
  }
  window.addEventListener('keydown', (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    const typing = e.target instanceof HTMLInputElement || e.target instanceof HTMLTextAreaElement;
    if (typing || e.target instanceof HTMLSelectElement) return;
    const act = actions[e.key];
    if (!act) return;
    act();
    e.preventDefault();
  });
}

type Describe = (i: number) => { who: string; move: string; role: string };
type ScreenOf = (i: number) => { x: number; y: number } | null;

/** The tip over the dancer nearest the pointer (within 48 px): number, name, move and role. */
function attachHover(canvas: HTMLCanvasElement, dancers: DancerView[], screenOf: ScreenOf, describe: Describe): void {
  const tip = $('dancer-tip');
  if (!tip) return;
  canvas.addEventListener('pointermove', (e) => {
    const box = canvas.getBoundingClientRect();
    let best = -1;
    let bestD = 48;
    dancers.forEach((d, i) => {
      const p = screenOf(i);
      if (!p || !d.body.visible) return;
      const dist = Math.hypot(p.x - (e.clientX - box.left), p.y - (e.clientY - box.top));
      if (dist < bestD) [best, bestD] = [i, dist];
    });
    tip.classList.toggle('hidden', best < 0);
    if (best < 0) return;
    const info = describe(best);
    tip.textContent = `${info.who} · ${info.move}${info.role ? ` (${info.role})` : ''}`;
    tip.dataset.dancer = String(best);
    tip.style.left = `${e.clientX + 14}px`;
    tip.style.top = `${e.clientY + 10}px`;
  });
  canvas.addEventListener('pointerleave', () => tip.classList.add('hidden'));
}

/** Where a dancer's hips are on the canvas, in CSS pixels. */
function projector(camera: THREE.Camera, canvas: HTMLCanvasElement, dancers: DancerView[]): ScreenOf {
  const world = new THREE.Vector3();
  return (index) => {
    const d = dancers[index];
    if (!d) return null;
    d.anchor.getWorldPosition(world).project(camera);
    if (world.z > 1) return null;
    return { x: ((world.x + 1) / 2) * canvas.clientWidth, y: ((1 - world.y) / 2) * canvas.clientHeight };
  };
}

/** The actions of the keys and buttons on the state. */
function rehearsalActions(o: RehearsalOptions, state: RehearsalState, redraw: () => void, focusRows: (f: Focus) => void) {
  const { show, clock, scene, dancers } = o;
  const setLoop = (loop: LoopRange | null) => {
    state.loop = loop;
    if (loop) {
      state.markA = null;
      const now = clock.time();
      if (now < loop.startS || now >= loop.endS) clock.seek(loop.startS);
    }
    redraw();
  };
  const setMirror = (on: boolean) => {
    state.mirrored = on;
    // The whole world flipped about the centre line: three.js turns the faces' winding with it, and
    // the number tags (sprites) still read the right way round.
    scene.scale.x = on ? -1 : 1;
    $('mirror')?.classList.toggle('on', on);
    document.body.classList.toggle('mirrored', on);
  };
  const step = (direction: 1 | -1) => {
    clock.pause();
    clock.seek(stepCount(show.music.counts_s, clock.time(), direction));
  };
  const setFocus = (focus: Focus) => {
    state.focus = focus;
    applyFocus(dancers, focus);
    focusRows(focus);
    document.body.dataset.focus = focus ? `${focus.mode}:${focus.dancer}` : '';
  };
  const actions: Record<string, () => void> = {
    m: () => setMirror(!state.mirrored),
    l: () => setLoop(state.loop ? null : sectionLoop(show.music, clock.time())),
    '[': () => {
      state.loop = null;
      state.markA = eightIndexAt(show.music, clock.time());
      redraw();
    },
    ']': () => {
      const b = eightIndexAt(show.music, clock.time());
      setLoop(eightsLoop(show.music, state.markA ?? b, b));
    },
    '\\': () => {
      state.markA = null;
      setLoop(null);
    },
    ',': () => step(-1),
    '.': () => step(1),
  };
  return { actions, setFocus };
}

export function createRehearsal(o: RehearsalOptions): Rehearsal {
  const { show, clock, camera, canvas, dancers } = o;
  const state: RehearsalState = { mirrored: false, loop: null, markA: null, focus: null };
  const moves = movesByDancer(show);
  const band = document.createElement('div');
  band.className = 'tl-loop';
  const redraw = () => showLoop(state, band, show.duration_s);
  let rows: HTMLElement[] = [];
  const { actions, setFocus } = rehearsalActions(o, state, redraw, (focus) =>
    rows.forEach((r, i) => {
      r.classList.toggle('on', focus?.dancer === i);
      r.dataset.focus = focus?.dancer === i ? focus.mode : '';
    }),
  );
  const listRoot = $('dancer-list');
  if (listRoot) rows = buildList(listRoot, show, (i) => setFocus(nextFocus(state.focus, i)));
  bindKeys(actions);
  let lastCount = 0;
  const describe = (i: number, count = lastCount) => {
    const d = show.dancers[i];
    const m = moveAt(moves.get(d.id), count);
    return { who: dancerCall(d), move: m ? (m.label ?? plainMove(m.move)) : t('noMove'), role: m?.role ?? '' };
  };
  const screenOf = projector(camera, canvas, dancers);
  attachHover(canvas, dancers, screenOf, (i) => describe(i));
  let shownCount = -1;
  redraw();
  return {
    state,
    screenOf,
    shown(index) {
      const d = dancers[index];
      if (!d.body.visible) return 'hidden';
      return d.materials.some((m) => m.opacity < 0.5) ? 'dimmed' : 'full';
    },
    update(tS, count) {
      lastCount = count;
      const jump = clock.playing ? loopJump(state.loop, tS) : null;
      if (jump !== null) clock.seek(jump);
      const timeline = $('timeline');
      if (timeline && !band.isConnected) timeline.appendChild(band);
      const whole = Math.floor(count);
      if (whole === shownCount) return;
      shownCount = whole;
      rows.forEach((row, i) => {
        const info = describe(i, count);
        (row.lastElementChild as HTMLElement).textContent = info.move;
        row.title = `${info.who}: ${info.move}${info.role ? ` (${info.role})` : ''}`;
      });
    },
  };
}
