// The replay page's frame time with and without the camera panes, side by side: in headless
// Chromium (software WebGL, SwiftShader: no GPU), the page's frameTimes hook draws FRAMES steps
// with the panes and FRAMES without, interleaved, each waited for with a one-pixel read, and
// prints the medians (and the panes' share) as JSON. Timings are the machine's: quote ratios.
// Usage: node bench/replay_frame_time.mjs NODE_MODULES PAGE.html [FRAMES]
//   (NODE_MODULES: build/viewer/node_modules; PAGE.html: written by `sightline replay`)
import { VIEWPORT, launchChromium, openReplay } from '../viewer/browser.mjs';

const [nodeModules, page, framesArg] = process.argv.slice(2);
const frames = Number(framesArg || 40);
const browser = await launchChromium(nodeModules);
try {
  const { page: tab } = await openReplay(browser, page);
  const t = await tab.evaluate((n) => window.sightlineReplay.frameTimes(n), frames);
  console.log(JSON.stringify({ viewport: VIEWPORT, frames, renderer: 'software WebGL (SwiftShader)',
    median_ms: { with_panes: t.withPanes, panes_alone: t.panes, without_panes: t.withoutPanes } }));
} finally {
  await browser.close();
}
