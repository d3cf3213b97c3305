// Headless Chromium for the replay page (Debian's /usr/bin/chromium through puppeteer-core from
// the build tree's node_modules), shared by the browser test and the screenshot of results/.
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

export const VIEWPORT = { width: 1280, height: 800 };

/// Chromium with software WebGL (SwiftShader): no GPU needed.
export async function launchChromium(nodeModules, window = VIEWPORT) {
  const require = createRequire(path.join(path.resolve(nodeModules), 'noop.js'));
  const puppeteer = require('puppeteer-core');
  return puppeteer.launch({
    executablePath: process.env.SIGHTLINE_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist',
           `--window-size=${window.width},${window.height}`],
  });
}

/// A replay page opened at `viewport` and ready (its hook set), with the errors it logs.
export async function openReplay(browser, file, viewport = VIEWPORT) {
  const page = await browser.newPage();
  await page.setViewport(viewport);
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.goto(pathToFileURL(path.resolve(file)).href, { waitUntil: 'load' });
  await page.waitForFunction(() => window.sightlineReplay && window.sightlineReplay.ready, { timeout: 30000 });
  return { page, errors };
}

/// The middle of the longest stretch of states where pred(k) holds (away from its ends, so the
/// state drawn is unambiguous), or -1.
export function middleOfLongest(n, pred) {
  let best = [-1, 0];
  for (let k = 0; k < n;) {
    if (!pred(k)) { k++; continue; }
    let e = k;
    while (e < n && pred(e)) e++;
    if (e - k > best[1]) best = [k, e - k];
    k = e;
  }
  return best[0] < 0 ? -1 : best[0] + Math.floor(best[1] / 2);
}

export function readTrajectory(file) {
  return JSON.parse(fs.readFileSync(file, 'utf8'));
}

/// The state in the middle of the longest stretch where some aux UAV of `trajectory` is occluded.
export function occludedStep(trajectory) {
  const aux = trajectory.uavs.slice(1);
  return middleOfLongest(trajectory.t.length, (k) => aux.some((u) => u.occluded[k]));
}
