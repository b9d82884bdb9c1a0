// The top-down formation map: the floor seen from above with the audience at the bottom, the
// numbered dancers where the plan puts them, and the paths of the transition under way or next.
import type { Show } from './show';
import type { Focus } from './rehearsal';
import { t } from './i18n';
import { currentOrNextTransition, formationAt, positionsAt, transitionAt } from './formation';

export interface FormationMap {
  update(count: number): void;
}

/** How the rehearsal aids want the map: flipped with the mirror view, one dancer in focus. */
export interface MapView {
  mirrored(): boolean;
  focus(): Focus;
}

/** The formation's name as a teacher would say it: the pattern name without the planner's variant suffix. */
export function formationCaption(name: string | undefined, shape: string): string {
  const base = (name ?? '').split('~')[0].trim();
  return !base || base.toLowerCase() === shape.toLowerCase() ? shape : base;
}

export function createFormationMap(
  canvas: HTMLCanvasElement,
  caption: HTMLElement,
  show: Show,
  view: MapView | null = null,
): FormationMap {
  const g = canvas.getContext('2d')!;
  const cssW = canvas.clientWidth || 260;
  const cssH = canvas.clientHeight || 220;
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  canvas.width = Math.round(cssW * dpr);
  canvas.height = Math.round(cssH * dpr);
  g.scale(dpr, dpr);

  const w = show.stage.width_m;
  const d = show.stage.depth_m;
  const margin = 14;
  const bottomBand = 18; // room for the audience label
  const scale = Math.min((cssW - 2 * margin) / w, (cssH - 2 * margin - bottomBand) / d);
  const ox = cssW / 2;
  const oy = margin + (d / 2) * scale;
  // Stage x → right, stage z (toward the audience) → down the map.
  const px = (x: number) => ox + (view?.mirrored() ? -x : x) * scale;
  const py = (z: number) => oy + z * scale;

  const drawFloor = () => {
    g.clearRect(0, 0, cssW, cssH);
    g.fillStyle = 'rgba(20, 20, 28, 0.92)';
    g.fillRect(0, 0, cssW, cssH);
    g.fillStyle = '#2c2925';
    g.fillRect(px(-w / 2), py(-d / 2), w * scale, d * scale);
    g.strokeStyle = 'rgba(255,255,255,0.08)';
    g.lineWidth = 1;
    for (let x = Math.ceil(-w / 2); x <= w / 2; x++) {
      g.beginPath();
      g.moveTo(px(x), py(-d / 2));
      g.lineTo(px(x), py(d / 2));
      g.stroke();
    }
    for (let z = Math.ceil(-d / 2); z <= d / 2; z++) {
      g.beginPath();
      g.moveTo(px(-w / 2), py(z));
      g.lineTo(px(w / 2), py(z));
      g.stroke();
    }
    g.strokeStyle = '#d8b25a';
    g.lineWidth = 2;
    g.beginPath();
    g.moveTo(px(-w / 2), py(d / 2));
    g.lineTo(px(w / 2), py(d / 2));
    g.stroke();
    g.fillStyle = '#d8b25a';
    g.font = '600 10px system-ui, sans-serif';
    g.textAlign = 'center';
    g.textBaseline = 'top';
    g.fillText(view?.mirrored() ? `${t('audienceLabel')} · ${t('mirrorLabel')}` : t('audienceLabel'), ox, py(d / 2) + 4);
  };

  const drawPaths = (count: number) => {
    const t = currentOrNextTransition(show, count);
    if (!t?.paths) return;
    const upcoming = count < t.start_count;
    g.save();
    g.globalAlpha = upcoming ? 0.55 : 0.85;
    g.setLineDash(upcoming ? [4, 3] : []);
    g.lineWidth = 1.6;
    t.paths.forEach((path, i) => {
      if (path.length < 2) return;
      const colour = show.dancers[i]?.color ?? '#fff';
      g.strokeStyle = colour;
      g.beginPath();
      g.moveTo(px(path[0][0]), py(path[0][1]));
      for (const p of path.slice(1)) g.lineTo(px(p[0]), py(p[1]));
      g.stroke();
      // Arrowhead at the destination.
      const [ax, az] = path[path.length - 2];
      const [bx, bz] = path[path.length - 1];
      const ang = Math.atan2(py(bz) - py(az), px(bx) - px(ax));
      g.setLineDash([]);
      g.fillStyle = colour;
      g.beginPath();
      g.moveTo(px(bx), py(bz));
      g.lineTo(px(bx) - 7 * Math.cos(ang - 0.4), py(bz) - 7 * Math.sin(ang - 0.4));
      g.lineTo(px(bx) - 7 * Math.cos(ang + 0.4), py(bz) - 7 * Math.sin(ang + 0.4));
      g.closePath();
      g.fill();
      g.setLineDash(upcoming ? [4, 3] : []);
    });
    g.restore();
  };

  const drawDancers = (count: number) => {
    const r = Math.max(6, Math.min(11, scale * 0.3));
    const focus = view?.focus() ?? null;
    positionsAt(show, count).forEach(([x, z], i) => {
      const dancer = show.dancers[i];
      if (focus && focus.dancer !== i && focus.mode === 'isolate') return;
      g.globalAlpha = focus && focus.dancer !== i ? 0.3 : 1;
      g.fillStyle = dancer?.color ?? '#ccc';
      g.beginPath();
      g.arc(px(x), py(z), r, 0, Math.PI * 2);
      g.fill();
      g.strokeStyle = '#fff';
      g.lineWidth = 1.5;
      g.stroke();
      g.fillStyle = '#fff';
      g.font = `700 ${Math.round(r * 1.15)}px system-ui, sans-serif`;
      g.textAlign = 'center';
      g.textBaseline = 'middle';
      g.fillText(String(dancer?.id ?? i + 1), px(x), py(z) + 0.5);
    });
    g.globalAlpha = 1;
  };

  let shown = Number.NaN;
  let shownStill = '';
  let shownCaption = '';
  let shownView = '';
  return {
    update(count) {
      // Between transitions nothing on the map moves: draw it again only when the formation or the
      // previewed transition changes. While travelling, an eighth of a count (a few centimetres) is
      // as fine as the dots can show; redrawing more often only costs.
      const moving = transitionAt(show, count);
      const f0 = view?.focus();
      const viewKey = `${view?.mirrored() ?? false}:${f0 ? `${f0.mode}${f0.dancer}` : ''}`;
      const still = moving
        ? ''
        : `${formationAt(show, count)?.start_count}:${currentOrNextTransition(show, count)?.start_count}:${viewKey}`;
      if (moving ? Math.abs(count - shown) < 0.125 && viewKey === shownView : still === shownStill) return;
      shownView = viewKey;
      shown = count;
      shownStill = still;
      drawFloor();
      drawPaths(count);
      drawDancers(count);
      const f = formationAt(show, count);
      const text = f ? formationCaption(f.name, f.shape) : '';
      if (text !== shownCaption) {
        shownCaption = text;
        caption.textContent = text;
      }
    },
  };
}
