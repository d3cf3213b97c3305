// Screenshot of a replay page at the middle of the longest occluded stretch of a run.
// Usage: node screenshot.mjs NODE_MODULES PAGE.html TRAJECTORY_JSON OUT.png
import { launchChromium, occludedStep, openReplay, readTrajectory } from './browser.mjs';

const [nodeModules, page, trajectory, out] = process.argv.slice(2);
const step = occludedStep(readTrajectory(trajectory));
const browser = await launchChromium(nodeModules);
try {
  const { page: tab } = await openReplay(browser, page);
  await tab.evaluate((k) => window.sightlineReplay.setStep(Math.max(k, 0)), step);
  await tab.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await tab.screenshot({ path: out });
  console.error(`screenshot: ${out} at step ${step}`);
} finally {
  await browser.close();
}
