// The 3-D scene of one run: world box, moving obstacles (spheres, and shapes with their covering
// sphere sets behind a toggle), UAVs with trails, each aux UAV's FoV
// cone (red while occluded), best viewpoints and the highest-weighted rollouts when the run has
// diagnostics. update(k) shows state k.
import * as THREE from 'three';
import {
  CONE_CLEAR,
  CONE_OCCLUDED,
  FOLIAGE,
  GRID,
  OBSTACLE,
  SHAPE,
  SPHERE_SET,
  TRUNK,
  WORLD_EDGES,
  uavColor,
  weightColor,
} from './colors.js';
import { placeShape, shapeGroup, sphereSetMesh } from './shapes.js';

const UP = new THREE.Vector3(0, 1, 0);
const UAV_RADIUS = 0.25;

// A unit cone with its apex at the origin and its base circle (radius 1) in the plane y = 1.
function unitConeGeometry() {
  const g = new THREE.ConeGeometry(1, 1, 48, 1, true);
  g.translate(0, -0.5, 0);
  g.rotateX(Math.PI);
  return g;
}

function unitCircle() {
  const pts = [];
  for (let i = 0; i < 64; i++) {
    const a = (2 * Math.PI * i) / 64;
    pts.push(new THREE.Vector3(Math.cos(a), 1, Math.sin(a)));
  }
  return new THREE.BufferGeometry().setFromPoints(pts);
}

export class RunView {
  constructor(run) {
    this.run = run;
    this.scene = new THREE.Scene();
    this.layers = { trails: [], cones: [], viewpoints: [], rollouts: [], believed: [], spheres: [] };
    this.addLightsAndWorld();
    this.addObstacles();
    this.addShapes();
    this.addUavs();
    this.addCones();
    this.addBeliefs();
    this.addDiagnostics();
    this.step = -1;
  }

  /// The box holding every UAV position and obstacle of the run: what the camera frames.
  dataBounds() {
    const box = new THREE.Box3();
    const part = new THREE.Box3();
    for (const u of this.run.uavs) box.union(part.setFromArray(u.p));
    for (const o of this.run.obstacles) box.union(part.setFromArray(o.c).expandByScalar(o.radius));
    // Shapes move in straight lines: their boxes at the first and the last state hold them.
    const t = this.run.t;
    for (const [j, s] of this.run.shapes.entries()) {
      for (const tk of [t[0], t[t.length - 1]]) {
        placeShape(this.shapes[j].group, s, tk);
        this.shapes[j].group.updateMatrixWorld(true);
        box.union(part.setFromObject(this.shapes[j].group));
      }
    }
    if (this.step >= 0) this.update(this.step);
    return box;
  }

  addLightsAndWorld() {
    const { min, max } = this.run.world;
    this.center = new THREE.Vector3((min[0] + max[0]) / 2, (min[1] + max[1]) / 2, (min[2] + max[2]) / 2);
    this.size = new THREE.Vector3(max[0] - min[0], max[1] - min[1], max[2] - min[2]);
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(this.center.x + this.size.x, this.center.y - this.size.y, max[2] + this.size.z);
    this.scene.add(sun);
    const box = new THREE.LineSegments(
      new THREE.EdgesGeometry(new THREE.BoxGeometry(this.size.x, this.size.y, this.size.z)),
      new THREE.LineBasicMaterial({ color: WORLD_EDGES }),
    );
    box.position.copy(this.center);
    this.scene.add(box);
    const extent = Math.max(this.size.x, this.size.y);
    const grid = new THREE.GridHelper(extent, Math.round(extent), GRID, GRID);
    grid.rotation.x = Math.PI / 2; // the data is z-up
    grid.position.set(this.center.x, this.center.y, min[2]);
    this.scene.add(grid);
  }

  addObstacles() {
    const material = new THREE.MeshStandardMaterial({ color: OBSTACLE, roughness: 0.85, transparent: true, opacity: 0.8 });
    this.obstacles = this.run.obstacles.map((o) => {
      const mesh = new THREE.Mesh(new THREE.SphereGeometry(o.radius, 40, 20), material);
      this.scene.add(mesh);
      return mesh;
    });
  }

