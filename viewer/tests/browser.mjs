// Headless Debian Chromium through playwright-core (never a downloaded browser), with software GL.
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';

export const CHROMIUM = process.env.GUNBU_CHROMIUM ?? '/usr/bin/chromium';

export async function launch() {
  const profile = mkdtempSync(join(tmpdir(), 'gunbu-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1280, height: 760 },
    args: [
      '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      // WebGL on the CPU: SwiftShader through ANGLE (the only GL a headless server has).
      '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--autoplay-policy=no-user-gesture-required',
      // Keep frames coming when the page is not "visible" to a compositor.
      '--disable-renderer-backgrounding', '--disable-background-timer-throttling',
    ],
  });
  const close = async () => {
    await context.close();
    rmSync(profile, { recursive: true, force: true });
  };
  return { context, close };
}

/** The browser's first page, with every console error, page error and failed request collected
 * into ``problems`` (the e2e suites end by asserting it stays empty). */
export async function watchedPage(browser, problems) {
  const page = browser.context.pages()[0] ?? (await browser.context.newPage());
  page.on('console', (m) => {
    if (m.type() === 'error') problems.push(`console error: ${m.text()}`);
  });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url().slice(0, 120)}`));
  return page;
}

/** Chromium on ``folder``'s show.html (``query`` appended to its URL), waited until the viewer says
 * it is ready; returns what the suites keep: the browser, its watched page, the show.json and the URL. */
export async function openShow(folder, problems, { query = '', timeout = 60_000 } = {}) {
  const show = JSON.parse(readFileSync(join(folder, 'show.json'), 'utf8'));
  const browser = await launch();
  const page = await watchedPage(browser, problems);
  const url = pathToFileURL(join(folder, 'show.html')).href;
  await page.goto(`${url}${query}`);
  await page.waitForFunction(() => window.__gunbuViewer?.ready, null, { timeout });
  return { browser, page, show, url };
}
