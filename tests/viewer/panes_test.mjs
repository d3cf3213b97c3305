// The camera panes against the metric, by pixels, for a run of spheres (pane_pixels.mjs: every
// state's pane read back from WebGL against trajectory.json's occlusion flag, and a misaimed
// control that must disagree), and the panes' size. Exits non-zero if a check failed.
//
// Usage: node panes_test.mjs NODE_MODULES ARTIFACT_DIR TRAJECTORY_JSON REPLAY_HTML [PAGE.html ...]
//   REPLAY_HTML replays the run of TRAJECTORY_JSON; each further page's panes (more aux UAVs, or
//   two runs) must be at least 240 px square at 1280x800 too.
import fs from 'node:fs';
import path from 'node:path';
import { launchChromium, openReplay } from '../../viewer/browser.mjs';
import { checkPanesAgainstFlags } from './pane_pixels.mjs';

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

const browser = await launchChromium(nodeModules);
try {
  const { page, errors } = await openReplay(browser, pagePath);
  const sizes = await page.evaluate(() => window.sightlineReplay.paneViewports().map((v) => v.size));
  check(sizes.length === aux.length && sizes.every((s) => s >= 240), `a pane per aux UAV, each at least 240 px square (${sizes})`);

  const aimed = await checkPanesAgainstFlags(page, trajectory, check);
  const occludedStates = aimed.occluded.reduce((x, y) => x + y, 0), clearStates = aimed.clear.reduce((x, y) => x + y, 0);
  check(occludedStates > 0 && clearStates > 0, `the run has occluded (${occludedStates}) and clear (${clearStates}) pane-states`);

  const k = aux[0].occluded.indexOf(true);
  await page.evaluate((s) => window.sightlineReplay.setStep(s), k);
  await page.screenshot({ path: path.join(artifacts, `panes_step${k}.png`) });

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
