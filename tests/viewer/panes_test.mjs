// The camera panes against the metric, by pixels: in headless Chromium, every state of a run is
// drawn, each aux UAV's pane is read back from WebGL, and its obstacle pixels inside the pane's
// inscribed circle (the FoV cone's cross-section) must agree with trajectory.json's occlusion
// flag: an occluded state has obstacle pixels within the circle grown by MARGIN pixels, a clear
// one none within the circle shrunk by MARGIN. The same run with the pane cameras turned MISAIM
// degrees off their axis must disagree (so the comparison can fail). Exits non-zero if a check
// failed.
//
// Usage: node panes_test.mjs NODE_MODULES ARTIFACT_DIR TRAJECTORY_JSON REPLAY_HTML [PAGE.html ...]
//   REPLAY_HTML replays the run of TRAJECTORY_JSON; each further page's panes (more aux UAVs, or
//   two runs) must be at least 240 px square at 1280x800 too.
import fs from 'node:fs';
import path from 'node:path';
import { launchChromium, openReplay } from '../../viewer/browser.mjs';

export const MARGIN = 2;  // pixels at the circle: a sphere grazing the cone, and the tessellation
const MISAIM = 10;         // degrees

const [nodeModules, artifacts, trajectoryPath, pagePath, ...morePages] = process.argv.slice(2);
let failures = 0;
function check(cond, what) {
  console.error(`panes_test.mjs: ${cond ? 'ok' : 'FAIL'}: ${what}`);
  if (!cond) failures++;
  return cond;
}

const trajectory = JSON.parse(fs.readFileSync(trajectoryPath, 'utf8'));
const n = trajectory.t.length;
const aux = trajectory.uavs.slice(1);

// Every state's panes: [{aux, occluded, inner, outer}] per state.
async function panesOverRun(page) {
  return page.evaluate((states, margin) => {
    const out = [];
    for (let k = 0; k < states; k++) {
      window.sightlineReplay.setStep(k);
      out.push(window.sightlineReplay.paneObstaclePixels(margin));
    }
    return out;
  }, n, MARGIN);
}

// Disagreements between the pixels and the flags, and the margins the agreeing states kept.
function compare(states) {
  let disagree = 0, occludedStates = 0, minOccludedPixels = Infinity, maxClearPixels = 0;
  const examples = [];
  states.forEach((panes, k) => panes.forEach((p, j) => {
    const flag = aux[j].occluded[k];
    const ok = flag ? p.outer > 0 : p.inner === 0;
    if (flag) occludedStates++, minOccludedPixels = Math.min(minOccludedPixels, p.inner);
    else maxClearPixels = Math.max(maxClearPixels, p.outer);
    if (!ok && examples.length < 5) examples.push(`state ${k} ${p.aux}: flag ${flag}, pixels ${p.inner}/${p.outer}`);
    if (!ok) disagree++;
  }));
  return { disagree, occludedStates, minOccludedPixels, maxClearPixels, examples };
}

const browser = await launchChromium(nodeModules);
try {
  const { page, errors } = await openReplay(browser, pagePath);
  const sizes = await page.evaluate(() => window.sightlineReplay.paneViewports().map((v) => v.size));
  check(sizes.length === aux.length && sizes.every((s) => s >= 240), `a pane per aux UAV, each at least 240 px square (${sizes})`);

  const aimed = compare(await panesOverRun(page));
  const clearStates = n * aux.length - aimed.occludedStates;
  check(aimed.occludedStates > 0 && clearStates > 0, `the run has occluded (${aimed.occludedStates}) and clear (${clearStates}) pane-states`);
  check(aimed.disagree === 0, `pixels agree with trajectory.json's flags at all ${n} states x ${aux.length} panes within ${MARGIN} px ` +
    `(fewest obstacle pixels inside at an occluded state ${aimed.minOccludedPixels}, most near the circle at a clear one ` +
    `${aimed.maxClearPixels}) ${aimed.examples.join('; ')}`);

  const k = aux[0].occluded.indexOf(true);
  await page.evaluate((s) => window.sightlineReplay.setStep(s), k);
  await page.screenshot({ path: path.join(artifacts, `panes_step${k}.png`) });

  await page.evaluate((d) => window.sightlineReplay.setPaneMisaim(d), MISAIM);
  const misaimed = compare(await panesOverRun(page));
  check(misaimed.disagree > 0, `misaimed by ${MISAIM} degrees, the comparison fails: ${misaimed.disagree} disagreements`);
  await page.evaluate(() => window.sightlineReplay.setPaneMisaim(0));

  check(errors.length === 0, `no console errors (${JSON.stringify(errors)})`);

  for (const file of morePages) {
    const other = await openReplay(browser, file);
    const s = await other.page.evaluate(() => window.sightlineReplay.paneViewports().map((v) => v.size));
    check(s.length >= 3 && s.every((x) => x >= 240), `${path.basename(file)}: ${s.length} panes, each at least 240 px square (${s})`);
    await other.page.screenshot({ path: path.join(artifacts, `panes_${path.basename(file, '.html')}.png`) });
  }
} finally {
  await browser.close();
}
process.exit(failures === 0 ? 0 : 1);
