// What each aux UAV's camera sees: a square perspective view from the aux UAV toward the main
// UAV (the optical axis of the model's FoV cone), its field of view the scenario's full aperture,
// its far plane at the main UAV's distance, in flat unlit colours without antialiasing. So the
// pane's inscribed circle is the cone's cross-section, and an obstacle's pixels fall inside it
// exactly when the cone meets the obstacle (up to a pixel at the circle and the spheres'
// tessellation): the browser test compares them with trajectory.json's occlusion flags.
import * as THREE from 'three';
import { PANE_GROUND, PANE_OBSTACLE, PANE_SKY, uavColor } from './colors.js';
import { vec3At } from './data.js';
import { placeShape, shapeGroup } from './shapes.js';

const NEAR_M = 0.01;
const UAV_RADIUS = 0.25;
const Z_UP = new THREE.Vector3(0, 0, 1);
const Y_UP = new THREE.Vector3(0, 1, 0);

export class CameraPanes {
  /// `run` as data.js loads it; one pane per aux UAV.
  constructor(run) {
    this.run = run;
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(PANE_SKY);
    // Finely tessellated, so a silhouette is within a pixel of the sphere's at the usual ranges.
    const obstacle = new THREE.MeshBasicMaterial({ color: PANE_OBSTACLE, side: THREE.DoubleSide });
    this.obstacles = run.obstacles.map((o) => {
      const mesh = new THREE.Mesh(new THREE.SphereGeometry(o.radius, 96, 48), obstacle);
      this.scene.add(mesh);
      return mesh;
    });
    // Shapes occlude as they are, in the obstacles' colour (trunk and canopy alike), as finely
    // tessellated as the spheres.
    const shapeMaterials = { solid: obstacle, trunk: obstacle, canopy: obstacle };
    this.shapes = run.shapes.map((s) => {
      const group = shapeGroup(s, shapeMaterials, 96);
      this.scene.add(group);
      return group;
    });
    this.uavs = run.uavs.map((u, i) => {
      const mesh = new THREE.Mesh(new THREE.SphereGeometry(i === 0 ? UAV_RADIUS * 1.4 : UAV_RADIUS, 32, 16),
        new THREE.MeshBasicMaterial({ color: uavColor(i) }));
      this.scene.add(mesh);
      return mesh;
    });
    const lo = run.world.min, hi = run.world.max;
    const span = 3 * Math.max(hi[0] - lo[0], hi[1] - lo[1]);
    const ground = new THREE.Mesh(new THREE.PlaneGeometry(span, span), new THREE.MeshBasicMaterial({ color: PANE_GROUND }));
    ground.position.set((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]);
    this.scene.add(ground);
    this.cameras = run.uavs.slice(1).map(() => new THREE.PerspectiveCamera(
      THREE.MathUtils.radToDeg(2 * run.fovHalfAngle), 1, NEAR_M, 1));
    this.misaimRad = 0;
  }

  get count() {
    return this.cameras.length;
  }

  /// Places every body at state k and aims each aux camera at the main UAV.
  update(k) {
    const run = this.run;
    run.obstacles.forEach((o, j) => this.obstacles[j].position.fromArray(o.c, 3 * k));
    run.shapes.forEach((s, j) => placeShape(this.shapes[j], s, run.t[k]));
    run.uavs.forEach((u, i) => this.uavs[i].position.fromArray(u.p, 3 * k));
    const main = new THREE.Vector3(...vec3At(run.uavs[0].p, k));
    this.cameras.forEach((camera, j) => {
      const apex = new THREE.Vector3(...vec3At(run.uavs[j + 1].p, k));
      const axis = new THREE.Vector3().subVectors(main, apex);
      const length = axis.length();
      camera.position.copy(apex);
      // z up, unless the camera looks (nearly) straight up or down, as the top view does.
      camera.up.copy(Math.abs(axis.z) > 0.999 * length ? Y_UP : Z_UP);
      camera.lookAt(length > 1e-9 ? main : apex.clone().add(Y_UP));
      if (this.misaimRad) camera.rotateY(this.misaimRad);  // a test fixture: aimed off the axis
      camera.far = Math.max(length, 2 * NEAR_M);
      camera.updateProjectionMatrix();
    });
  }

  /// Renders pane j into the renderer's current viewport (its own aux UAV's body is not drawn:
  /// the camera sits inside it).
  render(renderer, j) {
    const own = this.uavs[j + 1];
    own.visible = false;
    renderer.render(this.scene, this.cameras[j]);
    own.visible = true;
  }
}

