// The count as the dancers call it: the count in the eight (1–8) large, the eight number and the
// section beside it, and eight dots with the current one lit.
import type { Show } from './show';
import { countInEightAt, sectionAt } from './music';
import { sectionName, t } from './i18n';

export interface CountDisplay {
  update(tS: number): void;
}

export function createCountDisplay(root: HTMLElement, show: Show): CountDisplay {
  root.replaceChildren();
  const big = document.createElement('div');
  big.className = 'count-big';
  big.id = 'count-number';
  const side = document.createElement('div');
  side.className = 'count-side';
  const eight = document.createElement('div');
  eight.className = 'count-eight';
  eight.id = 'count-eight';
  const section = document.createElement('div');
  section.className = 'count-section';
  section.id = 'count-section';
  const dots = document.createElement('div');
  dots.className = 'count-dots';
  const dotEls = Array.from({ length: 8 }, () => dots.appendChild(document.createElement('span')));
  side.append(eight, section, dots);
  root.append(big, side);

  let shown = '';
  return {
    update(tS) {
      const c = countInEightAt(show.music, tS);
      const label = sectionAt(show.music.sections, tS)?.label ?? '';
      const key = `${c.eight}:${c.count}:${label}`;
      if (key === shown) return;
      shown = key;
      big.textContent = c.count > 0 ? String(c.count) : '·';
      eight.textContent = c.eight > 0 ? `${t('eight')} ${c.eight}` : t('countIn');
      section.textContent = sectionName(label);
      root.dataset.count = String(c.count);
      root.dataset.songCount = String(c.songCount);
      dotEls.forEach((d, i) => d.classList.toggle('on', i < c.count));
    },
  };
}
