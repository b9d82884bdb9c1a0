// End-to-end: `gunbu studio` on a generated show, driven in headless Debian Chromium — drag a dancer
// on the formation editor, re-plan, check the moved place in the new show.json and on the page,
// undo, save, and reload the saved edits.
//   node tests/studio.mjs          (needs .venv/bin/gunbu: `make setup`)
import { test, after, before } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawn } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launch } from './browser.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const repo = resolve(here, '..', '..');
const gunbu = join(repo, '.venv', 'bin', 'gunbu');
const artifacts = join(repo, 'test-artifacts', 'viewer');

let work;
let folder;
let editsPath;
let server;
let url;
let browser;
let page;

before(async () => {
  assert.ok(existsSync(gunbu), `${gunbu} is missing: run 'make setup' first`);
  work = mkdtempSync(join(tmpdir(), 'gunbu-studio-e2e-'));
  folder = join(work, 'show');
  editsPath = join(work, 'edits.json');
  execFileSync(gunbu, ['--quiet', 'demo', '--song', 'paper2', '--dancers', '5', '--no-audio', '--out', folder], { stdio: 'inherit', cwd: work });
  server = spawn(gunbu, ['studio', folder, '--edits', editsPath, '--no-browser'], { cwd: work, stdio: ['ignore', 'pipe', 'inherit'] });
  url = await new Promise((resolveUrl, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error(`the studio printed no URL: ${out}`)), 120_000);
    server.stdout.on('data', (chunk) => {
      out += chunk;
      const m = /studio: (http:\/\/127\.0\.0\.1:\d+\/\?token=[\w-]+)/.exec(out);
      if (m) {
        clearTimeout(timer);
        resolveUrl(m[1]);
      }
    });
    server.on('exit', (code) => reject(new Error(`the studio exited (${code}): ${out}`)));
  });
  browser = await launch();
  page = await browser.context.newPage();
  await openStudio();
});

after(async () => {
  await browser?.close();
  server?.kill('SIGINT');
  if (work) rmSync(work, { recursive: true, force: true });
});

async function openStudio() {
  await page.goto(url);
  await page.waitForFunction(() => window.__gunbuViewer?.ready && window.__gunbuStudio?.ready, null, { timeout: 180_000 });
}

/** Wait for the re-plan after an edit (the counter moves, nothing in flight). */
async function replanned(before) {
  await page.waitForFunction((n) => window.__gunbuStudio.replans > n && !window.__gunbuStudio.busy(), before, { timeout: 180_000 });
}

async function serverShow() {
  return page.evaluate(async () => {
    const token = new URLSearchParams(location.search).get('token');
    return (await fetch('/api/show', { headers: { 'X-Gunbu-Token': token } })).json();
  });
}

test('the studio refuses a request without the token', async () => {
  const status = await page.evaluate(async () => (await fetch('/api/show')).status);
  assert.equal(status, 403);
});

