// The fixed MPPI benchmark problem (issue 3), shared by sightline_bench, the tests and comparisons
// against other MPPI implementations. Keep it exactly as it is.
#pragma once

#include "pic/config.h"

namespace sightline::pic {

/// One UAV at (2,2,4) at rest, goal (18,18,8), static obstacles (8,8,6) r 1.5, (12,10,7) r 1.2,
/// (14,15,9) r 1.8.
PicProblem benchmark_problem();

/// The benchmark's sampler settings for K samples and H steps: dt 0.1 s, sigma 1 m/s^2 per axis,
/// lambda 1, |u| <= 3 m/s^2 per axis, fixed temperature, no smoothing. Its model is
/// UavModelParams{}: the double integrator, 0.5 m obstacle margin, running cost
/// |p-goal|^2 + 0.1|v|^2 + 0.01|u|^2 + 1000 per step inside an inflated obstacle, no terminal
/// cost, no occlusion term (the term table's defaults).
PicConfig benchmark_config(int samples, int horizon);

}  // namespace sightline::pic
