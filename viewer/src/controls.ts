// Transport and view controls: play/pause, seek bar, rehearsal speed, camera presets, help, and
// the keyboard shortcuts listed in the help overlay (index.html).
import type { ShowClock } from './clock';
import type { CameraMode, CameraRig } from './cameras';
import { slowerSpeed } from './rehearsal';

export interface ControlsOptions {
  clock: ShowClock;
  cameras: CameraRig;
  nDancers: number;
  /** What each dancer is called in the follow list ("1 Aki"), else "dancer N". */
  names?: string[];
  seekByEight: (tS: number, direction: 1 | -1) => number;
}

export interface Controls {
  update(tS: number): void;
}

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

export function formatTime(tS: number): string {
  const t = Math.max(tS, 0);
  const m = Math.floor(t / 60);
  const s = t - m * 60;
  return `${m}:${s.toFixed(1).padStart(4, '0')}`;
}

export function createControls({ clock, cameras, nDancers, names, seekByEight }: ControlsOptions): Controls {
  const play = $<HTMLButtonElement>('play');
  const seek = $<HTMLInputElement>('seek');
  const time = $<HTMLElement>('time');
  const help = $<HTMLElement>('help');
  const speedButtons = Array.from(document.querySelectorAll<HTMLButtonElement>('[data-speed]'));
  const cameraButtons = Array.from(document.querySelectorAll<HTMLButtonElement>('[data-camera]'));
  const followSelect = $<HTMLSelectElement>('follow');

  seek.max = String(clock.durationS);
  for (let i = 0; i < nDancers; i++) {
    const option = document.createElement('option');
    option.value = String(i);
    option.textContent = names?.[i] ?? `dancer ${i + 1}`;
    followSelect.appendChild(option);
  }

  const togglePlay = () => {
    if (clock.playing) clock.pause();
    else clock.play().catch((e: unknown) => console.warn('gunbu: could not start the sound:', e));
  };
  const setSpeed = (rate: number) => {
    clock.setRate(rate);
    speedButtons.forEach((b) => b.classList.toggle('on', Number(b.dataset.speed) === rate));
  };
  const setCamera = (mode: CameraMode, dancer?: number) => {
    cameras.set(mode, dancer);
    cameraButtons.forEach((b) => b.classList.toggle('on', b.dataset.camera === mode));
    if (mode === 'follow') followSelect.value = String(cameras.followed);
  };
  const toggleHelp = (show?: boolean) => help.classList.toggle('hidden', show === undefined ? undefined : !show);

  play.addEventListener('click', () => {
    togglePlay();
    play.blur();
  });
  let dragging = false;
  seek.addEventListener('pointerdown', () => (dragging = true));
  seek.addEventListener('pointerup', () => (dragging = false));
  seek.addEventListener('input', () => clock.seek(Number(seek.value)));
  speedButtons.forEach((b) => b.addEventListener('click', () => setSpeed(Number(b.dataset.speed))));
  cameraButtons.forEach((b) =>
    b.addEventListener('click', () => setCamera(b.dataset.camera as CameraMode, Number(followSelect.value) || 0)),
  );
  followSelect.addEventListener('change', () => setCamera('follow', Number(followSelect.value)));
  $<HTMLButtonElement>('help-button').addEventListener('click', () => toggleHelp());
  help.addEventListener('click', () => toggleHelp(false));

  // Keys belong to the shortcuts: a button or the seek bar keeps no focus after it is used (a
  // focused button would also take space as a click, toggling play twice).
  for (const el of [play, seek, ...speedButtons, ...cameraButtons]) {
    el.addEventListener('pointerup', () => el.blur());
    el.addEventListener('change', () => el.blur());
  }

  window.addEventListener('keydown', (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    if (e.target instanceof HTMLSelectElement) return;
    const key = e.key;
    if (key === ' ') togglePlay();
    else if (key === 'ArrowRight') clock.seek(seekByEight(clock.time(), 1));
    else if (key === 'ArrowLeft') clock.seek(seekByEight(clock.time(), -1));
    else if (/^[1-9]$/.test(key) && Number(key) <= nDancers) setCamera('follow', Number(key) - 1);
    else if (key === '0' || key === 'a') setCamera('audience');
    else if (key === 'b') setCamera('behind');
    else if (key === 't') setCamera('top');
    else if (key === 'o') setCamera('orbit');
    else if (key === 'c') setCamera('cuts');
    else if (key === 's') setSpeed(slowerSpeed(clock.rate));
    else if (key === 'h' || key === '?') toggleHelp();
    else if (key === 'Escape') toggleHelp(false);
    else return;
    e.preventDefault();
  });

  setSpeed(1);
  setCamera('audience');
  let shownPlaying: boolean | null = null;
  let shownTenth = -1;
  return {
    update(tS) {
      // Text and the range thumb change ten times a second, not every frame: each change is a
      // repaint, which software compositing pays for.
      const tenth = Math.round(tS * 10);
      if (tenth !== shownTenth) {
        shownTenth = tenth;
        if (!dragging) seek.value = String(tS);
        time.textContent = `${formatTime(tS)} / ${formatTime(clock.durationS)}`;
      }
      if (clock.playing !== shownPlaying) {
        shownPlaying = clock.playing;
        play.textContent = clock.playing ? '❚❚' : '▶';
        play.title = clock.playing ? 'pause (space)' : 'play (space)';
        document.body.classList.toggle('playing', clock.playing);
      }
    },
  };
}