test('drag a dancer, re-plan, undo, save, reload the saved edits', async () => {
  const show = await page.evaluate(() => window.__gunbuViewer.show);
  const f = show.formations[1];
  assert.ok(f, 'the demo show changes formation at least once');
  // Stand in the middle of the second formation, paused.
  await page.evaluate((s) => {
    const v = window.__gunbuViewer;
    v.clock.pause();
    v.clock.seek(v.show.music.counts_s[s]);
  }, f.start_count + 2);
  await page.waitForFunction((s) => document.getElementById('studio-readout').textContent.includes(`from count ${s}`), f.start_count, { timeout: 120_000 });
  const [x, z] = f.positions[0];
  const dest = [x + 0.5, z - 0.25];
  const from = await page.evaluate(([a, b]) => window.__gunbuStudio.map.stageToPage(a, b), [x, z]);
  const to = await page.evaluate(([a, b]) => window.__gunbuStudio.map.stageToPage(a, b), dest);
  const n0 = await page.evaluate(() => window.__gunbuStudio.replans);
  await page.mouse.move(from[0], from[1]);
  await page.mouse.down();
  await page.mouse.move((from[0] + to[0]) / 2, (from[1] + to[1]) / 2, { steps: 4 });
  await page.mouse.move(to[0] + 2, to[1] + 1, { steps: 4 });
  const readout = await page.textContent('#studio-readout');
  assert.match(readout, /dancer 1 at .* m to dancer \d/, 'the clearance is shown while dragging');
  await page.mouse.up();
  await replanned(n0);
  const pinned = (await page.evaluate(() => window.__gunbuStudio.edits())).formations;
  assert.equal(pinned.length, 1);
  const [px, pz] = [pinned[0].positions[0].x, pinned[0].positions[0].z];
  assert.ok(Math.abs(px * 4 - Math.round(px * 4)) < 1e-9 && Math.abs(pz * 4 - Math.round(pz * 4)) < 1e-9, 'snapped to 0.25 m');
  assert.ok(Math.hypot(px - dest[0], pz - dest[1]) <= 0.26, `dropped near the pointer: ${px}, ${pz}`);
  const atStart = (doc) => doc.formations.find((g) => g.start_count === f.start_count);
  const onServer = atStart(await serverShow());
  assert.deepEqual(onServer.positions[0].map((v) => +v.toFixed(3)), [px, pz]);
  assert.equal(onServer.pin, 'formations[0]');
  const onPage = await page.evaluate((s) => window.__gunbuViewer.show.formations.find((g) => g.start_count === s), f.start_count);
  assert.deepEqual(onPage.positions[0].map((v) => +v.toFixed(3)), [px, pz], 'the page shows the new plan in place');
  assert.match(await page.textContent('#studio-pins'), /dancer|1 at/);
  mkdirSync(artifacts, { recursive: true });
  await page.screenshot({ path: join(artifacts, 'studio-dragged.png') });

  const n1 = await page.evaluate(() => window.__gunbuStudio.replans);
  await page.click('#studio-undo');
  await replanned(n1);
  assert.deepEqual(await page.evaluate(() => window.__gunbuStudio.edits().formations), undefined, 'undo removes the pin');
  const undone = await page.evaluate((s) => window.__gunbuViewer.show.formations.find((g) => g.start_count === s), f.start_count);
  assert.deepEqual(undone.positions[0], [x, z], 'undo puts the dancer back');

  const n2 = await page.evaluate(() => window.__gunbuStudio.replans);
  await page.click('#studio-redo');
  await replanned(n2);
  const n3 = await page.evaluate(() => window.__gunbuStudio.replans);
  await page.click('#studio-save');
  await replanned(n3);
  assert.doesNotMatch(await page.textContent('#studio-status'), /error|cannot/i);
  const saved = JSON.parse(readFileSync(editsPath, 'utf-8'));
  assert.deepEqual(saved.formations[0].positions[0], { dancer: 1, x: px, z: pz });
  const written = JSON.parse(readFileSync(join(folder, 'show.json'), 'utf-8'));
  assert.deepEqual(atStart(written).positions[0].map((v) => +v.toFixed(3)), [px, pz], 'save wrote the show folder');

  await openStudio();
  const reloaded = await page.evaluate(() => window.__gunbuStudio.edits());
  assert.deepEqual(reloaded, saved, 'the saved edits come back after a reload');
  const shown = await page.evaluate((s) => window.__gunbuViewer.show.formations.find((g) => g.start_count === s), f.start_count);
  assert.deepEqual(shown.positions[0].map((v) => +v.toFixed(3)), [px, pz]);
});

test('a shape from the thumbnails, then the 3D preview keeps the music where it was', async () => {
  const show = await page.evaluate(() => window.__gunbuViewer.show);
  const f = show.formations[1];
  const t = show.music.counts_s[f.start_count + 4];
  await page.evaluate((s) => {
    const v = window.__gunbuViewer;
    v.clock.pause();
    v.clock.seek(s);
  }, t);
  await page.waitForFunction((s) => document.getElementById('studio-readout').textContent.includes(`from count ${s}`), f.start_count, { timeout: 120_000 });
  const n0 = await page.evaluate(() => window.__gunbuStudio.replans);
  await page.click('.studio-shape[data-shape="line"]');
  await replanned(n0);
  const held = await page.evaluate((s) => window.__gunbuViewer.show.formations.find((g) => g.start_count === s), f.start_count);
  assert.equal(held.shape, 'line');
  await page.click('#studio-preview');
  await page.waitForURL(/[?&]t=/, { timeout: 120_000 });
  await page.waitForFunction(() => window.__gunbuViewer?.ready && window.__gunbuStudio?.ready, null, { timeout: 180_000 });
  const baked = await page.evaluate((s) => window.__gunbuViewer.show.formations.find((g) => g.start_count === s), f.start_count);
  assert.equal(baked.shape, 'line', 'the page now holds the baked preview of the new plan');
  const now = await page.evaluate(() => window.__gunbuViewer.clock.time());
  assert.ok(Math.abs(now - t) < 1.0, `the music resumes where it was (${now} vs ${t})`);
  assert.equal((await page.evaluate(() => window.__gunbuStudio.edits())).formations.at(-1).shape, 'line');
});

test('the studio in Japanese (?lang=ja): the panel, the buttons and the section names', async () => {
  await page.goto(`${url}&lang=ja`);
  await page.waitForFunction(() => window.__gunbuViewer?.ready && window.__gunbuStudio?.ready, null, { timeout: 180_000 });
  assert.equal(await page.locator('#studio h2').textContent(), 'スタジオ');
  assert.equal(await page.locator('#studio-replan').textContent(), '再計画');
  assert.equal(await page.locator('#studio-save').textContent(), '保存');
  const labels = await page.locator('#studio-label option').allTextContents();
  assert.ok(labels.includes('サビ') && labels.includes('Aメロ'), labels.join(' '));
  assert.equal(await page.locator('#loop-section').textContent(), 'セクションをループ');
});
