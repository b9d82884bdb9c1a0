// End-to-end: the rehearsal aids on a generated show in headless Debian Chromium: mirror, the view
// from behind, loop, one count at a time, the speeds, the dancer list and isolating one dancer, and
// the Japanese page (?lang=ja). Screenshots go to ../test-artifacts/viewer/.
//   node tests/rehearsal.mjs                    generates `gunbu demo --song paper2 --dancers 4 --names …`
//   GUNBU_E2E_SHOW=dir node tests/rehearsal.mjs an existing output folder (show.json + show.html)
import { test, after, before } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { openShow } from './browser.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const repo = resolve(here, '..', '..');
const artifacts = join(repo, 'test-artifacts', 'viewer');
const NAMES = ['Aki', 'Ben', 'Chika', 'Dan'];

function showFolder() {
  if (process.env.GUNBU_E2E_SHOW) return resolve(process.env.GUNBU_E2E_SHOW);
  const out = join(repo, 'out', 'rehearsal-e2e');
  const gunbu = join(repo, '.venv', 'bin', 'gunbu');
  assert.ok(existsSync(gunbu), `${gunbu} is missing: run 'make setup' first`);
  const args = ['--quiet', 'demo', '--song', 'paper2', '--dancers', '4', '--names', NAMES.join(','), '--out', out, '--force'];
  execFileSync(gunbu, args, { stdio: 'inherit', cwd: repo });
  return out;
}

let browser;
let page;
let show;
let url;
const problems = [];

const state = () => page.evaluate(() => ({ ...window.__gunbuViewer.rehearsal.state, rate: window.__gunbuViewer.clock.rate }));
const now = () => page.evaluate(() => window.__gunbuViewer.time());
const seek = (t) => page.evaluate((s) => window.__gunbuViewer.clock.seek(s), t);
const pause = () => page.evaluate(() => window.__gunbuViewer.clock.pause());

before(async () => {
  mkdirSync(artifacts, { recursive: true });
  ({ browser, page, show, url } = await openShow(showFolder(), problems, { query: '?lang=en' }));
});

after(async () => {
  await browser?.close();
});

test('the dancer list names every dancer in their colour with the move at the count', async () => {
  const chorus = show.music.sections.find((s) => s.label === 'chorus') ?? show.music.sections.at(-1);
  await seek(chorus.start_s + 1);
  await page.waitForTimeout(400);
  const rows = page.locator('#dancer-list .dl-row');
  assert.equal(await rows.count(), show.dancers.length);
  const who = await page.locator('#dancer-list .dl-who').allTextContents();
  assert.deepEqual(who, show.dancers.map((d, i) => `${i + 1} ${NAMES[i]}`));
  const count = await page.evaluate(() => Number(document.getElementById('count').dataset.songCount));
  const expected = show.moves.find((m) => m.dancer === show.dancers[0].id && m.start_count <= count && count < m.end_count);
  const shown = await page.locator('#dancer-list .dl-move').first().textContent();
  assert.equal(shown, expected.label); // the label dancers read (show.json moves[].label), not the id
  const swatch = await page.locator('#dancer-list .dl-swatch').first().evaluate((el) => getComputedStyle(el).backgroundColor);
  const hex = show.dancers[0].color;
  const rgb = `rgb(${parseInt(hex.slice(1, 3), 16)}, ${parseInt(hex.slice(3, 5), 16)}, ${parseInt(hex.slice(5, 7), 16)})`;
  assert.equal(swatch, rgb);
  const follow = await page.locator('#follow option').allTextContents();
  assert.equal(follow[1], `2 ${NAMES[1]}`);
});

test('hovering a dancer shows their name and move', async () => {
  const p = await page.evaluate(() => window.__gunbuViewer.rehearsal.screenOf(2));
  const box = await page.locator('#stage canvas').boundingBox();
  await page.mouse.move(box.x + p.x, box.y + p.y);
  await page.waitForTimeout(150);
  assert.equal(await page.locator('#dancer-tip').isVisible(), true);
  const tip = await page.locator('#dancer-tip').textContent();
  assert.ok(tip.startsWith(`3 ${NAMES[2]} · `), tip);
  await page.mouse.move(box.x + 2, box.y + 2);
});