  // Each shape as its true mesh, and its covering spheres as a wireframe in the same group (so
  // they move together), hidden until the 'spheres' layer is turned on.
  addShapes() {
    const solid = (color) => new THREE.MeshStandardMaterial({ color, roughness: 0.85, transparent: true, opacity: 0.8 });
    const materials = { solid: solid(SHAPE), trunk: solid(TRUNK), canopy: solid(FOLIAGE) };
    const wire = new THREE.MeshBasicMaterial({ color: SPHERE_SET, wireframe: true, transparent: true, opacity: 0.4 });
    this.shapes = this.run.shapes.map((s) => {
      const group = shapeGroup(s, materials, 48);
      const spheres = sphereSetMesh(s.spheres, wire);
      spheres.visible = false;
      group.add(spheres);
      this.scene.add(group);
      this.layers.spheres.push(spheres);
      return { group, spheres };
    });
  }

  addUavs() {
    this.uavs = this.run.uavs.map((u, i) => {
      const color = uavColor(i);
      const body = new THREE.Mesh(
        new THREE.SphereGeometry(i === 0 ? UAV_RADIUS * 1.4 : UAV_RADIUS, 20, 12),
        new THREE.MeshStandardMaterial({ color, emissive: color, emissiveIntensity: 0.35 }),
      );
      this.scene.add(body);
      const trailGeometry = new THREE.BufferGeometry();
      trailGeometry.setAttribute('position', new THREE.BufferAttribute(u.p, 3));
      const trail = new THREE.Line(trailGeometry, new THREE.LineBasicMaterial({ color, transparent: true, opacity: 0.8 }));
      trail.frustumCulled = false;
      this.scene.add(trail);
      this.layers.trails.push(trail);
      return { body, trail };
    });
  }

  addCones() {
    const coneGeometry = unitConeGeometry();
    const rimGeometry = unitCircle();
    this.cones = [];
    for (let i = 1; i < this.run.uavs.length; i++) {
      const material = new THREE.MeshBasicMaterial({
        color: CONE_CLEAR, transparent: true, opacity: 0.3, side: THREE.DoubleSide, depthWrite: false,
      });
      const cone = new THREE.Mesh(coneGeometry, material);
      const rim = new THREE.LineLoop(rimGeometry, new THREE.LineBasicMaterial({ color: CONE_CLEAR }));
      cone.add(rim);
      cone.renderOrder = 2;
      this.scene.add(cone);
      this.layers.cones.push(cone);
      this.cones.push({ aux: i, mesh: cone, rim, occluded: false });
    }
  }

  // Each aux UAV's believed obstacles (sensed, not known): ghost spheres in its colour beside the
  // true ones, as many meshes as its largest belief, the unused ones hidden.
  addBeliefs() {
    const sphere = new THREE.SphereGeometry(1, 24, 12);
    this.beliefs = [];
    this.run.uavs.forEach((u, i) => {
      if (!u.believed) return;
      const material = new THREE.MeshBasicMaterial({ color: uavColor(i), wireframe: true, transparent: true, opacity: 0.45 });
      const meshes = [];
      for (let j = 0; j < u.believed.most; j++) {
        const mesh = new THREE.Mesh(sphere, material);
        this.scene.add(mesh);
        this.layers.believed.push(mesh);
        meshes.push(mesh);
      }
      this.beliefs.push({ aux: i, meshes });
    });
  }

  updateBeliefs(k) {
    for (const b of this.beliefs) {
      const { counts, first, entries } = this.run.uavs[b.aux].believed;
      b.meshes.forEach((mesh, j) => {
        const shown = j < counts[k];
        mesh.userData.believed = shown; // the layer toggle keeps this state
        mesh.visible = shown && this.beliefsVisible !== false;
        if (!shown) return;
        const e = 5 * (first[k] + j);
        mesh.position.set(entries[e + 1], entries[e + 2], entries[e + 3]);
        mesh.scale.setScalar(entries[e + 4]);
      });
    }
  }

