// End-to-end: open show.html from file:// in headless Chromium, play, seek to the chorus, and check
// what a person would see. Screenshots go to ../test-artifacts/viewer/.
//   node tests/e2e.mjs                     a real show: `gunbu demo --song paper2 --dancers 6`
//   GUNBU_E2E_FIXTURE=1 node tests/e2e.mjs the viewer's own fixture (scripts/make-fixture.mjs)
//   GUNBU_E2E_SHOW=dir node tests/e2e.mjs  an existing output folder (show.json + show.html)
import { test, after, before } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { openShow } from './browser.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const viewerDir = resolve(here, '..');
const repo = resolve(viewerDir, '..');
const artifacts = join(repo, 'test-artifacts', 'viewer');

function showFolder() {
  if (process.env.GUNBU_E2E_SHOW) return resolve(process.env.GUNBU_E2E_SHOW);
  if (process.env.GUNBU_E2E_FIXTURE) {
    const out = join(repo, 'out', 'viewer-e2e-fixture');
    execFileSync(process.execPath, [join(viewerDir, 'scripts', 'make-fixture.mjs'), '--dancers', '6', '--out', out], { stdio: 'inherit' });
    return out;
  }
  const out = join(repo, 'out', 'e2e');
  const gunbu = join(repo, '.venv', 'bin', 'gunbu');
  assert.ok(existsSync(gunbu), `${gunbu} is missing: run 'make setup' first (or set GUNBU_E2E_FIXTURE=1)`);
  execFileSync(gunbu, ['--quiet', 'demo', '--song', 'paper2', '--dancers', '6', '--out', out, '--force'], { stdio: 'inherit', cwd: repo });
  return out;
}

let browser;
let page;
let show;
let rehearsalStartS = 0;
const problems = [];

/** Pixel statistics of a PNG, decoded by the page itself (no image library needed in node). */
async function pixelStats(png) {
  return page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width;
    c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const { data } = g.getImageData(0, 0, c.width, c.height);
    let sum = 0;
    let sq = 0;
    let coloured = 0;
    const n = data.length / 4;
    for (let i = 0; i < data.length; i += 4) {
      const y = 0.2126 * data[i] + 0.7152 * data[i + 1] + 0.0722 * data[i + 2];
      sum += y;
      sq += y * y;
      if (Math.max(data[i], data[i + 1], data[i + 2]) - Math.min(data[i], data[i + 1], data[i + 2]) > 40) coloured++;
    }
    const mean = sum / n;
    return { mean, variance: sq / n - mean * mean, colouredFraction: coloured / n };
  }, png.toString('base64'));
}

const viewerTime = () => page.evaluate(() => window.__gunbuViewer.time());
const songCount = async () => Number(await page.locator('#count').getAttribute('data-song-count'));

before(async () => {
  mkdirSync(artifacts, { recursive: true });
  ({ browser, page, show } = await openShow(showFolder(), problems, { timeout: 45_000 }));
});

after(async () => {
  await browser?.close();
});

test('the page opens from file:// and shows the song title as text', async () => {
  assert.equal(await page.locator('#error').isHidden(), true, await page.locator('#error').textContent());
  assert.equal(await page.locator('#title').textContent(), show.song.title || show.song.source);
  // Song text is never parsed as markup.
  assert.equal(await page.locator('#title *').count(), 0);
});

test('the timeline shows the sections of show.json in order', async () => {
  const labels = await page.locator('#timeline .tl-section').allTextContents();
  assert.deepEqual(labels, show.music.sections.map((s) => s.label));
});

test('playback advances the clock', async () => {
  await page.locator('#play').click();
  const t0 = await viewerTime();
  await page.waitForTimeout(1200);
  const t1 = await viewerTime();
  assert.ok(t1 - t0 > 0.5, `time went from ${t0} to ${t1} in 1.2 s of playback`);
  if (show.audio) {
    // With sound, the picture's clock is the audio element's.
    const { viewer, audio } = await page.evaluate(() => ({
      viewer: window.__gunbuViewer.time(),
      audio: document.getElementById('player').currentTime,
    }));
    assert.ok(Math.abs(viewer - (audio - show.audio.offset_s)) < 0.3, `viewer time ${viewer} vs audio time ${audio}`);
    assert.equal(await page.locator('#sound-note').isHidden(), true);
  } else {
    assert.equal(await page.locator('#sound-note').isVisible(), true);
  }
  await page.screenshot({ path: join(artifacts, '01-playing-start.png') });
});