test('mirror flips the audience view left to right, and back', async () => {
  await pause();
  const before = await page.evaluate(() => window.__gunbuViewer.show.dancers.map((_, i) => window.__gunbuViewer.rehearsal.screenOf(i).x));
  const width = (await page.locator('#stage canvas').boundingBox()).width;
  await page.screenshot({ path: join(artifacts, 'rehearsal-01-audience.png') });
  await page.keyboard.press('m');
  await page.waitForTimeout(300);
  assert.equal((await state()).mirrored, true);
  const mirrored = await page.evaluate(() => window.__gunbuViewer.show.dancers.map((_, i) => window.__gunbuViewer.rehearsal.screenOf(i).x));
  await page.screenshot({ path: join(artifacts, 'rehearsal-02-mirror.png') });
  before.forEach((x, i) => assert.ok(Math.abs(mirrored[i] - (width - x)) < 3, `dancer ${i + 1}: ${x} → ${mirrored[i]} in ${width}`));
  await page.locator('#mirror').click();
  assert.equal((await state()).mirrored, false);
});

test('the view from behind sees the group from upstage', async () => {
  await page.keyboard.press('b');
  await page.waitForTimeout(300);
  const z = await page.evaluate(() => document.querySelector('[data-camera="behind"]').classList.contains('on'));
  assert.ok(z, 'b did not switch to the behind view');
  const xs = await page.evaluate(() => window.__gunbuViewer.show.dancers.map((_, i) => window.__gunbuViewer.rehearsal.screenOf(i).x));
  await page.screenshot({ path: join(artifacts, 'rehearsal-03-behind.png') });
  await page.keyboard.press('a');
  await page.waitForTimeout(300);
  const front = await page.evaluate(() => window.__gunbuViewer.show.dancers.map((_, i) => window.__gunbuViewer.rehearsal.screenOf(i).x));
  // Stage left and right swap sides between the audience and the upstage view.
  const mid = (await page.locator('#stage canvas').boundingBox()).width / 2;
  const sides = front.filter((x) => Math.abs(x - mid) > 25).length;
  assert.ok(sides > 0, `no dancer off the centre line: ${front}`);
  front.forEach((x, i) => {
    if (Math.abs(x - mid) > 25) assert.equal(Math.sign(xs[i] - mid), -Math.sign(x - mid), `dancer ${i + 1}: ${x} in front, ${xs[i]} behind`);
  });
});

test('one count at a time, forward and back, with the keys and the buttons', async () => {
  await pause();
  const c = show.music.counts_s;
  await seek(c[40] + 0.01);
  await page.keyboard.press('.');
  await page.waitForTimeout(100);
  assert.ok(Math.abs((await now()) - c[41]) < 0.02, `. went to ${await now()}, count 41 is at ${c[41]}`);
  await page.locator('#step-forward').click();
  await page.waitForTimeout(100);
  assert.ok(Math.abs((await now()) - c[42]) < 0.02);
  await page.keyboard.press(',');
  await page.keyboard.press(',');
  await page.waitForTimeout(100);
  assert.ok(Math.abs((await now()) - c[40]) < 0.02, `, , went to ${await now()}, count 40 is at ${c[40]}`);
  assert.equal(await page.evaluate(() => window.__gunbuViewer.clock.playing), false);
});

test('the speeds 0.25× to 1× set the clock rate, the show clock follows it', async () => {
  for (const speed of ['0.25', '0.5', '0.75', '1']) {
    await page.locator(`[data-speed="${speed}"]`).click();
    assert.equal((await state()).rate, Number(speed));
  }
  await page.locator('[data-speed="0.5"]').click();
  if (show.audio) assert.equal(await page.evaluate(() => document.getElementById('player').preservesPitch), true);
  await page.evaluate(() => window.__gunbuViewer.clock.play());
  const t0 = await now();
  const w0 = Date.now();
  await page.waitForTimeout(2000);
  const ratio = ((await now()) - t0) / ((Date.now() - w0) / 1000);
  await pause();
  assert.ok(ratio > 0.3 && ratio < 0.7, `at 0.5× the show clock ran at ${ratio.toFixed(2)}× wall time`);
  await page.keyboard.press('s');
  assert.equal((await state()).rate, 0.25);
  await page.keyboard.press('s');
  assert.equal((await state()).rate, 1);
});