/// Obstacle pixels of a square pane read back from WebGL (RGBA rows, `size` x `size`), inside the
/// inscribed circle shrunk and grown by `margin` pixels: [inner, outer].
export function obstaclePixelsInCircle(pixels, size, margin) {
  const want = [(PANE_OBSTACLE >> 16) & 255, (PANE_OBSTACLE >> 8) & 255, PANE_OBSTACLE & 255];  // sRGB, as drawn
  const c = size / 2, inner = (c - margin) ** 2, outer = (c + margin) ** 2;
  let nIn = 0, nOut = 0;
  for (let y = 0; y < size; y++) {
    for (let x = 0; x < size; x++) {
      const i = 4 * (y * size + x);
      const d = Math.abs(pixels[i] - want[0]) + Math.abs(pixels[i + 1] - want[1]) + Math.abs(pixels[i + 2] - want[2]);
      if (d > 24) continue;
      const r2 = (x + 0.5 - c) ** 2 + (y + 0.5 - c) ** 2;
      if (r2 <= inner) nIn++;
      if (r2 <= outer) nOut++;
    }
  }
  return [nIn, nOut];
}

function el(tag, attrs = {}, text = '') {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}

/// The strip under the 3-D views: a pane per run and aux UAV, all drawn by one WebGL renderer
/// (without antialiasing, unlike the 3-D views') into its canvas behind the panes' frames.
export class PaneStrip {
  constructor(container, runs) {
    this.container = container;
    this.panes = runs.map((run) => new CameraPanes(run));
    this.frames = [];
    this.renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setScissorTest(true);
    this.renderer.domElement.classList.add('sl-pane-canvas');
    container.appendChild(this.renderer.domElement);
    runs.forEach((run, r) => {
      run.uavs.slice(1).forEach((u, j) => {
        const frame = el('div', { class: 'sl-pane', 'data-run': String(r), 'data-aux': u.name });
        frame.appendChild(el('div', { class: 'sl-pane-fov' }));  // the inscribed circle: the FoV cone
        frame.appendChild(el('span', { class: 'sl-pane-label' }, runs.length > 1 ? `${u.name} · ${run.label}` : `${u.name} camera`));
        container.appendChild(frame);
        this.frames.push({ run: r, aux: j, frame, occluded: false });
      });
    });
    this.visible = true;
  }

  setVisible(visible) {
    this.visible = visible;
    this.container.style.display = visible ? '' : 'none';
  }

  /// Square panes as large as fit in one row, at most 260 px: four are 260 px at 1280 px wide.
  layout() {
    const gap = 8;
    const width = this.container.clientWidth;
    const size = Math.max(96, Math.min(260, Math.floor((width - gap * (this.frames.length + 1)) / this.frames.length) - 6));
    for (const f of this.frames) {
      f.frame.style.width = `${size}px`;
      f.frame.style.height = `${size}px`;
    }
    return size;
  }

  /// Shows each run's state `steps[r]`: bodies, cameras and the occluded frames.
  update(steps) {
    this.panes.forEach((p, r) => p.update(steps[r]));
    for (const f of this.frames) {
      const run = this.panes[f.run].run;
      f.occluded = run.uavs[f.aux + 1].occluded[steps[f.run]] > 0.5;
      f.frame.classList.toggle('sl-pane-occluded', f.occluded);
    }
  }

  /// Each pane's square in the canvas, in CSS pixels from the canvas's bottom left (WebGL's).
  viewports() {
    const box = this.renderer.domElement.getBoundingClientRect();
    return this.frames.map((f) => {
      const r = f.frame.getBoundingClientRect();
      const border = f.frame.clientLeft;
      const size = f.frame.clientWidth;
      return { x: r.left - box.left + border, y: box.bottom - (r.top + border + size), size };
    });
  }

  render() {
    if (!this.visible) return;
    this.layout();
    const w = this.container.clientWidth, h = this.container.clientHeight;
    if (w === 0 || h === 0) return;
    const current = this.renderer.getSize(new THREE.Vector2());
    if (current.x !== w || current.y !== h) this.renderer.setSize(w, h, false);
    this.renderer.setScissor(0, 0, w, h);
    this.renderer.setClearColor(0x11151c);
    this.renderer.clear();
    this.viewports().forEach((vp, i) => {
      const f = this.frames[i];
      this.renderer.setViewport(vp.x, vp.y, vp.size, vp.size);
      this.renderer.setScissor(vp.x, vp.y, vp.size, vp.size);
      this.panes[f.run].render(this.renderer, f.aux);
    });
  }

  /// Renders, reads every pane back and counts its obstacle pixels in the inscribed circle shrunk
  /// and grown by `margin` pixels: what the browser test compares with the occlusion flags.
  obstaclePixels(margin) {
    this.render();
    const gl = this.renderer.getContext();
    const ratio = this.renderer.getPixelRatio();
    return this.viewports().map((vp, i) => {
      const size = Math.round(vp.size * ratio);
      const pixels = new Uint8Array(4 * size * size);
      gl.readPixels(Math.round(vp.x * ratio), Math.round(vp.y * ratio), size, size, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
      const [inner, outer] = obstaclePixelsInCircle(pixels, size, margin);
      const f = this.frames[i];
      return { run: f.run, aux: this.panes[f.run].run.uavs[f.aux + 1].name, occluded: f.occluded, size, inner, outer };
    });
  }

  setMisaim(deg) {
    for (const p of this.panes) p.misaimRad = THREE.MathUtils.degToRad(deg);
  }
}