test('clicking the chorus on the timeline seeks there and the count advances with time', async () => {
  const sections = show.music.sections;
  const chorus = sections.findIndex((s) => s.label === 'chorus');
  const index = chorus >= 0 ? chorus : sections.length - 1;
  const target = sections[index];
  rehearsalStartS = target.start_s;
  const block = page.locator('#timeline .tl-section').nth(index);
  const box = await block.boundingBox();
  await page.mouse.click(box.x + 3, box.y + box.height / 2);
  await page.waitForTimeout(300);
  const t = await viewerTime();
  assert.ok(t >= target.start_s - 0.5 && t < target.end_s, `after the click the time is ${t}, not in ${target.label} ${target.start_s}–${target.end_s}`);
  const c0 = await songCount();
  const shown0 = Number(await page.locator('#count-number').textContent());
  await page.waitForTimeout(1600);
  const c1 = await songCount();
  assert.ok(c1 > c0, `the song count stayed at ${c0} over 1.6 s of playback`);
  assert.ok(shown0 >= 1 && shown0 <= 8, `the big count shows ${shown0}`);
  await page.screenshot({ path: join(artifacts, '02-chorus-audience.png') });
});

test('the stage canvas is not blank and shows coloured light', async () => {
  const png = await page.locator('#stage canvas').screenshot();
  const stats = await pixelStats(png);
  assert.ok(stats.variance > 100, `canvas luminance variance ${stats.variance.toFixed(1)}`);
  assert.ok(stats.colouredFraction > 0.02, `only ${(stats.colouredFraction * 100).toFixed(1)}% of the canvas is coloured`);
});

test('pause stops the clock and the right arrow jumps one eight', async () => {
  await page.keyboard.press('Space');
  await page.waitForTimeout(200);
  const t0 = await viewerTime();
  await page.waitForTimeout(600);
  const t1 = await viewerTime();
  assert.ok(Math.abs(t1 - t0) < 0.05, `paused time moved from ${t0} to ${t1}`);
  await page.keyboard.press('ArrowRight');
  await page.waitForTimeout(200);
  const t2 = await viewerTime();
  const starts = show.music.eights.map((e) => e.start_s);
  const next = starts.find((s) => s > t1 + 1e-3);
  assert.ok(next !== undefined && Math.abs(t2 - next) < 0.05, `→ went from ${t1} to ${t2}, the next eight starts at ${next}`);
});

test('camera presets and the help overlay render', async () => {
  await page.evaluate((t) => window.__gunbuViewer.clock.seek(t), rehearsalStartS + 2);
  await page.keyboard.press('t');
  await page.waitForTimeout(400);
  await page.screenshot({ path: join(artifacts, '03-top-down.png') });
  await page.keyboard.press('c');
  await page.waitForTimeout(400);
  const cuts = await page.locator('[data-camera="cuts"]').evaluate((el) => el.classList.contains('on'));
  assert.ok(cuts, 'c did not switch to the section cuts camera');
  const cutsPng = await page.locator('#stage canvas').screenshot({ path: join(artifacts, '03b-section-cuts.png') });
  assert.ok((await pixelStats(cutsPng)).variance > 100, 'the section camera shows a blank canvas');
  await page.keyboard.press('2');
  await page.keyboard.press('Space');
  await page.waitForTimeout(1500);
  await page.screenshot({ path: join(artifacts, '04-follow-dancer-2.png') });
  await page.keyboard.press('h');
  assert.equal(await page.locator('#help').isVisible(), true);
  await page.screenshot({ path: join(artifacts, '05-help.png') });
  await page.keyboard.press('Escape');
  assert.equal(await page.locator('#help').isHidden(), true);
});

test('space right after clicking the play button pauses (one toggle, not two)', async () => {
  await page.evaluate((t) => {
    window.__gunbuViewer.clock.pause();
    window.__gunbuViewer.clock.seek(t);
  }, rehearsalStartS);
  await page.locator('#play').click();
  await page.waitForTimeout(300);
  assert.equal(await page.evaluate(() => window.__gunbuViewer.clock.playing), true);
  await page.keyboard.press('Space');
  await page.waitForTimeout(300);
  assert.equal(await page.evaluate(() => window.__gunbuViewer.clock.playing), false);
});

test('no console errors, page errors or failed requests', () => {
  assert.deepEqual(problems, []);
});
