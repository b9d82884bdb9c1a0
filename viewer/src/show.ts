// The gunbu.show/1 document (docs/SHOW_FORMAT.md) as the viewer reads it, and the loading of the
// three embedded script elements. Every key of src/gunbu/schemas/show.schema.json is typed here
// (tests/unit/schema.test.ts checks both ways); keys the viewer can do without are optional.

export interface Eight { start_count: number; start_s: number }
export interface Section { label: string; start_s: number; end_s: number; start_count: number; end_count: number }
export interface Accent { t_s: number; count: number; kinds: string[]; strength: number }
export interface Repetition { unit_counts: number; part: string; occurrences: number[]; hits?: number[] }

export interface Music {
  format?: string;
  title?: string;
  source?: string;
  duration_s: number;
  tempo_bpm: number;
  counts_s: number[];
  downbeats_s?: number[];
  eights: Eight[];
  sections: Section[];
  accents: Accent[];
  repetitions?: Repetition[];
  intensity?: number[];
  drive?: number;
}

export interface Dancer { id: number; label: string; color: string; node: string; bvh?: string; name?: string }
export type XZ = [number, number];
export interface Formation {
  start_count: number;
  end_count: number;
  shape: string;
  name?: string;
  positions: XZ[];
  /** Dancer ids stepping out of the group, which frames them. */
  featured?: number[];
  /** The edits pin that placed this formation. */
  pin?: string;
}
export interface Transition {
  start_count: number;
  end_count: number;
  travel_move?: string;
  /** travel_move as dancers read it ("slide · Krump routine 9, eight 2 · 4 counts"). */
  travel_label?: string;
  travel_kind?: "walk" | "step_touch" | "slide" | "jump";
  crossings?: number;
  total_distance_m?: number;
  longest_distance_m?: number;
  min_clearance_m?: number;
  fix?: string;
  /** Sampled evenly in time over the whole transition (a waiting dancer repeats a point). */
  paths?: XZ[][];
  /** Each dancer's own departure and arrival count (a staggered or sequential transition). */
  departure_counts?: number[];
  arrival_counts?: number[];
}
/** label: the move's name as dancers read it, in the show's language (shows before it: absent). */
export interface Move { dancer: number; move: string; label?: string; start_count: number; end_count: number; role: string; reason: string; level?: 'low' | 'floor'; pin?: string }
/** What one of the user's pins (gunbu.edits/1) decided; only in a show planned with edits. */
export interface Pin { pin: string; kind: string; start_count: number; end_count: number; dancers: number[]; what: string }
export interface LightCue { t_s: number; color: string; intensity: number; pan_deg?: number; tilt_deg?: number; effect?: string }
export interface Light { id: number; node: string; position: [number, number, number]; beam_angle_deg?: number; cues: LightCue[] }

export interface Show {
  format: string;
  generator?: string;
  seed?: number;
  fps: number;
  n_frames?: number;
  duration_s: number;
  song: { title: string; source?: string; duration_s?: number; tempo_bpm?: number };
  music: Music;
  stage: { width_m: number; depth_m: number; min_spacing_m?: number; body_radius_m?: number };
  dancers: Dancer[];
  formations: Formation[];
  transitions: Transition[];
  moves?: Move[];
  lights: Light[];
  audio: { file: string; offset_s: number } | null;
  files?: Record<string, string>;
  /** What shaped the show beyond the plan; the studio's server re-plans with it (the page does not read it). */
  options?: { library: string; moves_dir: string | null; style: string; genres: string[]; exports: string[]; lang: string };
  pins?: Pin[];
}

export interface EmbeddedShow {
  show: Show;
  glb: ArrayBuffer | null;
  audio: Blob | null;
}

const BASE64 = /^[A-Za-z0-9+/=\s]*$/;

/** Bytes of a base64 text; null when empty or still an unfilled template placeholder. */
export function decodeBase64(text: string): Uint8Array<ArrayBuffer> | null {
  const clean = text.trim();
  if (clean === '' || !BASE64.test(clean)) return null;
  const binary = atob(clean.replace(/\s+/g, ''));
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

/** Parse and check the show.json text; throws an Error whose message a person can act on. */
export function parseShow(text: string): Show {
  let doc: unknown;
  try {
    doc = JSON.parse(text);
  } catch {
    throw new Error('this page holds no show: open the show.html that `gunbu generate` wrote');
  }
  const show = doc as Show;
  if (!show || typeof show !== 'object' || show.format !== 'gunbu.show/1') {
    throw new Error(`not a gunbu.show/1 document (format is ${JSON.stringify((show as Show)?.format)})`);
  }
  if (!show.music || !Array.isArray(show.music.counts_s)) throw new Error('show.json has no music.counts_s');
  show.dancers ??= [];
  show.formations ??= [];
  show.transitions ??= [];
  show.lights ??= [];
  show.music.eights ??= [];
  show.music.sections ??= [];
  show.music.accents ??= [];
  for (const light of show.lights) light.cues = [...(light.cues ?? [])].sort((a, b) => a.t_s - b.t_s);
  return show;
}

/** Read the show, scene and audio that the exporter put into the page's script elements. */
export function readEmbedded(doc: Document): EmbeddedShow {
  const text = (id: string) => doc.getElementById(id)?.textContent ?? '';
  const show = parseShow(text('gunbu-show'));
  const glbBytes = decodeBase64(text('gunbu-glb'));
  const audioElement = doc.getElementById('gunbu-audio');
  const audioBytes = decodeBase64(text('gunbu-audio'));
  const mime = audioElement?.getAttribute('data-mime') ?? '';
  const audio = audioBytes && /^audio\/[\w.+-]+$/.test(mime) ? new Blob([audioBytes], { type: mime }) : null;
  return { show, glb: glbBytes ? glbBytes.buffer : null, audio };
}
