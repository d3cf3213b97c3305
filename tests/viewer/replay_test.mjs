// Opens replay pages in headless Chromium (Debian's /usr/bin/chromium through puppeteer-core) and
// checks what they draw. Runs every check; exits non-zero if any failed.
//
// Usage: node replay_test.mjs NODE_MODULES ARTIFACT_DIR TRAJECTORY_JSON REPLAY_HTML COMPARE_HTML LEFT_JSON
//   REPLAY_HTML replays the run of TRAJECTORY_JSON (with diagnostics); COMPARE_HTML shows the
//   run of LEFT_JSON on the left and that run on the right.
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { VIEWPORT, launchChromium, middleOfLongest, occludedStep as longestOccluded, readTrajectory } from '../../viewer/browser.mjs';

const [nodeModules, artifacts, trajectoryPath, replayPage, comparePage, leftPath] = process.argv.slice(2);
let failures = 0;
function check(cond, what) {
  console.error(`replay_test.mjs: ${cond ? 'ok' : 'FAIL'}: ${what}`);
  if (!cond) failures++;
  return cond;
}

const trajectory = readTrajectory(trajectoryPath);
const aux = trajectory.uavs.slice(1);
const n = trajectory.t.length;
const occludedStep = longestOccluded(trajectory);
const clearStep = middleOfLongest(n, (k) => aux.every((u) => !u.occluded[k]));
if (!check(occludedStep >= 0 && clearStep >= 0, `trajectory has occluded (${occludedStep}) and clear (${clearStep}) steps`))
  process.exit(1);

async function open(browser, file) {
  const page = await browser.newPage();
  await page.setViewport(VIEWPORT);
  const errors = [];
  const requests = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.setRequestInterception(true);
  const url = pathToFileURL(path.resolve(file)).href;
  page.on('request', (r) => {
    // The page itself, and the test's own data: image of a screenshot; nothing else.
    if (r.url() === url || r.url().startsWith('data:')) return r.continue();
    requests.push(r.url());
    return r.abort();
  });
  await page.goto(url, { waitUntil: 'load' });
  await page.waitForFunction(() => window.sightlineReplay && window.sightlineReplay.ready, { timeout: 30000 });
  return { page, errors, requests };
}

// Drives the page to step k and screenshots the 3-D views; counts red and teal pixels of the
// screenshot (decoded by the browser) in the whole canvas and in each cone's screen box.
async function shoot(page, k, name) {
  const step = await page.evaluate((s) => window.sightlineReplay.setStep(s), k);
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const views = await page.$('#sl-views');
  const origin = await views.boundingBox();
  const file = path.join(artifacts, `${name}.png`);
  const shot = Buffer.from(await views.screenshot({ type: 'png' }));
  fs.writeFileSync(file, shot);
  const png = shot.toString('base64');
  const boxes = await page.evaluate(() => window.sightlineReplay.coneScreenBoxes());
  const viewports = await page.evaluate(() => window.sightlineReplay.viewports());
  const counts = await page.evaluate(async (b64, boxes, viewports, origin) => {
    // Red as the page draws occluded cones (pure red blended over the scene), and the teal of
    // clear cones; nothing else on the canvas has these hues.
    const kind = (r, g, b) => (r > 100 && r > 1.8 * g && r > 1.8 * b ? 'red'
      : g > 90 && b > 80 && g > 1.4 * r && b > 1.3 * r ? 'teal' : null);
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width;
    c.height = img.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const px = ctx.getImageData(0, 0, c.width, c.height).data;
    const scale = img.width / origin.width; // device pixels per CSS pixel
    const count = (x0, y0, x1, y1) => {
      const out = { red: 0, teal: 0 };
      const xa = Math.max(0, Math.floor(x0 * scale)), xb = Math.min(c.width, Math.ceil(x1 * scale));
      const ya = Math.max(0, Math.floor(y0 * scale)), yb = Math.min(c.height, Math.ceil(y1 * scale));
      for (let y = ya; y < yb; y++)
        for (let x = xa; x < xb; x++) {
          const i = 4 * (y * c.width + x);
          const k = kind(px[i], px[i + 1], px[i + 2]);
          if (k) out[k]++;
        }
      return out;
    };
    return {
      all: count(0, 0, origin.width, origin.height),
      views: viewports.map((v) => count(v.x, v.y, v.x + v.width, v.y + v.height)),
      cones: boxes.map((run) => run.map((cone) => ({ ...cone, ...count(cone.box.x0, cone.box.y0, cone.box.x1, cone.box.y1) }))),
    };
  }, png, boxes, viewports, origin);
  const slider = await page.$eval('#sl-slider', (e) => Number(e.value));
  const time = await page.$eval('#sl-time', (e) => e.textContent);
  return { step, slider, time, counts, file };
}

