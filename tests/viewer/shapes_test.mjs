// Opens the replay page of a trajectory with obstacle shapes (shapes_fixture.mjs) in headless
// Chromium and checks that each shape is drawn as its meshes where its velocity has taken it, in
// the 3-D view and in the camera panes (where the box on the first aux UAV's optical axis must
// show inside the pane's circle, clear on the page without shapes), and that the 'sphere sets'
// toggle, off at first, shows each shape's covering spheres. Exits non-zero if any check failed.
//
// Usage: node shapes_test.mjs NODE_MODULES ARTIFACT_DIR SHAPES_DIR SHAPES_HTML BASE_HTML
//   SHAPES_DIR holds the fixture's trajectory.json and fixture.json; BASE_HTML replays the same
//   run without shapes.
import fs from 'node:fs';
import path from 'node:path';
import { launchChromium, openReplay } from '../../viewer/browser.mjs';

const [nodeModules, artifacts, shapesDir, shapesPage, basePage] = process.argv.slice(2);
let failures = 0;
function check(cond, what) {
  console.error(`shapes_test.mjs: ${cond ? 'ok' : 'FAIL'}: ${what}`);
  if (!cond) failures++;
  return cond;
}

const trajectory = JSON.parse(fs.readFileSync(path.join(shapesDir, 'trajectory.json'), 'utf8'));
const { k } = JSON.parse(fs.readFileSync(path.join(shapesDir, 'fixture.json'), 'utf8'));
const MESHES = { capsule: 1, box: 1, tree: 2 };  // a tree: its trunk and its canopy
const near = (a, b) => a.every((x, i) => Math.abs(x - b[i]) <= 1e-4 * Math.max(1, Math.abs(b[i])));

// The aux panes' obstacle pixels at state s: [{aux, inner, outer}].
const panePixels = (page, s) => page.evaluate((step) => {
  window.sightlineReplay.setStep(step);
  return window.sightlineReplay.paneObstaclePixels(2);
}, s);

const browser = await launchChromium(nodeModules);
try {
  const { page, errors } = await openReplay(browser, shapesPage);
  for (const s of [0, k, trajectory.t.length - 1]) {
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
  // The box occludes the first aux UAV's camera at state k, and only with shapes.
  const withShapes = (await panePixels(page, k))[0];
  await page.screenshot({ path: path.join(artifacts, `shapes_panes_step${k}.png`) });
  check(errors.length === 0, `no console errors (${JSON.stringify(errors)})`);

  const other = await openReplay(browser, basePage);
  const without = (await panePixels(other.page, k))[0];
  check(without.inner === 0 && withShapes.inner > 100,
    `state ${k}: ${withShapes.aux}'s pane has ${withShapes.inner} obstacle pixels inside its circle with the box, ${without.inner} without`);
  check(!(await other.page.$('#sl-show-spheres')), 'no \'sphere sets\' toggle on a page without shapes');
  const none = await other.page.evaluate(() => window.sightlineReplay.shapesDrawn()[0].length);
  check(none === 0 && other.errors.length === 0, `the page without shapes draws none (${none}), no console errors (${JSON.stringify(other.errors)})`);
} finally {
  await browser.close();
}
process.exit(failures === 0 ? 0 : 1);
