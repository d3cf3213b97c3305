// Writes copies of a real run's trajectory.json with obstacle shapes (a run of
// tests/viewer/shapes_scene.json: its shapes, covering spheres and occlusion flags as
// `sightline run` wrote them), each with one bad value, for the replay's input check.
//
// Usage: node shapes_fixture.mjs RUN_TRAJECTORY_JSON OUT_DIR
//   OUT_DIR/bad_*/trajectory.json and OUT_DIR/fixture.json ({bad: {dir: json path}}).
import fs from 'node:fs';
import path from 'node:path';

const [runPath, outDir] = process.argv.slice(2);
const run = JSON.parse(fs.readFileSync(runPath, 'utf8'));
const shapes = run.shapes || [];
const index = (type) => {
  const j = shapes.findIndex((s) => s.type === type);
  if (j < 0) throw new Error(`shapes_fixture: ${runPath} has no ${type} among its shapes`);
  return j;
};
const box = index('box'), tree = index('tree'), capsule = index('capsule');
const covered = (run.shape_spheres || []).findIndex((set) => set.length >= 2);
if (covered < 0) throw new Error(`shapes_fixture: ${runPath} has no shape covered by two spheres or more`);

// Each bad copy and the JSON path its error must name.
const bad = {
  bad_half_extent: [`/shapes/${box}/half_extents_m/1`, (d) => { d.shapes[box].half_extents_m[1] = -0.4; }],
  bad_type: [`/shapes/${tree}/type`, (d) => { d.shapes[tree].type = 'cone'; }],
  bad_canopy: [`/shapes/${tree}/canopy/semi_axes_m/2`, (d) => { d.shapes[tree].canopy.semi_axes_m[2] = 0; }],
  bad_velocity: [`/shapes/${capsule}/velocity`, (d) => { d.shapes[capsule].velocity = [1, 2]; }],
  bad_sphere_radius: [`/shape_spheres/${covered}/1/3`, (d) => { d.shape_spheres[covered][1][3] = -1; }],
  bad_sphere_count: ['/shape_spheres', (d) => { d.shape_spheres.pop(); }],
  bad_tolerance: ['/', (d) => { delete d.sphere_tolerance_m; }],
};
for (const [dir, [, edit]] of Object.entries(bad)) {
  const doc = structuredClone(run);
  edit(doc);
  fs.mkdirSync(path.join(outDir, dir), { recursive: true });
  fs.writeFileSync(path.join(outDir, dir, 'trajectory.json'), JSON.stringify(doc));
}
fs.mkdirSync(outDir, { recursive: true });
fs.writeFileSync(path.join(outDir, 'fixture.json'),
  JSON.stringify({ bad: Object.fromEntries(Object.entries(bad).map(([d, [p]]) => [d, p])) }));
