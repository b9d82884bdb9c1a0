// The studio's formation editor: the formation held at the current count seen from above, its
// dancers draggable (snapped to a 0.25 m grid), the clearance to the nearest dancer shown while
// dragging (red under two body radii, amber under the stage's spacing).
import type { Show, XZ } from './show';
import { formationAt } from './formation';
import { clearance, snap } from './editState';
import { t, tf } from './i18n';

export interface EditMap {
  /** Draw the formation held at `count` (again only when it or the dragged dancer changed). */
  update(count: number, force?: boolean): void;
  /** Stage metres of a point of the page (for tests). */
  pageToStage(clientX: number, clientY: number): XZ;
  /** The page point of stage metres (for tests). */
  stageToPage(x: number, z: number): [number, number];
}

export function createEditMap(
  canvas: HTMLCanvasElement,
  readout: HTMLElement,
  show: Show,
  onDrop: (start: number, shape: string | undefined, dancer: number, x: number, z: number) => void,
  onPick: (dancer: number) => void = () => {},
): EditMap {
  const g = canvas.getContext('2d')!;
  const cssW = canvas.clientWidth || 320;
  const cssH = canvas.clientHeight || 260;
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  canvas.width = Math.round(cssW * dpr);
  canvas.height = Math.round(cssH * dpr);
  g.scale(dpr, dpr);
  const margin = 12;
  const radiusM = show.stage.body_radius_m ?? 0.3;
  const spacingM = show.stage.min_spacing_m ?? 1.2;
  const geometry = () => {
    const w = show.stage.width_m;
    const d = show.stage.depth_m;
    const scale = Math.min((cssW - 2 * margin) / w, (cssH - 2 * margin - 14) / d);
    return { w, d, scale, ox: cssW / 2, oy: margin + (d / 2) * scale };
  };
  const px = (x: number) => geometry().ox + x * geometry().scale;
  const py = (z: number) => geometry().oy + z * geometry().scale;

  let shownKey = '';
  let count = 0;
  let drag: { dancer: number; p: XZ; start: number; shape?: string } | null = null;

  const places = (): XZ[] => formationAt(show, count)?.positions.map((p) => [p[0], p[1]] as XZ) ?? [];

  const draw = () => {
    const { w, d, scale } = geometry();
    g.clearRect(0, 0, cssW, cssH);
    g.fillStyle = '#2c2925';
    g.fillRect(px(-w / 2), py(-d / 2), w * scale, d * scale);
    // The 0.25 m snap grid, every metre stronger.
    for (let x = -w / 2; x <= w / 2 + 1e-9; x += 0.25) {
      g.strokeStyle = Math.abs(x - Math.round(x)) < 1e-6 ? 'rgba(255,255,255,0.16)' : 'rgba(255,255,255,0.05)';
      g.beginPath();
      g.moveTo(px(x), py(-d / 2));
      g.lineTo(px(x), py(d / 2));
      g.stroke();
    }
    for (let z = -d / 2; z <= d / 2 + 1e-9; z += 0.25) {
      g.strokeStyle = Math.abs(z - Math.round(z)) < 1e-6 ? 'rgba(255,255,255,0.16)' : 'rgba(255,255,255,0.05)';
      g.beginPath();
      g.moveTo(px(-w / 2), py(z));
      g.lineTo(px(w / 2), py(z));
      g.stroke();
    }
    g.fillStyle = '#d8b25a';
    g.font = '600 10px system-ui, sans-serif';
    g.textAlign = 'center';
    g.fillText(t('audienceLabel'), px(0), py(d / 2) + 12);
    const pos = places();
    const f = formationAt(show, count);
    pos.forEach((p, i) => {
      const at = drag && drag.dancer === i ? drag.p : p;
      const dancer = show.dancers[i];
      const pinned = f?.pin !== undefined;
      g.beginPath();
      g.arc(px(at[0]), py(at[1]), Math.max(7, radiusM * scale), 0, Math.PI * 2);
      g.fillStyle = dancer?.color ?? '#ccc';
      g.fill();
      g.lineWidth = pinned ? 2.5 : 1.5;
      g.strokeStyle = '#fff';
      g.stroke();
      g.fillStyle = '#fff';
      g.font = '700 11px system-ui, sans-serif';
      g.textBaseline = 'middle';
      g.fillText(String(dancer?.id ?? i + 1), px(at[0]), py(at[1]) + 0.5);
    });
    if (drag) {
      const c = clearance(pos, drag.dancer, drag.p);
      const colour = c.distance < 2 * radiusM ? '#ff4d4d' : c.distance < spacingM ? '#ffb347' : '#7ddc7d';
      g.strokeStyle = colour;
      g.setLineDash([3, 3]);
      g.beginPath();
      g.arc(px(drag.p[0]), py(drag.p[1]), spacingM * scale, 0, Math.PI * 2);
      g.stroke();
      g.setLineDash([]);
      readout.textContent =
        `dancer ${drag.dancer + 1} at (${drag.p[0].toFixed(2)}, ${drag.p[1].toFixed(2)}) m · ` +
        (c.other >= 0 ? `${c.distance.toFixed(2)} m to dancer ${c.other + 1}` : '');
      readout.style.color = colour;
    }
  };

  const pageToStage = (clientX: number, clientY: number): XZ => {
    const box = canvas.getBoundingClientRect();
    const { ox, oy, scale } = geometry();
    return [(clientX - box.left - ox) / scale, (clientY - box.top - oy) / scale];
  };
  const stageToPage = (x: number, z: number): [number, number] => {
    const box = canvas.getBoundingClientRect();
    return [box.left + px(x), box.top + py(z)];
  };

  canvas.addEventListener('pointerdown', (e) => {
    const [x, z] = pageToStage(e.clientX, e.clientY);
    const pos = places();
    const f = formationAt(show, count);
    if (!f) return;
    const hit = clearance(pos, -1, [x, z]);
    if (hit.other < 0 || hit.distance > Math.max(0.45, 10 / geometry().scale)) return;
    drag = { dancer: hit.other, p: pos[hit.other], start: f.start_count, shape: f.name };
    onPick(hit.other + 1);
    canvas.setPointerCapture(e.pointerId);
    draw();
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const { w, d } = geometry();
    const [x, z] = pageToStage(e.clientX, e.clientY);
    const limX = w / 2 - radiusM;
    const limZ = d / 2 - radiusM;
    drag.p = [Math.min(Math.max(snap(x), -limX), limX), Math.min(Math.max(snap(z), -limZ), limZ)];
    draw();
  });
  canvas.addEventListener('pointerup', () => {
    if (!drag) return;
    const done = drag;
    drag = null;
    const [x0, z0] = places()[done.dancer] ?? done.p;
    // A click without a move only picks the dancer (for the move, featured and name tools).
    if (Math.hypot(done.p[0] - x0, done.p[1] - z0) < 1e-9) return draw();
    onDrop(done.start, done.shape, done.dancer + 1, done.p[0], done.p[1]);
  });

  return {
    update(c, force = false) {
      count = c;
      const f = formationAt(show, c);
      const key = `${f?.start_count}:${JSON.stringify(f?.positions)}`;
      if (!force && !drag && key === shownKey) return;
      shownKey = key;
      if (!drag) {
        const pin = f?.pin ? tf('pinnedBy', { p: f.pin }) : '';
        readout.textContent = f ? tf('formationFrom', { f: f.name ?? f.shape, c: f.start_count }) + pin : '';
      }
      if (!drag) readout.style.color = '';
      draw();
    },
    pageToStage,
    stageToPage,
  };
}
