import * as THREE from 'three';
// show.html: the stage with dancers and beams, the music in sync, timeline, count and formation map.
import { GLTFLoader, type GLTF } from 'three/addons/loaders/GLTFLoader.js';
import './style.css';
import { readEmbedded, type EmbeddedShow, type Show } from './show';
import { createTheatre, addHouseLights, addStageDressing } from './stage';
import { createTroupe, simplifyBodies } from './dancers';
import { dressDancers, readCharacters, type Wardrobe } from './characters';
import { createRig, prepareSpots } from './lights';
import { createCameraRig } from './cameras';
import { AudioClock, FreeClock, type ShowClock } from './clock';
import { createTimeline } from './timeline';
import { createCountDisplay } from './countDisplay';
import { createFormationMap } from './formationMap';
import { createControls } from './controls';
import { countAt, chorusOrLast, seekByEight } from './music';
import { positionsAt } from './formation';
import { isSoftwareRenderer, parseQuality, rendererName } from './quality';
import { benchOptions, hideForBreakdown, runBench, type BenchResult } from './bench';
import { createRenderApi, placeTurntable, renderOptions, type RenderApi } from './render';
import { startStudio, studioToken } from './editMode';
import { createRehearsal, type Rehearsal } from './rehearsalPanel';
import { dancerCall } from './rehearsal';
import { detectLang, setLang, t, translatePage } from './i18n';

declare global {
  interface Window {
    __gunbuViewer?: { ready: boolean; time(): number; clock: ShowClock; show: Show; rehearsal: Rehearsal };
    __gunbuBench?: BenchResult;
    __gunbuRender?: RenderApi;
    /** worn: per dancer the VRM version and hips scale of the avatar, or null (the mannequin). */
    __gunbuCharacters?: { worn: ({ version: string; scale: number } | null)[]; probe: Wardrobe['probe'] };
  }
}

const $ = (id: string) => document.getElementById(id)!;

function fail(message: string): void {
  $('loading').classList.add('hidden');
  const box = $('error');
  box.textContent = message;
  box.classList.remove('hidden');
}

/** The audio clock when the embedded sound can be played here, else a clock of its own. */
async function openClock(show: Show, audio: Blob | null, bench: boolean): Promise<ShowClock> {
  const note = $('sound-note');
  if (audio && !bench) {
    const element = $('player') as HTMLAudioElement;
    element.src = URL.createObjectURL(audio);
    const playable = await new Promise<boolean>((resolve) => {
      element.addEventListener('loadedmetadata', () => resolve(true), { once: true });
      element.addEventListener('error', () => resolve(false), { once: true });
      setTimeout(() => resolve(element.readyState >= 1), 5000);
    });
    if (playable) return new AudioClock(element, show.duration_s, show.audio?.offset_s ?? 0);
    note.textContent = t('noSound');
  } else if (!bench) {
    note.textContent = t('noAudio');
  }
  if (!bench) note.classList.remove('hidden');
  return new FreeClock(show.duration_s);
}

/** What the page holds (show.json, scene.glb, the sound) with the options of its URL. */
interface Page extends EmbeddedShow {
  bench: ReturnType<typeof benchOptions>;
  render: ReturnType<typeof renderOptions>;
}

/** The show read from the page, with the page's options; null (the error shown) when unreadable. */
function readPage(): Page | null {
  setLang(detectLang(location.search, document.documentElement.dataset.gunbuLang ?? null, navigator.languages ?? [navigator.language]));
  translatePage(document);
  let embedded;
  try {
    embedded = readEmbedded(document);
  } catch (e) {
    fail((e as Error).message);
    return null;
  }
  const { show } = embedded;
  const bench = benchOptions(location.search);
  const render = renderOptions(location.search);
  document.body.classList.toggle('bench', bench !== null);
  document.body.classList.toggle('render', render !== null);
  const title = show.song.title || show.song.source || 'Gunbu show';
  document.title = `${title} — Gunbu`;
  $('title').textContent = title;
  $('subtitle').textContent = `${show.dancers.length} ${t('dancers')} · ${Math.round(show.song.tempo_bpm ?? show.music.tempo_bpm)} bpm`;
  return { ...embedded, bench, render };
}

