// Render mode (show.html?render=1, used by `gunbu render`): the page draws no frame on its own;
// the renderer outside calls window.__gunbuRender.frames(first, count) and gets each frame of the
// show clock first/fps, (first+1)/fps, … drawn at the asked size with the asked camera. Stepping the
// clock instead of capturing real time means no frame is ever dropped.
//   ?render=1&width=1280&height=720&fps=30&camera=audience|top|orbit|follow:N&capture=h264|jpeg
// capture=h264 encodes the frames in the page with WebCodecs (H.264, Annex B) when the browser has
// an encoder, and hands out the encoded stream; otherwise, or with capture=jpeg, one JPEG a frame.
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
  /** H.264 in the page when the browser can (else JPEG), or JPEG frames. */
  capture: Capture;
}

export type Capture = 'h264' | 'jpeg';

export interface RenderApi {
  /** Frames in the whole show at this fps. */
  total: number;
  fps: number;
  /** What frames() hands out: H.264 (capture=h264 and the browser has an encoder) or JPEG. */
  capture: Capture;
  /**
   * Frames first … first+count−1, base64 without the data: prefix. JPEG: one image a frame; frames
   * skipped since the last call are posed without drawing, so the follow camera and spring bones
   * move on as if every frame had been drawn (`gunbu render` splits the frames among several
   * pages). H.264: the calls must follow on (first = the last call's first+count) and return the
   * stream's chunks encoded so far, in order, one a frame; finish() gives the rest.
   */
  frames(first: number, count: number): Promise<string[]>;
  /** H.264: flush the encoder and return the last chunks (JPEG: nothing). */
  finish(): Promise<string[]>;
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
    capture: q.get('capture') === 'h264' ? 'h264' : 'jpeg',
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

/** Bits a second of the H.264 stream: 0.12 bit a pixel, 3.3 Mbit/s at 720p30 (the show is mostly dark). */
export function videoBitrate(width: number, height: number, fps: number): number {
  return Math.max(1_000_000, Math.round(0.12 * width * height * fps));
}

type Draw = (tS: number, dtS: number, render: boolean) => void;

/** The browser's H.264 encoder for this size (High, else Constrained Baseline profile), if any. */
async function h264Config(options: RenderOptions): Promise<VideoEncoderConfig | null> {
  if (typeof VideoEncoder === 'undefined') return null;
  for (const codec of ['avc1.640028', 'avc1.42e028']) {
    const config: VideoEncoderConfig = {
      codec,
      width: options.width,
      height: options.height,
      framerate: options.fps,
      bitrate: videoBitrate(options.width, options.height, options.fps),
      bitrateMode: 'variable',
      latencyMode: 'quality',
      avc: { format: 'annexb' },
    };
    try {
      if ((await VideoEncoder.isConfigSupported(config)).supported) return config;
    } catch {
      // an encoder that refuses the question has none to offer
    }
  }
  return null;
}

/**
 * The render API over `draw(tS, dtS, render)`, which poses one frame and, when `render`, draws it
 * onto `canvas`. The canvas is taken out of the page: nothing composites it, the frames are only
 * read back.
 */
export async function createRenderApi(
  options: RenderOptions,
  durationS: number,
  canvas: HTMLCanvasElement,
  draw: Draw,
): Promise<RenderApi> {
  canvas.remove();
  const total = frameCount(durationS, options.fps);
  const config = options.capture === 'h264' ? await h264Config(options) : null;
  return config ? h264Api(options, total, canvas, draw, config) : jpegApi(options, total, canvas, draw);
}

/** Pose the frames skipped from `next` to `first` (cheap: no drawing) when going forward a little way. */
function catchUp(draw: Draw, fps: number, next: number, first: number): number {
  if (first < next || first - next > 10 * fps) return first;
  for (let i = next; i < first; i++) draw(i * (1 / fps), 1 / fps, false);
  return first;
}

function jpegApi(options: RenderOptions, total: number, canvas: HTMLCanvasElement, draw: Draw): RenderApi {
  const grab = (): Promise<Blob> =>
    new Promise((resolve, reject) => {
      // toBlob copies the drawing buffer now, in this task, before the browser may clear it.
      canvas.toBlob((b) => (b ? resolve(b) : reject(new Error('the canvas gave no frame'))), 'image/jpeg', options.jpegQuality);
    });
  let next = 0;
  return {
    total,
    fps: options.fps,
    capture: 'jpeg',
    async frames(first, count) {
      const dtS = 1 / options.fps;
      next = catchUp(draw, options.fps, next, first);
      const out: Promise<string>[] = [];
      for (let i = first; i < Math.min(first + count, total); i++) {
        draw(i * dtS, dtS, true);
        out.push(grab().then(blobToBase64));
        next = i + 1;
      }
      return Promise.all(out);
    },
    finish: async () => [],
  };
}

/**
 * H.264 encoded in the page: the frames never leave the browser as pictures (a JPEG encode here, a
 * decode and an x264 encode in ffmpeg cost more CPU than the drawing), only as a stream ffmpeg
 * copies into the MP4. A keyframe every two seconds; no B-frames, so chunks come in frame order.
 */
function h264Api(
  options: RenderOptions,
  total: number,
  canvas: HTMLCanvasElement,
  draw: Draw,
  config: VideoEncoderConfig,
): RenderApi {
  let chunks: Promise<string>[] = [];
  let failure: Error | null = null;
  const encoder = new VideoEncoder({
    output: (chunk) => {
      const data = new Uint8Array(chunk.byteLength);
      chunk.copyTo(data);
      chunks.push(blobToBase64(new Blob([data])));
    },
    error: (e) => {
      failure = e instanceof Error ? e : new Error(String(e));
    },
  });
  encoder.configure(config);
  const usPerFrame = 1e6 / options.fps;
  let next: number | null = null;
  let start = 0;
  const take = async () => {
    if (failure) throw failure;
    const out = Promise.all(chunks);
    chunks = [];
    return out;
  };
  return {
    total,
    fps: options.fps,
    capture: 'h264',
    async frames(first, count) {
      if (next === null) start = next = catchUp(draw, options.fps, 0, first);
      if (first !== next) throw new Error(`H.264 frames must follow on: asked ${first}, next is ${next}`);
      for (let i = first; i < Math.min(first + count, total); i++) {
        draw(i * (1 / options.fps), 1 / options.fps, true);
        const frame = new VideoFrame(canvas, { timestamp: Math.round((i - start) * usPerFrame), duration: Math.round(usPerFrame) });
        encoder.encode(frame, { keyFrame: (i - start) % (2 * options.fps) === 0 });
        frame.close();
        next = i + 1;
        while (encoder.encodeQueueSize > 2 && !failure) await new Promise((r) => setTimeout(r, 1));
      }
      return take();
    },
    async finish() {
      await encoder.flush();
      encoder.close();
      return take();
    },
  };
}
