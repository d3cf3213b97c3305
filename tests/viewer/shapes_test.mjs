// Opens the replay page of a real run of a scene of shapes (tests/viewer/shapes_scene.json, flown
// by `sightline run`, so trajectory.json holds its shapes and the occlusion flags the metrics
// computed from them) in headless Chromium and checks:
//   - the camera panes against the flags by pixels, as panes_test.mjs does for spheres
//     (pane_pixels.mjs): the scene has no spheres, so every obstacle pixel is a shape's, and the
//     run has occluded and clear states, and the misaimed control disagrees;
//   - each shape drawn as its meshes where its velocity has taken it, in the 3-D view and in the
//     panes;
//   - the 'sphere sets' toggle, off at first, showing each shape's covering spheres;
//   - a page without shapes (BASE_HTML) draws none and has no toggle.
// Exits non-zero if any check failed.
//
// Usage: node shapes_test.mjs NODE_MODULES ARTIFACT_DIR TRAJECTORY_JSON SHAPES_HTML BASE_HTML
//   SHAPES_HTML replays the run of TRAJECTORY_JSON; BASE_HTML replays a run without shapes.
import fs from 'node:fs';
import path from 'node:path';
import { launchChromium, middleOfLongest, openReplay } from '../../viewer/browser.mjs';
import { checkPanesAgainstFlags } from './pane_pixels.mjs';

const [nodeModules, artifacts, trajectoryPath, shapesPage, basePage] = process.argv.slice(2);
let failures = 0;
function check(cond, what) {
  console.error(`shapes_test.mjs: ${cond ? 'ok' : 'FAIL'}: ${what}`);
  if (!cond) failures++;
  return cond;
}

const trajectory = JSON.parse(fs.readFileSync(trajectoryPath, 'utf8'));
const n = trajectory.t.length;
const aux = trajectory.uavs.slice(1);
const MESHES = { capsule: 1, box: 1, tree: 2 };  // a tree: its trunk and its canopy
const near = (a, b) => Array.isArray(a) && a.length === b.length &&
  a.every((x, i) => Math.abs(x - b[i]) <= 1e-4 * Math.max(1, Math.abs(b[i])));

const shapeTypes = trajectory.shapes.map((s) => s.type);
check(['capsule', 'tree', 'box'].every((t) => shapeTypes.includes(t)) && trajectory.shapes.some((s) => s.velocity.some((v) => v !== 0)),
  `the run has a capsule, a tree and a box, one of them moving (${shapeTypes})`);
check(trajectory.obstacles.length === 0, `the run has no spheres, so the panes' obstacle pixels are its shapes' (${trajectory.obstacles.length})`);
// The states shown: the middle of each aux UAV's longest occluded and longest clear stretches.
const occludedAt = aux.map((u) => middleOfLongest(n, (s) => u.occluded[s]));
const clearAt = aux.map((u) => middleOfLongest(n, (s) => !u.occluded[s]));
const k = occludedAt.find((s) => s >= 0) ?? 0;

const browser = await launchChromium(nodeModules);
try {
  const { page, errors } = await openReplay(browser, shapesPage);

  // The panes against the occlusion flags, at every state, and the misaimed control.
  const aimed = await checkPanesAgainstFlags(page, trajectory, check);
  check(aimed.occluded.some((c, j) => c > 0 && aimed.clear[j] > 0),
    `an aux camera occluded at some states and clear at others (occluded ${aimed.occluded}, clear ${aimed.clear}, per aux UAV)`);
  for (const [j, u] of aux.entries()) {
    for (const [what, s] of [['occluded', occludedAt[j]], ['clear', clearAt[j]]]) {
      if (s < 0) continue;
      await page.evaluate((step) => window.sightlineReplay.setStep(step), s);
      await page.screenshot({ path: path.join(artifacts, `shapes_${u.name}_${what}_step${s}.png`) });
    }
  }

  // Each shape's meshes, where its velocity has taken it.
  for (const s of [0, k, n - 1]) {
    await page.evaluate((step) => window.sightlineReplay.setStep(step), s);
    const drawn = (await page.evaluate(() => window.sightlineReplay.shapesDrawn()))[0];
    check(drawn.length === trajectory.shapes.length, `state ${s}: ${drawn.length} shapes drawn, the file has ${trajectory.shapes.length}`);
    trajectory.shapes.forEach((shape, j) => {
      const d = drawn[j] || {};
      const want = shape.velocity.map((v) => v * trajectory.t[s]);
      check(d.type === shape.type && d.meshes === MESHES[shape.type] && d.paneMeshes === MESHES[shape.type],
        `state ${s}: shape ${j} a ${d.type} of ${d.meshes} meshes, ${d.paneMeshes} in the panes`);
      check(near(d.offset, want) && near(d.paneOffset, want),
        `state ${s}: shape ${j} moved by velocity * t = ${JSON.stringify(want)} (view ${JSON.stringify(d.offset)}, panes ${JSON.stringify(d.paneOffset)})`);
      check(d.spheres === 0, `state ${s}: shape ${j}'s sphere set hidden at first`);
    });
  }

  // The 'sphere sets' toggle.
  const toggle = await page.$('#sl-show-spheres');
  check(toggle && !(await page.$eval('#sl-show-spheres', (e) => e.checked)), 'a \'sphere sets\' toggle, off at first');
  await page.evaluate((s) => window.sightlineReplay.setStep(s), k);
  await (await page.$('#sl-views')).screenshot({ path: path.join(artifacts, `shapes_step${k}.png`) });
  if (toggle) {
    await page.click('#sl-show-spheres');
    const shown = (await page.evaluate(() => window.sightlineReplay.shapesDrawn()))[0].map((d) => d.spheres);
    const want = trajectory.shape_spheres.map((s) => s.length);
    check(JSON.stringify(shown) === JSON.stringify(want), `the toggle shows every covering sphere (${shown}; the file ${want})`);
    await (await page.$('#sl-views')).screenshot({ path: path.join(artifacts, `shapes_spheres_step${k}.png`) });
    await page.click('#sl-show-spheres');
    const hidden = (await page.evaluate(() => window.sightlineReplay.shapesDrawn()))[0].every((d) => d.spheres === 0);
    check(hidden, 'turned off again, it hides them');
  }
  check(errors.length === 0, `no console errors (${JSON.stringify(errors)})`);

  const other = await openReplay(browser, basePage);
  check(!(await other.page.$('#sl-show-spheres')), 'no \'sphere sets\' toggle on a page without shapes');
  const none = await other.page.evaluate(() => window.sightlineReplay.shapesDrawn()[0].length);
  check(none === 0 && other.errors.length === 0, `the page without shapes draws none (${none}), no console errors (${JSON.stringify(other.errors)})`);
} finally {
  await browser.close();
}
process.exit(failures === 0 ? 0 : 1);