type Theatre = ReturnType<typeof createTheatre>;

/** The 3D scene: the theatre, scene.glb's stage, dancers (dressed as the page's characters say) and
 * lights; null (the error shown) when scene.glb or a character cannot be read. */
async function buildScene(page: Page, theatre: Theatre) {
  const { show, glb, bench } = page;
  const { renderer, scene } = theatre;
  const quality = parseQuality(location.search, isSoftwareRenderer(rendererName(renderer.getContext())));
  if (bench?.hide.has('beams')) quality.beams = false;
  document.body.dataset.quality = quality.level;
  // Tone mapping costs a few instructions on every pixel of every pass; the low level does without.
  if (quality.level === 'low') renderer.toneMapping = THREE.NoToneMapping;
  addHouseLights(scene);

  let gltf: GLTF | null = null;
  if (glb) {
    try {
      gltf = await new GLTFLoader().parseAsync(glb, '');
      scene.add(gltf.scene);
    } catch (e) {
      fail(`scene.glb could not be read: ${(e as Error).message}`);
      return null;
    }
  }
  if (gltf) prepareSpots(gltf.scene, show, quality);
  const pools = addStageDressing(scene, show, gltf?.scene.getObjectByName('stage') ?? null, quality);
  if (gltf && quality.level === 'low') {
    await simplifyBodies(gltf.scene, show, quality.lodKeep);
  }
  let wardrobe: Wardrobe | null = null;
  const characters = readCharacters(document);
  if (gltf && characters) {
    try {
      wardrobe = await dressDancers(scene, show.dancers.map((d) => gltf!.scene.getObjectByName(d.node)), characters);
    } catch (e) {
      fail(`A character could not be loaded: ${(e as Error).message}`);
      return null;
    }
    window.__gunbuCharacters = {
      worn: wardrobe.dressed.map((d) => (d ? { version: d.version, scale: d.scale } : null)),
      probe: wardrobe.probe,
    };
  }
  const troupe = createTroupe(scene, show, gltf, quality, wardrobe);
  const rig = createRig(scene, show, gltf?.scene ?? null, quality, troupe.dancers, pools);
  return { gltf, troupe, rig };
}

type Built = NonNullable<Awaited<ReturnType<typeof buildScene>>>;
type Cameras = ReturnType<typeof createCameraRig>;

/** A video: no page furniture, no clock of its own; the renderer outside steps the show time. */
async function startRender(page: Page, theatre: Theatre, built: Built, cameras: Cameras): Promise<void> {
  const { show } = page;
  const render = page.render!;
  const { renderer, scene, camera } = theatre;
  const { troupe, rig } = built;
  if (render.camera !== 'orbit') cameras.set(render.camera, render.follow);
  const draw = (tS: number, dtS: number, drawIt: boolean) => {
    troupe.setTime(tS, () => positionsAt(show, countAt(show.music.counts_s, tS)));
    if (render.camera === 'orbit') placeTurntable(camera, show, tS);
    else cameras.update(dtS);
    if (!drawIt) return;
    rig.update(renderer, tS, render.camera === 'top' ? 0 : 1);
    troupe.chooseDetail(camera);
    renderer.render(scene, camera);
  };
  window.__gunbuRender = await createRenderApi(render, show.duration_s, renderer.domElement, draw);
  $('loading').classList.add('hidden');
}

/** The player: the clock (the sound's when it plays), timeline, count, controls, rehearsal aids,
 * formation map, the studio's edit mode when opened by `gunbu studio`, or the frame-rate bench. */
