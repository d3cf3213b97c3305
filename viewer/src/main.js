// The replay page: one or two runs side by side in one WebGL canvas (a viewport each, one shared
// orbit camera), each aux UAV's camera pane under them, a time slider that keeps them in step,
// play/pause and speed, and the side panel.
// window.sightlineReplay is a small hook for scripts (the browser test drives the page with it).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { readPageData } from './data.js';
import { RunView } from './run_view.js';
import { RunPanel } from './panel.js';
import { PaneStrip } from './camera_panes.js';
import { BACKGROUND } from './colors.js';
import { injectStyle } from './style.js';

function el(tag, attrs = {}, text = '') {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}

class Replay {
  constructor(runs) {
    this.runs = runs;
    // The slider walks the run with the most states; every run shows its state nearest in time.
    this.clock = runs.reduce((a, b) => (b.states > a.states ? b : a));
    this.steps = this.clock.states;
    this.step = 0;
    this.playing = false;
    this.speed = 1;
    this.buildLayout();
    this.views = runs.map((r) => new RunView(r));
    this.strip = new PaneStrip(this.panesEl, runs);
    this.panels = runs.map((r, i) => new RunPanel(this.panel, r, i));
    this.panel.appendChild(this.legend);
    this.buildRenderer();
    this.setStep(0);
    this.last = performance.now();
    this.elapsed = 0;
    requestAnimationFrame((t) => this.frame(t));
  }

  buildLayout() {
    const root = el('div', { id: 'sl-root' });
    this.viewsEl = el('div', { id: 'sl-views' });
    this.panesEl = el('div', { id: 'sl-panes' });
    this.panel = el('aside', { id: 'sl-panel' });
    const controls = el('div', { id: 'sl-controls' });
    this.playButton = el('button', { id: 'sl-play', type: 'button' }, 'Play');
    this.playButton.addEventListener('click', () => (this.playing ? this.pause() : this.play()));
    this.slider = el('input', { id: 'sl-slider', type: 'range', min: '0', max: String(this.steps - 1), step: '1', value: '0' });
    this.slider.addEventListener('input', () => {
      this.pause();
      this.setStep(Number(this.slider.value));
    });
    this.timeLabel = el('span', { id: 'sl-time' });
    const speed = el('select', { id: 'sl-speed' });
    for (const s of [0.25, 0.5, 1, 2, 4, 8]) {
      const o = el('option', { value: String(s) }, `${s}×`);
      if (s === 1) o.selected = true;
      speed.appendChild(o);
    }
    speed.addEventListener('change', () => (this.speed = Number(speed.value)));
    controls.append(this.playButton, this.slider, this.timeLabel, el('span', {}, 'speed'), speed);
    this.toggles = {};
    const layers = [['panes', 'camera panes'], ['trails', 'trails'], ['cones', 'FoV cones'], ['viewpoints', 'viewpoints'],
      ['rollouts', 'rollouts']];
    if (this.runs.some((r) => r.uavs.some((u) => u.believed))) layers.push(['believed', 'believed obstacles']);
    // The shapes' covering spheres would hide the shapes: shown on request.
    if (this.runs.some((r) => r.shapes.length > 0)) layers.push(['spheres', 'sphere sets', false]);
    for (const [name, label, shown = true] of layers) {
      const box = el('input', { type: 'checkbox', id: `sl-show-${name}` });
      box.checked = shown;
      box.addEventListener('change', () => {
        if (name === 'panes') this.strip.setVisible(box.checked);
        else for (const v of this.views) v.setLayerVisible(name, box.checked);
        this.render();
      });
      const lab = el('label');
      lab.append(box, document.createTextNode(` ${label}`));
      controls.appendChild(lab);
      this.toggles[name] = box;
    }
    this.legend = el('p', { class: 'sl-muted' },
      'Drag to orbit, scroll to zoom, right-drag to pan. Space: play/pause; ←/→: one step. ' +
      'Cones: each aux UAV\'s field of view toward the main UAV, red while occluded. ' +
      'Camera panes: what each aux UAV\'s camera sees (the circle inscribed in a pane is its field of view), ' +
      'framed red while occluded. ' +
      'Rollouts: the highest-weighted samples, blue (low weight) to yellow (high). ' +
      'Believed obstacles (sensed runs): each aux UAV\'s belief as wireframe spheres in its colour. ' +
      'Shapes: boxes and capsules in grey, trees with a green canopy; sphere sets: the spheres the ' +
      'controllers see for each shape, as wireframes.');
    root.append(this.viewsEl, this.panel, this.panesEl, controls);
    document.body.appendChild(root);
    this.labels = this.runs.map((r) => {
      const label = el('div', { class: 'sl-view-label' }, r.label);
      this.viewsEl.appendChild(label);
      return label;
    });
    window.addEventListener('keydown', (e) => {
      if (e.target instanceof HTMLSelectElement) return;
      if (e.code === 'Space') { e.preventDefault(); this.playing ? this.pause() : this.play(); }
      if (e.code === 'ArrowRight') { this.pause(); this.setStep(this.step + 1); }
      if (e.code === 'ArrowLeft') { this.pause(); this.setStep(this.step - 1); }
    });
  }

