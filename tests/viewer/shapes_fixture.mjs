// Writes trajectory.json fixtures with obstacle shapes from a real run's file: a capsule, a tree
// and a box (in that order) with covering sphere sets, the box moving so that at state K it sits
// midway between the first aux UAV and the main UAV (on that camera's optical axis, at a state
// where the run's spheres leave it clear), and copies with one bad value each.
//
// Usage: node shapes_fixture.mjs BASE_TRAJECTORY_JSON OUT_DIR
//   OUT_DIR/shapes/trajectory.json, OUT_DIR/shapes/fixture.json ({k, bad: {dir: json path}}) and
//   OUT_DIR/bad_*/trajectory.json.
import fs from 'node:fs';
import path from 'node:path';
import { middleOfLongest } from '../../viewer/browser.mjs';

const [basePath, outDir] = process.argv.slice(2);
const base = JSON.parse(fs.readFileSync(basePath, 'utf8'));
const n = base.t.length;
const aux = base.uavs[1];
const k = middleOfLongest(n, (s) => !aux.occluded[s]);
if (k < 0) throw new Error('shapes_fixture: the first aux UAV is never clear');
const tau = 0.1;
const add = (a, b, s = 1) => a.map((x, i) => x + s * b[i]);

// Covering spheres of the kind the scenario loader makes (a fixture: near, not the same sets).
function capsuleSpheres(c) {
  const { a, b, radius_m: r } = c;
  const length = Math.hypot(...add(b, a, -1));
  const spacing = 2 * Math.sqrt(2 * r * tau + tau * tau);
  const count = Math.ceil(length / spacing) + 1;
  return Array.from({ length: count }, (_, i) => [...add(a, add(b, a, -1), i / (count - 1)), r + tau]);
}
// Cells of a grid over [-h, h] (at most `cell` m a side), kept where `keep` holds for their
// centre; each cell's circumscribed sphere, turned by yaw about z and moved to `center`.
function gridSpheres(center, h, cell, yawDeg, keep) {
  const counts = h.map((x) => Math.max(1, Math.ceil((2 * x) / cell)));
  const size = h.map((x, i) => (2 * x) / counts[i]);
  const radius = Math.hypot(...size) / 2;
  const c = Math.cos((yawDeg * Math.PI) / 180), s = Math.sin((yawDeg * Math.PI) / 180);
  const out = [];
  for (let i = 0; i < counts[0]; i++)
    for (let j = 0; j < counts[1]; j++)
      for (let l = 0; l < counts[2]; l++) {
        const p = [-h[0] + (i + 0.5) * size[0], -h[1] + (j + 0.5) * size[1], -h[2] + (l + 0.5) * size[2]];
        if (!keep(p)) continue;
        out.push([center[0] + c * p[0] - s * p[1], center[1] + s * p[0] + c * p[1], center[2] + p[2], radius]);
      }
  return out;
}

const main = base.uavs[0].p[k], seen = aux.p[k];
const tk = base.t[k];
const boxVelocity = [0.6, -0.4, 0];
const capsule = { type: 'capsule', a: add(main, [2, -3, -1]), b: add(main, [2, -3, 2]), radius_m: 0.4, velocity: [0, 0.3, 0] };
const tree = {
  type: 'tree',
  trunk: { a: [main[0] + 3, main[1] + 4, 0], b: [main[0] + 3, main[1] + 4, 3], radius_m: 0.25 },
  canopy: { center: [main[0] + 3, main[1] + 4, 4.2], semi_axes_m: [1.4, 1.1, 1.6] },
  velocity: [0, 0, 0],
};
const box = {
  type: 'box',
  center: add(add(main, seen).map((x) => x / 2), boxVelocity, -tk),  // midway at t[k]
  half_extents_m: [0.3, 0.4, 0.5],
  yaw_deg: 30,
  velocity: boxVelocity,
};
const axes = tree.canopy.semi_axes_m;
const shapes = [capsule, tree, box];
const spheres = [
  capsuleSpheres(capsule),
  [...capsuleSpheres(tree.trunk),
   ...gridSpheres(tree.canopy.center, axes, 0.6, 0, (p) => p.reduce((sum, x, i) => sum + (x / axes[i]) ** 2, 0) <= 1.2)],
  gridSpheres(box.center, box.half_extents_m, 0.3, box.yaw_deg, () => true),
];

function write(dir, edit) {
  const doc = structuredClone({ ...base, shapes, sphere_tolerance_m: tau, shape_spheres: spheres });
  edit(doc);
  fs.mkdirSync(path.join(outDir, dir), { recursive: true });
  fs.writeFileSync(path.join(outDir, dir, 'trajectory.json'), JSON.stringify(doc));
}
// Each bad copy and the JSON path its error must name.
const bad = {
  bad_half_extent: ['$.shapes[2].half_extents_m[1]', (d) => { d.shapes[2].half_extents_m[1] = -0.4; }],
  bad_type: ['$.shapes[1].type', (d) => { d.shapes[1].type = 'cone'; }],
  bad_canopy: ['$.shapes[1].canopy.semi_axes_m[2]', (d) => { d.shapes[1].canopy.semi_axes_m[2] = 0; }],
  bad_velocity: ['$.shapes[0].velocity', (d) => { d.shapes[0].velocity = [1, 2]; }],
  bad_sphere_radius: ['$.shape_spheres[0][1][3]', (d) => { d.shape_spheres[0][1][3] = -1; }],
  bad_sphere_count: ['$.shape_spheres', (d) => { d.shape_spheres.pop(); }],
  bad_tolerance: ['$.sphere_tolerance_m', (d) => { delete d.sphere_tolerance_m; }],
};
write('shapes', () => {});
for (const [dir, [, edit]] of Object.entries(bad)) write(dir, edit);
fs.writeFileSync(path.join(outDir, 'shapes', 'fixture.json'),
  JSON.stringify({ k, bad: Object.fromEntries(Object.entries(bad).map(([d, [p]]) => [d, p])) }));
