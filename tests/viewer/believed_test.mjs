// Opens the replay page of a run with imperfect sensing in headless Chromium and checks that
// each aux UAV's believed obstacles are drawn as its trajectory.json says, state by state, and
// that the layer's toggle hides them. Exits non-zero if any check failed.
//
// Usage: node believed_test.mjs NODE_MODULES ARTIFACT_DIR TRAJECTORY_JSON REPLAY_HTML
import fs from 'node:fs';
import path from 'node:path';
import { launchChromium, openReplay } from '../../viewer/browser.mjs';

const [nodeModules, artifacts, trajectoryPath, page_] = process.argv.slice(2);
let failures = 0;
function check(cond, what) {
  console.error(`believed_test.mjs: ${cond ? 'ok' : 'FAIL'}: ${what}`);
  if (!cond) failures++;
  return cond;
}

const trajectory = JSON.parse(fs.readFileSync(trajectoryPath, 'utf8'));
const aux = trajectory.uavs.slice(1);
const n = trajectory.t.length;
check(aux.every((u) => Array.isArray(u.believed_obstacles) && u.believed_obstacles.length === n),
  'trajectory.json has every aux UAV\'s believed obstacles at every state');

// The drawn spheres match the file's (float32 on the page), in the file's order.
function same(drawn, believed) {
  if (drawn.length !== believed.length) return false;
  return believed.every((b, j) => [...b.c, b.radius].every((x, i) => Math.abs(drawn[j][i] - x) <= 1e-4 * Math.max(1, Math.abs(x))));
}

const browser = await launchChromium(nodeModules);
try {
  const { page, errors } = await openReplay(browser, page_);
  // The states where the first aux UAV believes the fewest and the most obstacles, and the middle.
  const counts = aux[0].believed_obstacles.map((b) => b.length);
  const steps = [counts.indexOf(Math.min(...counts)), counts.indexOf(Math.max(...counts)), Math.floor(n / 2)];
  for (const k of steps) {
    await page.evaluate((s) => window.sightlineReplay.setStep(s), k);
    const drawn = await page.evaluate(() => window.sightlineReplay.believedDrawn()[0]);
    check(drawn.length === aux.length, `state ${k}: a ghost layer per aux UAV (${drawn.length})`);
    for (const [i, u] of aux.entries())
      check(drawn[i] && drawn[i].aux === u.name && same(drawn[i].spheres, u.believed_obstacles[k]),
        `state ${k}: ${u.name}'s ${u.believed_obstacles[k].length} believed obstacles drawn where the file puts them`);
  }
  await page.screenshot({ path: path.join(artifacts, 'believed.png') });
  await page.click('#sl-show-believed');
  const hidden = await page.evaluate(() => window.sightlineReplay.believedDrawn()[0].every((b) => b.spheres.length === 0));
  check(hidden, 'the toggle hides every believed obstacle');
  check(errors.length === 0, `no console errors (${JSON.stringify(errors)})`);
} finally {
  await browser.close();
}
process.exit(failures === 0 ? 0 : 1);