  buildRenderer() {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setClearColor(BACKGROUND);
    this.renderer.setScissorTest(true);
    this.viewsEl.prepend(this.renderer.domElement);
    // Frame where things happen (every run's UAVs and obstacles), seen from the front left, above.
    const bounds = this.views.reduce((box, v) => box.union(v.dataBounds()), new THREE.Box3());
    const center = bounds.getCenter(new THREE.Vector3());
    const radius = Math.max(bounds.getSize(new THREE.Vector3()).length() / 2, 1);
    const fov = 45;
    const distance = (1.05 * radius) / Math.sin(THREE.MathUtils.degToRad(fov / 2));
    this.camera = new THREE.PerspectiveCamera(fov, 1, 0.05, distance * 20);
    this.camera.up.set(0, 0, 1);
    const from = new THREE.Vector3(-0.55, -0.65, 0.52).normalize().multiplyScalar(distance);
    this.camera.position.copy(center).add(from);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.copy(center);
    this.controls.update();
    this.controls.addEventListener('change', () => this.render());
    new ResizeObserver(() => this.render()).observe(this.viewsEl);
  }

  setStep(k) {
    this.step = Math.min(this.steps - 1, Math.max(0, Math.round(k)));
    this.slider.value = String(this.step);
    const t = this.clock.t[this.step];
    this.timeLabel.textContent = `t = ${t.toFixed(2)} s  (step ${this.step})`;
    const steps = this.views.map((v, i) => {
      const s = v.stepAt(t);
      v.update(s);
      this.panels[i].update(s);
      return s;
    });
    this.strip.update(steps);
    this.render();
  }

  play() {
    if (this.step >= this.steps - 1) this.setStep(0);
    this.playing = true;
    this.elapsed = this.step * this.clock.dt;
    this.playButton.textContent = 'Pause';
  }

  pause() {
    this.playing = false;
    this.playButton.textContent = 'Play';
  }

  frame(now) {
    const wall = Math.min(0.25, (now - this.last) / 1000);
    this.last = now;
    if (this.playing) {
      this.elapsed += wall * this.speed;
      const k = Math.floor(this.elapsed / this.clock.dt + 1e-9);
      if (k >= this.steps - 1) {
        this.setStep(this.steps - 1);
        this.pause();
      } else if (k !== this.step) {
        this.setStep(k);
      }
    }
    requestAnimationFrame((t) => this.frame(t));
  }

  viewports() {
    const w = this.viewsEl.clientWidth;
    const h = this.viewsEl.clientHeight;
    const n = this.views.length;
    return this.views.map((_, i) => ({ x: Math.floor((i * w) / n), y: 0, width: Math.floor(w / n), height: h }));
  }

  render() {
    const w = this.viewsEl.clientWidth;
    const h = this.viewsEl.clientHeight;
    if (w === 0 || h === 0) return;
    // The canvas fills the views by CSS; its drawing buffer follows.
    const size = this.renderer.getSize(new THREE.Vector2());
    if (size.x !== w || size.y !== h) this.renderer.setSize(w, h, false);
    const ports = this.viewports();
    this.camera.aspect = ports[0].width / ports[0].height;
    this.camera.updateProjectionMatrix();
    ports.forEach((vp, i) => {
      // WebGL's viewport origin is the bottom left; the ports here are full height.
      this.renderer.setViewport(vp.x, 0, vp.width, vp.height);
      this.renderer.setScissor(vp.x, 0, vp.width, vp.height);
      this.renderer.render(this.views[i].scene, this.camera);
      this.labels[i].style.left = `${vp.x + 8}px`;
    });
    this.strip.render();
  }
}