  addDiagnostics() {
    const diag = this.run.diagnostics;
    this.viewpoints = [];
    this.rollouts = [];
    if (!diag) return;
    for (let i = 1; i < this.run.uavs.length; i++) {
      const marker = new THREE.Mesh(
        new THREE.OctahedronGeometry(0.35),
        new THREE.MeshBasicMaterial({ color: uavColor(i), wireframe: true }),
      );
      this.scene.add(marker);
      this.layers.viewpoints.push(marker);
      this.viewpoints.push({ aux: i, marker });
    }
    diag.uavs.forEach((d, i) => {
      if (!d.rolloutP) return;
      for (let r = 0; r < d.rollouts; r++) {
        const geometry = new THREE.BufferGeometry();
        geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * d.rolloutPoints), 3));
        const line = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: 0xffffff, transparent: true, opacity: 0.9 }));
        line.frustumCulled = false;
        this.scene.add(line);
        this.layers.rollouts.push(line);
        this.rollouts.push({ uav: i, index: r, line });
      }
    });
  }

  setLayerVisible(name, visible) {
    if (name === 'believed') {
      this.beliefsVisible = visible;
      for (const obj of this.layers.believed) obj.visible = visible && obj.userData.believed === true;
      return;
    }
    for (const obj of this.layers[name]) obj.visible = visible;
    if (name === 'cones') this.conesVisible = visible;
  }

  /// State index of this run at time t (runs may differ in dt and length).
  stepAt(t) {
    return Math.min(this.run.states - 1, Math.max(0, Math.round(t / this.run.dt)));
  }

  update(k) {
    this.step = k;
    const run = this.run;
    run.obstacles.forEach((o, j) => this.obstacles[j].position.fromArray(o.c, 3 * k));
    run.shapes.forEach((s, j) => placeShape(this.shapes[j].group, s, run.t[k]));
    run.uavs.forEach((u, i) => {
      this.uavs[i].body.position.fromArray(u.p, 3 * k);
      this.uavs[i].trail.geometry.setDrawRange(0, k + 1);
    });
    const main = this.uavs[0].body.position;
    const tanHalf = Math.tan(run.fovHalfAngle);
    for (const c of this.cones) {
      const apex = this.uavs[c.aux].body.position;
      const axis = new THREE.Vector3().subVectors(main, apex);
      const length = axis.length();
      c.occluded = run.uavs[c.aux].occluded[k] > 0.5;
      const color = c.occluded ? CONE_OCCLUDED : CONE_CLEAR;
      c.mesh.material.color.setHex(color);
      c.mesh.material.opacity = c.occluded ? 0.5 : 0.28;
      c.rim.material.color.setHex(color);
      c.mesh.position.copy(apex);
      c.mesh.quaternion.setFromUnitVectors(UP, length > 1e-9 ? axis.clone().divideScalar(length) : UP);
      const radius = Math.max(length * tanHalf, 1e-6);
      c.mesh.scale.set(radius, Math.max(length, 1e-6), radius);
    }
    this.updateBeliefs(k);
    this.updateDiagnostics(k);
  }

  updateDiagnostics(k) {
    const diag = this.run.diagnostics;
    if (!diag) return;
    const s = Math.min(k, diag.steps - 1); // the last state has no decision: show the one before
    for (const v of this.viewpoints) v.marker.position.fromArray(diag.uavs[v.aux].goal, 3 * s);
    const color = new THREE.Color();
    for (const r of this.rollouts) {
      const d = diag.uavs[r.uav];
      const n = d.rolloutPoints;
      const base = (s * d.rollouts + r.index) * n * 3;
      const attr = r.line.geometry.getAttribute('position');
      attr.array.set(d.rolloutP.subarray(base, base + 3 * n));
      attr.needsUpdate = true;
      let top = 0;
      for (let j = 0; j < d.rollouts; j++) top = Math.max(top, d.rolloutW[s * d.rollouts + j]);
      const w = d.rolloutW[s * d.rollouts + r.index];
      r.line.material.color.copy(weightColor(top > 0 ? w / top : 0, color));
    }
  }

  /// Screen-space bounding boxes (canvas pixels inside `viewport`) of the aux UAVs' cones.
  coneScreenBoxes(camera, viewport) {
    const out = [];
    const p = new THREE.Vector3();
    for (const c of this.cones) {
      c.mesh.updateMatrixWorld(true);
      let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
      const pts = [new THREE.Vector3(0, 0, 0)];
      for (let i = 0; i < 32; i++) {
        const a = (2 * Math.PI * i) / 32;
        pts.push(new THREE.Vector3(Math.cos(a), 1, Math.sin(a)));
      }
      for (const q of pts) {
        p.copy(q).applyMatrix4(c.mesh.matrixWorld).project(camera);
        const x = viewport.x + ((p.x + 1) / 2) * viewport.width;
        const y = viewport.y + ((1 - p.y) / 2) * viewport.height;
        x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y);
      }
      out.push({ aux: this.run.uavs[c.aux].name, occluded: c.occluded, box: { x0, y0, x1, y1 } });
    }
    return out;
  }
}
