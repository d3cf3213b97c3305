// Screenshot of a replay page at the middle of the longest occluded stretch of a run.
// Usage: node screenshot.mjs NODE_MODULES PAGE.html TRAJECTORY_JSON OUT.png
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { VIEWPORT, launchChromium, occludedStep, readTrajectory } from './browser.mjs';

const [nodeModules, page, trajectory, out] = process.argv.slice(2);
const step = occludedStep(readTrajectory(trajectory));
const browser = await launchChromium(nodeModules);
try {
  const tab = await browser.newPage();
  await tab.setViewport(VIEWPORT);
  await tab.goto(pathToFileURL(path.resolve(page)).href, { waitUntil: 'load' });
  await tab.waitForFunction(() => window.sightlineReplay && window.sightlineReplay.ready, { timeout: 30000 });
  await tab.evaluate((k) => window.sightlineReplay.setStep(Math.max(k, 0)), step);
  await tab.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await tab.screenshot({ path: out });
  console.error(`screenshot: ${out} at step ${step}`);
} finally {
  await browser.close();
}
