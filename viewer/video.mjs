// Renders a replay page frame by frame in headless Chromium for `sightline replay --video` and
// `--frames`: frame i shows time i / FPS (the state nearest it), from 0 to the run's end, at
// WIDTH x HEIGHT. Writes DIR/frame_000000.png, ... and DIR/frames.json ({fps, width, height,
// frames: [{t, step}]}), and prints "frame I N" on stdout after each.
// Usage: node video.mjs NODE_MODULES PAGE.html DIR FPS WIDTH HEIGHT
import fs from 'node:fs';
import path from 'node:path';
import { launchChromium, openReplay } from './browser.mjs';

const [nodeModules, page, dir, fpsArg, widthArg, heightArg] = process.argv.slice(2);
const fps = Number(fpsArg), width = Number(widthArg), height = Number(heightArg);
const browser = await launchChromium(nodeModules, { width, height });
try {
  const { page: tab } = await openReplay(browser, page, { width, height });
  const duration = await tab.evaluate(() => window.sightlineReplay.duration);
  const count = Math.floor(duration * fps + 1e-9) + 1;
  const frames = [];
  for (let i = 0; i < count; i++) {
    const t = i / fps;
    const step = await tab.evaluate((s) => window.sightlineReplay.setTime(s), t);
    await tab.screenshot({ path: path.join(dir, `frame_${String(i).padStart(6, '0')}.png`) });
    frames.push({ t, step });
    process.stdout.write(`frame ${i + 1} ${count}\n`);
  }
  fs.writeFileSync(path.join(dir, 'frames.json'), JSON.stringify({ fps, width, height, frames }) + '\n');
} finally {
  await browser.close();
}
