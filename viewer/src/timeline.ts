// The timeline under the stage: sections as labelled blocks, accents as ticks (taller = stronger),
// formation changes as diamonds; a click seeks there. Song text goes in with textContent only.
import type { Show } from './show';
import { timeOfCount } from './music';
import { sectionName } from './i18n';

const SECTION_COLOURS: Record<string, string> = {
  intro: '#44506a',
  A: '#3f6f8f',
  B: '#5c7d3f',
  C: '#7d6a3f',
  chorus: '#a8434f',
  bridge: '#6b4f8f',
  interlude: '#4f6b6b',
  outro: '#44506a',
};

export interface Timeline {
  update(tS: number): void;
}

export function createTimeline(root: HTMLElement, show: Show, seek: (tS: number) => void): Timeline {
  const duration = Math.max(show.duration_s, 1e-3);
  const pct = (tS: number) => `${Math.min(Math.max((tS / duration) * 100, 0), 100)}%`;
  root.replaceChildren();
  const sections = document.createElement('div');
  sections.className = 'tl-sections';
  for (const s of show.music.sections) {
    const block = document.createElement('div');
    block.className = 'tl-section';
    block.dataset.label = s.label;
    block.style.left = pct(s.start_s);
    block.style.width = `${((s.end_s - s.start_s) / duration) * 100}%`;
    block.style.background = SECTION_COLOURS[s.label] ?? '#555';
    block.textContent = sectionName(s.label);
    block.title = `${sectionName(s.label)} (counts ${s.start_count}–${s.end_count - 1})`;
    sections.appendChild(block);
  }
  const marks = document.createElement('div');
  marks.className = 'tl-marks';
  for (const a of show.music.accents) {
    const tick = document.createElement('div');
    tick.className = 'tl-accent';
    tick.style.left = pct(a.t_s);
    tick.style.height = `${30 + 70 * Math.min(Math.max(a.strength, 0), 1)}%`;
    marks.appendChild(tick);
  }
  show.formations.forEach((f, i) => {
    if (i === 0) return;
    const mark = document.createElement('div');
    mark.className = 'tl-formation';
    mark.style.left = pct(timeOfCount(show.music.counts_s, f.start_count));
    mark.title = f.name ?? f.shape;
    marks.appendChild(mark);
  });
  for (const t of show.transitions) {
    const span = document.createElement('div');
    span.className = 'tl-transition';
    const a = timeOfCount(show.music.counts_s, t.start_count);
    const b = timeOfCount(show.music.counts_s, t.end_count);
    span.style.left = pct(a);
    span.style.width = `${((b - a) / duration) * 100}%`;
    marks.appendChild(span);
  }
  const head = document.createElement('div');
  head.className = 'tl-playhead';
  root.append(sections, marks, head);

  root.addEventListener('pointerdown', (e) => {
    const box = root.getBoundingClientRect();
    seek(((e.clientX - box.left) / box.width) * duration);
  });

  // The playhead moves by a transform on its own layer, and only when it moves a whole pixel: a
  // style change every frame would repaint the timeline, which software compositing pays for.
  let shownPx = Number.NaN;
  return {
    update(tS) {
      const px = Math.round((Math.min(Math.max(tS / duration, 0), 1)) * root.clientWidth);
      if (px === shownPx) return;
      shownPx = px;
      head.style.transform = `translateX(${px}px)`;
    },
  };
}
