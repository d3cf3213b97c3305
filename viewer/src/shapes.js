// Obstacle shapes other than spheres (capsules, boxes, trees) as meshes, and the covering sphere
// sets the controllers see for them. A shape's meshes sit in a group at their t = 0 place, so
// moving the group by velocity * t moves the shape (shapes only translate).
import * as THREE from 'three';

const Y = new THREE.Vector3(0, 1, 0);

// A capsule (segment a-b, radius) along its axis: CapsuleGeometry lies along y about the origin.
function capsuleMesh(c, material, segments) {
  const a = new THREE.Vector3(...c.a), b = new THREE.Vector3(...c.b);
  const axis = b.clone().sub(a);
  const length = axis.length();
  const geometry = new THREE.CapsuleGeometry(c.radius_m, length, Math.max(4, segments / 4), segments);
  const mesh = new THREE.Mesh(geometry, material);
  mesh.position.copy(a).add(b).multiplyScalar(0.5);
  if (length > 1e-12) mesh.quaternion.setFromUnitVectors(Y, axis.divideScalar(length));
  return mesh;
}

/// The group of one shape's meshes at t = 0. `materials`: `solid` (capsules, boxes), `trunk` and
/// `canopy` (trees); `segments`: the curved surfaces' tessellation around their axis.
export function shapeGroup(shape, materials, segments) {
  const group = new THREE.Group();
  if (shape.type === 'capsule') {
    group.add(capsuleMesh(shape, materials.solid, segments));
  } else if (shape.type === 'box') {
    const [hx, hy, hz] = shape.half_extents_m;
    const mesh = new THREE.Mesh(new THREE.BoxGeometry(2 * hx, 2 * hy, 2 * hz), materials.solid);
    mesh.position.fromArray(shape.center);
    mesh.rotation.z = THREE.MathUtils.degToRad(shape.yaw_deg);  // yaw about +z
    group.add(mesh);
  } else if (shape.type === 'tree') {
    group.add(capsuleMesh(shape.trunk, materials.trunk, segments));
    // The axis-aligned ellipsoid canopy: a unit sphere scaled by the semi-axes.
    const canopy = new THREE.Mesh(new THREE.SphereGeometry(1, segments, segments / 2), materials.canopy);
    canopy.position.fromArray(shape.canopy.center);
    canopy.scale.fromArray(shape.canopy.semi_axes_m);
    group.add(canopy);
  }
  return group;
}

/// Moves a shape's group to time t (s).
export function placeShape(group, shape, t) {
  const v = shape.velocity;
  group.position.set(v[0] * t, v[1] * t, v[2] * t);
}

/// A shape's covering spheres ([x, y, z, r] each, at t = 0) as one instanced mesh.
export function sphereSetMesh(spheres, material) {
  const n = spheres.length / 4;
  const mesh = new THREE.InstancedMesh(new THREE.SphereGeometry(1, 16, 8), material, n);
  const m = new THREE.Matrix4();
  for (let i = 0; i < n; i++) {
    const r = spheres[4 * i + 3];
    m.makeScale(r, r, r).setPosition(spheres[4 * i], spheres[4 * i + 1], spheres[4 * i + 2]);
    mesh.setMatrixAt(i, m);
  }
  mesh.instanceMatrix.needsUpdate = true;
  mesh.computeBoundingSphere();
  return mesh;
}