test('a loop of the section, and of eights A–B, brings the clock back to its start', async () => {
  const e = show.music.eights;
  await seek(e[4].start_s + 0.1);
  await page.keyboard.press('[');
  await seek(e[5].start_s + 0.1);
  await page.keyboard.press(']');
  let s = await state();
  assert.deepEqual([s.loop.firstEight, s.loop.lastEight], [4, 5]);
  assert.match(await page.locator('#loop-status').textContent(), /5–6/);
  // Play from near the end of the range: the clock wraps back to eight 5.
  await seek(e[6].start_s - 0.3);
  await page.evaluate(() => window.__gunbuViewer.clock.play());
  await page.waitForTimeout(1200);
  const t = await now();
  await pause();
  assert.ok(t >= e[4].start_s - 0.05 && t < e[5].start_s, `after the loop's end the time is ${t}`);
  await page.screenshot({ path: join(artifacts, 'rehearsal-04-loop.png') });
  await page.keyboard.press('\\');
  assert.equal((await state()).loop, null);
  const sec = show.music.sections[1] ?? show.music.sections[0];
  await seek(sec.start_s + 0.5);
  await page.locator('#loop-section').click();
  s = await state();
  assert.ok(Math.abs(s.loop.startS - sec.start_s) < 0.6 && Math.abs(s.loop.endS - sec.end_s) < 0.6, JSON.stringify(s.loop));
  await page.locator('#loop-off').click();
});

test('a click on a dancer highlights them, a second isolates them, a third brings everyone back', async () => {
  const row = page.locator('#dancer-list .dl-row').nth(1);
  await row.click();
  assert.deepEqual((await state()).focus, { dancer: 1, mode: 'highlight' });
  const dimmed = await page.evaluate(() => window.__gunbuViewer.show.dancers.map((_, i) => window.__gunbuViewer.rehearsal.shown(i)));
  assert.deepEqual(dimmed, show.dancers.map((_, i) => (i === 1 ? 'full' : 'dimmed')));
  await row.click();
  assert.deepEqual((await state()).focus, { dancer: 1, mode: 'isolate' });
  await page.waitForTimeout(300);
  await page.screenshot({ path: join(artifacts, 'rehearsal-05-isolate.png') });
  const shown = () => page.evaluate(() => window.__gunbuViewer.show.dancers.map((_, i) => window.__gunbuViewer.rehearsal.shown(i)));
  assert.deepEqual(await shown(), show.dancers.map((_, i) => (i === 1 ? 'full' : 'hidden')));
  await row.click();
  assert.equal((await state()).focus, null);
  assert.deepEqual(await shown(), show.dancers.map(() => 'full'));
});

test('the page in Japanese: buttons, help and section names', async () => {
  await page.goto(`${url}?lang=ja`);
  await page.waitForFunction(() => window.__gunbuViewer?.ready, null, { timeout: 60_000 });
  assert.equal(await page.evaluate(() => document.documentElement.lang), 'ja');
  assert.equal(await page.locator('#mirror').textContent(), '鏡');
  assert.equal(await page.locator('#loop-section').textContent(), 'セクションをループ');
  assert.equal(await page.locator('#help h2').textContent(), 'キーボード');
  const labels = await page.locator('#timeline .tl-section').allTextContents();
  const ja = { intro: 'イントロ', A: 'Aメロ', B: 'Bメロ', chorus: 'サビ', outro: 'アウトロ', interlude: '間奏' };
  show.music.sections.forEach((s, i) => {
    if (ja[s.label]) assert.equal(labels[i], ja[s.label]);
  });
  await page.screenshot({ path: join(artifacts, 'rehearsal-06-ja.png') });
});

test('no console errors or page errors', () => {
  assert.deepEqual(problems, []);
});
