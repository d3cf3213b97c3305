#include "pic/benchmark_problem.h"

namespace sightline::pic {

PicProblem benchmark_problem() {
  PicProblem problem;
  problem.start.p = Vec3(2, 2, 4);
  problem.start.v = Vec3::Zero();
  problem.goal = Vec3(18, 18, 8);
  problem.obstacles = {
      Obstacle{Vec3(8, 8, 6), 1.5, Vec3::Zero()},
      Obstacle{Vec3(12, 10, 7), 1.2, Vec3::Zero()},
      Obstacle{Vec3(14, 15, 9), 1.8, Vec3::Zero()},
  };
  problem.has_view_target = false;
  return problem;
}

PicConfig benchmark_config(int samples, int horizon) {
  PicConfig config;
  config.samples = samples;
  config.horizon = horizon;
  config.dt = 0.1;
  config.lambda = 1.0;
  config.sigma = {1.0, 1.0, 1.0};
  config.max_accel = 3.0;
  config.adaptive_ess_fraction = 0.0;
  config.smoothing = 0.0;
  return config;
}

}  // namespace sightline::pic
