// The page's data: the JSON that `sightline replay` inlines, with per-step arrays as base64
// little-endian float32.

function decodeF32(b64) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return new Float32Array(bytes.buffer);
}

function loadDiagnostics(raw) {
  if (!raw) return null;
  return {
    steps: raw.steps,
    termNames: raw.term_names,
    taskNames: raw.task_names, // the slots of activation and residual
    uavs: raw.uavs.map((u) => ({
      goal: decodeF32(u.goal),
      ess: decodeF32(u.ess),
      lambda: decodeF32(u.lambda),
      minCost: decodeF32(u.min_cost),
      weightedCost: decodeF32(u.weighted_cost),
      clampedFraction: decodeF32(u.clamped_fraction),
      terms: decodeF32(u.terms),
      tasks: u.tasks, // the UAV's stack, highest priority first
      activation: decodeF32(u.activation), // [step][task of taskNames], largest row
      residual: decodeF32(u.residual), // [step][task of taskNames]
      rollouts: u.rollouts,
      rolloutPoints: u.rollout_points,
      rolloutP: u.rollout_p ? decodeF32(u.rollout_p) : null, // [step][rollout][point][xyz]
      rolloutW: u.rollout_w ? decodeF32(u.rollout_w) : null, // [step][rollout]
    })),
  };
}

// An aux UAV's believed obstacles: per state, the offset of its first entry in `entries`
// (id, x, y, z, radius each) and how many there are.
function loadBelief(counts, entries) {
  const first = new Int32Array(counts.length);
  let at = 0, most = 0;
  for (let k = 0; k < counts.length; k++) {
    first[k] = at;
    at += counts[k];
    most = Math.max(most, counts[k]);
  }
  return { counts, first, entries, most };
}

export function loadRun(raw) {
  return {
    label: raw.label,
    scenario: raw.scenario,
    variant: raw.variant,
    seed: raw.seed,
    dt: raw.dt,
    states: raw.states,
    fovHalfAngle: raw.fov_half_angle_rad,
    viewpointDistance: raw.viewpoint_distance_m,
    world: raw.world,
    t: decodeF32(raw.t),
    uavs: raw.uavs.map((u) => ({
      name: u.name,
      role: u.role,
      p: decodeF32(u.p),
      occluded: u.occluded ? decodeF32(u.occluded) : null,
      volume: u.volume_m3 ? decodeF32(u.volume_m3) : null,
      believed: u.believed_counts ? loadBelief(decodeF32(u.believed_counts), decodeF32(u.believed)) : null,
    })),
    obstacles: raw.obstacles.map((o) => ({ radius: o.radius, c: decodeF32(o.c) })),
    // Capsules, boxes and trees at t = 0 (as trajectory.json has them, each with its velocity),
    // and each one's covering spheres: [x, y, z, r] each, at t = 0.
    shapes: (raw.shapes || []).map((s) => ({ ...s, spheres: decodeF32(s.spheres) })),
    sphereTolerance: raw.sphere_tolerance_m ?? null,
    diagnostics: loadDiagnostics(raw.diagnostics),
  };
}

export function readPageData() {
  const el = document.getElementById('sightline-data');
  if (!el) throw new Error('sightline replay: no data element in the page');
  const doc = JSON.parse(el.textContent);
  if (doc.schema !== 'sightline.replay/1') throw new Error(`sightline replay: unknown schema ${doc.schema}`);
  return doc.runs.map(loadRun);
}

/// Position k of a flat [k][xyz] array.
export function vec3At(arr, k) {
  return [arr[3 * k], arr[3 * k + 1], arr[3 * k + 2]];
}

/// | ||p_aux - p_main|| - alpha | at state k.
export function distanceError(run, aux, k) {
  const a = vec3At(run.uavs[aux].p, k);
  const m = vec3At(run.uavs[0].p, k);
  return Math.abs(Math.hypot(a[0] - m[0], a[1] - m[1], a[2] - m[2]) - run.viewpointDistance);
}
