// The camera panes against the occlusion flags by pixels, shared by panes_test.mjs (spheres) and
// shapes_test.mjs (shapes): at every state each aux UAV's pane is read back from WebGL, and its
// obstacle pixels inside the pane's inscribed circle (the FoV cone's cross-section) must agree
// with trajectory.json's occlusion flag: an occluded state has obstacle pixels within the circle
// grown by MARGIN pixels, a clear one none within the circle shrunk by MARGIN. The same panes
// turned MISAIM degrees off their axis must disagree, so the comparison can fail.

export const MARGIN = 2;  // pixels at the circle: a body grazing the cone, and the tessellation
export const MISAIM = 10;  // degrees

// Every state's panes: [{aux, occluded, inner, outer}] per state.
async function panesOverRun(page, states) {
  return page.evaluate((n, margin) => {
    const out = [];
    for (let k = 0; k < n; k++) {
      window.sightlineReplay.setStep(k);
      out.push(window.sightlineReplay.paneObstaclePixels(margin));
    }
    return out;
  }, states, MARGIN);
}

// Disagreements between the pixels and the flags, the occluded and clear states of each aux UAV,
// and the margins the agreeing states kept.
function compare(aux, states) {
  let disagree = 0, minOccludedPixels = Infinity, maxClearPixels = 0;
  const occluded = aux.map(() => 0), clear = aux.map(() => 0), examples = [];
  states.forEach((panes, k) => panes.forEach((p, j) => {
    const flag = aux[j].occluded[k];
    const ok = flag ? p.outer > 0 : p.inner === 0;
    if (flag) occluded[j]++, minOccludedPixels = Math.min(minOccludedPixels, p.inner);
    else clear[j]++, maxClearPixels = Math.max(maxClearPixels, p.outer);
    if (!ok && examples.length < 5) examples.push(`state ${k} ${p.aux}: flag ${flag}, pixels ${p.inner}/${p.outer}`);
    if (!ok) disagree++;
  }));
  return { disagree, occluded, clear, minOccludedPixels, maxClearPixels, examples };
}

// Checks (with `check(cond, what)`) that the page's panes agree with the trajectory's flags at
// every state and that the misaimed control disagrees; returns the aimed comparison, its
// per-UAV counts of occluded and clear states for the caller's own checks.
export async function checkPanesAgainstFlags(page, trajectory, check) {
  const n = trajectory.t.length, aux = trajectory.uavs.slice(1);
  const aimed = compare(aux, await panesOverRun(page, n));
  check(aimed.disagree === 0, `pixels agree with trajectory.json's flags at all ${n} states x ${aux.length} panes within ${MARGIN} px ` +
    `(fewest obstacle pixels inside at an occluded state ${aimed.minOccludedPixels}, most near the circle at a clear one ` +
    `${aimed.maxClearPixels}) ${aimed.examples.join('; ')}`);
  await page.evaluate((d) => window.sightlineReplay.setPaneMisaim(d), MISAIM);
  const misaimed = compare(aux, await panesOverRun(page, n));
  check(misaimed.disagree > 0, `misaimed by ${MISAIM} degrees, the comparison fails: ${misaimed.disagree} disagreements`);
  await page.evaluate(() => window.sightlineReplay.setPaneMisaim(0));
  return aimed;
}