function main() {
  injectStyle();
  const replay = new Replay(readPageData());
  window.sightlineReplay = {
    steps: replay.steps,
    runs: replay.runs.map((r) => r.label),
    setStep(k) {
      replay.pause();
      replay.setStep(k);
      return replay.step;
    },
    getStep: () => replay.step,
    /// The slider's run from its first state to its last, in seconds.
    duration: (replay.steps - 1) * replay.clock.dt,
    /// Shows the state of the slider's run nearest time t (s); returns its index.
    setTime(t) {
      replay.pause();
      replay.setStep(Math.round(t / replay.clock.dt));
      return replay.step;
    },
    play: () => replay.play(),
    pause: () => replay.pause(),
    /// Per run, the aux UAVs' cones as drawn: occluded or not, and their box in CSS pixels.
    coneScreenBoxes: () => replay.viewports().map((vp, i) => replay.views[i].coneScreenBoxes(replay.camera, vp)),
    /// Each run's part of the canvas, in CSS pixels.
    viewports: () => replay.viewports(),
    /// Per run and sensed aux UAV, the believed obstacles drawn now: [x, y, z, radius] each.
    believedDrawn: () => replay.views.map((v) => v.beliefs.map((b) => ({
      aux: v.run.uavs[b.aux].name,
      spheres: b.meshes.filter((m) => m.visible).map((m) => [m.position.x, m.position.y, m.position.z, m.scale.x]),
    }))),
    /// Per run, each shape as drawn: its type, its meshes in the 3-D view and in the run's camera
    /// panes, its offset from t = 0 (velocity * t), and its covering spheres drawn (0 while hidden).
    shapesDrawn: () => replay.views.map((v, r) => v.run.shapes.map((s, j) => {
      const { group, spheres } = v.shapes[j];
      const meshes = group.children.filter((c) => c !== spheres && c.isMesh && c.visible).length;
      return {
        type: s.type,
        meshes,
        paneMeshes: replay.strip.panes[r].shapes[j].children.filter((c) => c.isMesh).length,
        offset: group.position.toArray(),
        paneOffset: replay.strip.panes[r].shapes[j].position.toArray(),
        spheres: spheres.visible ? spheres.count : 0,
      };
    })),
    /// Per pane (run, aux UAV): the occlusion its frame shows and its obstacle pixels inside the
    /// inscribed circle shrunk and grown by `margin` pixels, read back from WebGL.
    paneObstaclePixels: (margin) => replay.strip.obstaclePixels(margin),
    /// Each pane's square in CSS pixels (from its canvas's bottom left).
    paneViewports: () => replay.strip.viewports(),
    /// Turns every pane camera `deg` degrees off its axis (a test fixture; 0 aims it again).
    setPaneMisaim(deg) {
      replay.strip.setMisaim(deg);
      replay.setStep(replay.step);
    },
    /// Median milliseconds of `frames` steps drawn, each waited for with a one-pixel read, over
    /// interleaved frames: the whole page with the panes, the panes' share of it, and the page
    /// without them (its 3-D views then take the panes' room).
    frameTimes(frames) {
      const gl = replay.renderer.getContext(), paneGl = replay.strip.renderer.getContext();
      const one = new Uint8Array(4);
      const sync = (c) => c.readPixels(0, 0, 1, 1, c.RGBA, c.UNSIGNED_BYTE, one);
      const times = { withPanes: [], panes: [], withoutPanes: [] };
      const shown = replay.strip.visible;
      for (let f = 0; f < 2 * frames; f++) {
        const panes = f % 2 === 0;
        replay.strip.setVisible(panes);
        const t0 = performance.now();
        replay.setStep((f * 7) % replay.steps);  // updates every view and renders
        sync(gl);
        if (!panes) {
          times.withoutPanes.push(performance.now() - t0);
          continue;
        }
        sync(paneGl);
        times.withPanes.push(performance.now() - t0);
        const t1 = performance.now();
        replay.strip.render();
        sync(paneGl);
        times.panes.push(performance.now() - t1);
      }
      replay.strip.setVisible(shown);
      replay.render();
      const median = (xs) => xs.sort((a, b) => a - b)[Math.floor(xs.length / 2)];
      return Object.fromEntries(Object.entries(times).map(([k, xs]) => [k, median(xs)]));
    },
    ready: true,
  };
}

main();