const browser = await launchChromium(nodeModules);
try {
  // The single-run page.
  const { page, errors, requests } = await open(browser, replayPage);
  const steps = await page.evaluate(() => window.sightlineReplay.steps);
  check(steps === n, `page has ${steps} steps, trajectory.json ${n}`);
  for (const [k, name] of [[occludedStep, 'occluded'], [clearStep, 'clear']]) {
    const s = await shoot(page, k, `replay_${name}_step${k}`);
    const tText = trajectory.t[k].toFixed(2);
    check(s.step === k && s.slider === k, `${name} step ${k}: page step ${s.step}, slider ${s.slider}`);
    check(s.time.includes(`t = ${tText} s`), `${name} step ${k}: time label '${s.time}' shows t = ${tText} s`);
    const cones = s.counts.cones[0];
    for (const c of cones) {
      const want = aux.find((u) => u.name === c.aux).occluded[k];
      check(c.occluded === want, `${name} step ${k}: ${c.aux} drawn ${c.occluded ? 'occluded' : 'clear'}, trajectory.json says ${want}`);
      if (want) check(c.red > 150, `${name} step ${k}: ${c.aux}'s cone box holds ${c.red} red pixels (> 150)`);
      else check(c.teal > 150, `${name} step ${k}: ${c.aux}'s cone box holds ${c.teal} teal pixels (> 150)`);
    }
    // Red on the 3-D canvas is the occluded cones' (the camera panes below take a third of the height).
    if (name === 'occluded') check(s.counts.all.red > 150, `occluded step ${k}: ${s.counts.all.red} red pixels on the canvas (> 150)`);
    else check(s.counts.all.red < 10, `clear step ${k}: ${s.counts.all.red} red pixels on the canvas (< 10)`);
    const panel = await page.$$eval('#sl-panel tr[data-uav] .sl-los', (tds) => tds.map((td) => td.textContent));
    check(panel.length === aux.length && panel.every((text, i) => text.startsWith(aux[i].occluded[k] ? 'occluded' : 'clear')),
      `${name} step ${k}: panel says ${JSON.stringify(panel)}`);
    // Active tasks by priority in each UAV's stack, named from the file: no_los's aux UAVs run
    // collision, distance, reach; the main UAV collision, reach (the reach task is always active).
    const tasks = await page.$$eval('#sl-panel .sl-tasks', (tds) => tds.map((td) => td.textContent));
    check(tasks.length === aux.length + 1 && tasks[0].endsWith('2 reach') && !tasks.some((t) => t.includes('los')) &&
      tasks.slice(1).every((t) => t.endsWith('3 reach') && t.includes('2 distance')),
      `${name} step ${k}: active tasks ${JSON.stringify(tasks)}`);
  }
  // Playing advances the step.
  await page.evaluate(() => { window.sightlineReplay.setStep(0); window.sightlineReplay.play(); });
  await new Promise((r) => setTimeout(r, 1500));
  const played = await page.evaluate(() => { const k = window.sightlineReplay.getStep(); window.sightlineReplay.pause(); return k; });
  check(played > 0, `play advanced to step ${played}`);
  check(errors.length === 0, `no console errors (${JSON.stringify(errors)})`);
  check(requests.length === 0, `no requests leave the page (${JSON.stringify(requests)})`);

  // The side-by-side page: two views in step, the right one is the run above.
  const cmp = await open(browser, comparePage);
  const labels = await cmp.page.$$eval('.sl-view-label', (els) => els.map((e) => e.textContent));
  check(labels.length === 2, `compare page shows two views (${JSON.stringify(labels)})`);
  const s = await shoot(cmp.page, occludedStep, `compare_step${occludedStep}`);
  check(s.slider === occludedStep, `compare page: slider on step ${s.slider}`);
  const left = readTrajectory(leftPath);
  const leftOccluded = left.uavs.slice(1).some((u) => u.occluded[occludedStep]);
  const leftRed = s.counts.views[0].red;
  check(leftOccluded ? leftRed > 150 : leftRed < 10,
    `compare page: the left view (${leftOccluded ? 'occluded' : 'clear'} at this step) has ${leftRed} red pixels`);
  const right = s.counts.cones[1];
  check(right.some((c) => c.occluded && c.red > 150), `compare page: the right view's occluded cone is red (${JSON.stringify(right.map((c) => [c.aux, c.occluded, c.red]))})`);
  check(cmp.errors.length === 0, `compare page: no console errors (${JSON.stringify(cmp.errors)})`);
  check(cmp.requests.length === 0, `compare page: no requests leave the page (${JSON.stringify(cmp.requests)})`);
} finally {
  await browser.close();
}
process.exit(failures === 0 ? 0 : 1);
