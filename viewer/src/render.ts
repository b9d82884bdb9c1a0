// Render mode (show.html?render=1, used by `gunbu render`): the page draws no frame on its own;
// the renderer outside calls window.__gunbuRender.frames(first, count) and gets each frame of the
// show clock first/fps, (first+1)/fps, … as a JPEG (base64), drawn at the asked size with the asked
// camera. Stepping the clock instead of capturing real time means no frame is ever dropped.
//   ?render=1&width=1280&height=720&fps=30&camera=audience|top|orbit|follow:N
import * as THREE from 'three';
import type { Show } from './show';
import type { CameraMode } from './cameras';

export interface RenderOptions {
  width: number;
  height: number;
  fps: number;
  camera: CameraMode;
  /** The followed dancer, 0-based (follow:N names dancer N, 1-based). */
  follow: number;
  /** JPEG quality of the frames handed out, 0–1. */
  jpegQuality: number;
}

export interface RenderApi {
  /** Frames in the whole show at this fps. */
  total: number;
  fps: number;
  /**
   * JPEG frames first … first+count−1, base64 without the data: prefix. Frames skipped since the
   * last call are posed without drawing, so the follow camera and spring bones move on as if every
   * frame had been drawn (`gunbu render` splits the frames among several pages).
   */
  frames(first: number, count: number): Promise<string[]>;
}

const clampInt = (text: string | null, lo: number, hi: number, fallback: number) => {
  const n = Math.round(Number(text));
  return Number.isFinite(n) && n >= lo && n <= hi ? n : fallback;
};

export function renderOptions(search: string): RenderOptions | null {
  const q = new URLSearchParams(search);
  if (q.get('render') !== '1') return null;
  const [mode, n] = (q.get('camera') ?? 'audience').split(':');
  const camera: CameraMode = mode === 'top' || mode === 'orbit' || mode === 'follow' ? mode : 'audience';
  return {
    width: clampInt(q.get('width'), 16, 7680, 1280),
    height: clampInt(q.get('height'), 16, 4320, 720),
    fps: clampInt(q.get('fps'), 1, 120, 30),
    camera,
    follow: camera === 'follow' ? clampInt(n ?? '1', 1, 999, 1) - 1 : 0,
    jpegQuality: Math.min(Math.max(Number(q.get('jpeg') ?? 0.9) || 0.9, 0.3), 1),
  };
}

/** Frames of a show of durationS seconds at fps: the last one at or just before the end. */
export function frameCount(durationS: number, fps: number): number {
  return Math.max(1, Math.round(durationS * fps));
}

/** The orbit of a video: once round the stage in 40 s, from a little above the audience's eye line. */
export function placeTurntable(camera: THREE.PerspectiveCamera, show: Show, tS: number): void {
  const radius = Math.max(show.stage.width_m, show.stage.depth_m) * 0.75 + 6;
  const angle = (2 * Math.PI * tS) / 40;
  camera.position.set(radius * Math.sin(angle), 4.2, radius * Math.cos(angle));
  camera.lookAt(0, 0.8, 0);
}

function blobToBase64(blob: Blob): Promise<string> {
  return new Promise((resolve, reject) => {
    const reader = new FileReader();
    reader.onload = () => resolve(String(reader.result).replace(/^data:[^,]*,/, ''));
    reader.onerror = () => reject(reader.error ?? new Error('the frame could not be read'));
    reader.readAsDataURL(blob);
  });
}

/**
 * The render API over `draw(tS, dtS, render)`, which poses one frame and, when `render`, draws it
 * onto `canvas`.
 */
export function createRenderApi(
  options: RenderOptions,
  durationS: number,
  canvas: HTMLCanvasElement,
  draw: (tS: number, dtS: number, render: boolean) => void,
): RenderApi {
  const total = frameCount(durationS, options.fps);
  const grab = (): Promise<Blob> =>
    new Promise((resolve, reject) => {
      // toBlob copies the drawing buffer now, in this task, before the browser may clear it.
      canvas.toBlob((b) => (b ? resolve(b) : reject(new Error('the canvas gave no frame'))), 'image/jpeg', options.jpegQuality);
    });
  let next = 0;
  return {
    total,
    fps: options.fps,
    async frames(first, count) {
      const dtS = 1 / options.fps;
      // Pose the skipped frames (cheap: no drawing) only when going forward a little way.
      if (first < next || first - next > 10 * options.fps) next = first;
      for (; next < first; next++) draw(next * dtS, dtS, false);
      const out: Promise<string>[] = [];
      for (let i = first; i < Math.min(first + count, total); i++) {
        draw(i * dtS, dtS, true);
        out.push(grab().then(blobToBase64));
        next = i + 1;
      }
      return Promise.all(out);
    },
  };
}