async function startPlayer(page: Page, theatre: Theatre, built: Built, cameras: Cameras): Promise<void> {
  const { show, audio, bench } = page;
  const { renderer, scene, camera } = theatre;
  const { gltf, troupe, rig } = built;
  const clock = await openClock(show, audio, bench !== null);
  let timeline = createTimeline($('timeline'), show, (t) => clock.seek(t));
  const countDisplay = createCountDisplay($('count'), show);
  const controls = createControls({
    clock,
    cameras,
    nDancers: show.dancers.length,
    names: show.dancers.map(dancerCall),
    seekByEight: (t, dir) => seekByEight(show.music, t, dir),
  });

  const rehearsal = createRehearsal({ show, clock, scene, camera, canvas: renderer.domElement, dancers: troupe.dancers });
  const mapView = { mirrored: () => rehearsal.state.mirrored, focus: () => rehearsal.state.focus };
  let formationMap = createFormationMap($('map') as HTMLCanvasElement, $('map-caption'), show, mapView);
  if (bench) hideForBreakdown(bench.hide, scene, gltf?.scene ?? null, show, troupe.dancers);
  let lastMs = performance.now();
  let tS = 0;
  const frame = (nowMs: number) => {
    const dtS = Math.min(Math.max((nowMs - lastMs) / 1000, 0), 0.1);
    lastMs = nowMs;
    tS = clock.time();
    // The recording may ring on past the last count (a reverb tail): the show, and the sound, end there.
    if (clock.playing && tS >= clock.durationS - 1e-3) clock.pause();
    const count = countAt(show.music.counts_s, tS);
    troupe.setTime(tS, () => positionsAt(show, count));
    // Seen from straight above, beams would only veil the floor: the pools show where they land.
    rig.update(renderer, tS, cameras.mode === 'top' ? 0 : 1);
    cameras.update(dtS);
    troupe.chooseDetail(camera);
    renderer.render(scene, camera);
    countDisplay.update(tS);
    timeline.update(tS);
    formationMap.update(count);
    controls.update(tS);
    rehearsal.update(tS, count);
  };

  window.__gunbuViewer = { ready: true, time: () => tS, clock, show, rehearsal };
  // Opened by `gunbu studio` (http on 127.0.0.1 with the run's token): the edit mode.
  const token = studioToken(location);
  if (token && !bench) {
    const refresh = () => {
      timeline = createTimeline($('timeline'), show, (t) => clock.seek(t));
      formationMap = createFormationMap($('map') as HTMLCanvasElement, $('map-caption'), show, mapView);
    };
    startStudio({ show, time: () => clock.time(), seek: (t) => clock.seek(t), refresh }, token).catch((e: unknown) =>
      fail(`The studio stopped: ${(e as Error).message ?? String(e)}`),
    );
  }
  $('loading').classList.add('hidden');
  if (bench) {
    clock.seek(chorusOrLast(show.music.sections)?.start_s ?? 0);
    await clock.play();
    const result = await runBench(bench, frame);
    window.__gunbuBench = result;
    console.log(`gunbu-bench ${JSON.stringify(result)}`);
    renderer.setAnimationLoop(frame);
    return;
  }
  frame(performance.now());
  renderer.setAnimationLoop(frame);
}

async function init(): Promise<void> {
  const page = readPage();
  if (!page) return;
  const { show, bench, render } = page;
  const stageEl = $('stage');
  const theatre = createTheatre(stageEl, bench !== null || render !== null);
  const built = await buildScene(page, theatre);
  if (!built) return;
  const { renderer, camera } = theatre;
  const resize = () => {
    const w = render ? render.width : bench ? bench.width : stageEl.clientWidth;
    const h = render ? render.height : bench ? bench.height : stageEl.clientHeight;
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
  };
  resize();
  window.addEventListener('resize', resize);

  const cameras = createCameraRig(
    camera,
    renderer.domElement,
    show,
    built.troupe.dancers,
    built.gltf?.scene.getObjectByName('camera_sections') ?? null,
  );
  // The audience and top views are framed for the window's shape: frame them again when it changes.
  window.addEventListener('resize', () => {
    if (cameras.mode === 'audience' || cameras.mode === 'behind' || cameras.mode === 'top') cameras.set(cameras.mode);
  });
  if (render) await startRender(page, theatre, built, cameras);
  else await startPlayer(page, theatre, built, cameras);
}

init().catch((e: unknown) => fail(`The viewer stopped: ${(e as Error).message ?? String(e)}`));
