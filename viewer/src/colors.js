// The palette. Red means occluded and nothing else uses it (the browser test counts red pixels).
import { Color } from 'three';

export const BACKGROUND = 0x11151c;
export const WORLD_EDGES = 0x5a6578;
export const GRID = 0x263040;
export const OBSTACLE = 0x7d9a6a;
// Shapes: capsules and boxes, a tree's trunk and its canopy; the covering sphere sets' wireframes.
export const SHAPE = 0x8c93a3;
export const TRUNK = 0x8a6a48;
export const FOLIAGE = 0x4c9a3c;
export const SPHERE_SET = 0xf0d890;
export const CONE_CLEAR = 0x3fd6c6;
export const CONE_OCCLUDED = 0xff1a1a;
// The camera panes' flat colours: sky, ground and obstacles (spheres and shapes alike) apart from
// each other and the UAVs.
export const PANE_SKY = 0x9cc3e6;
export const PANE_GROUND = 0x6b5a45;
export const PANE_OBSTACLE = 0x2f7d32;
export const UAV = [0xffa630, 0x4aa8ff, 0xb48cff, 0x5fe08a, 0xf5e663, 0xff8ad8, 0x9be7ff];

export function uavColor(i) {
  return UAV[i % UAV.length];
}

// Rollout weight (relative to the step's largest) from deep blue (low) to yellow (high).
const LOW = new Color(0x20306a);
const HIGH = new Color(0xfff06a);
export function weightColor(relative, out) {
  const x = Math.min(1, Math.max(0, relative));
  return out.copy(LOW).lerp(HIGH, Math.sqrt(x));
}
