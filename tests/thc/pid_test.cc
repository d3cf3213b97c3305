#include "thc/pid.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace sightline::thc {
namespace {

TEST(PidReach, ConvergesOnDoubleIntegrator) {
  PidReach pid;
  UavState s;
  s.p = Vec3(1, 2, 3);
  const Vec3 goal(6, -1, 5);
  const MotionBounds bounds{3.0, 3.0};
  // The slow integral pole (about -ki / kp) sets the tail: 150 s is 7.5 of its time constants.
  for (int k = 0; k < 1500; ++k) s = step_double_integrator(s, pid.accel(s, goal, 0.1), 0.1, bounds);
  EXPECT_LT((s.p - goal).norm(), 1e-3);
  EXPECT_LT(s.v.norm(), 1e-3);
}

TEST(PidReach, IntegralRemovesConstantDisturbanceAndIsClamped) {
  const Vec3 goal(0, 0, 0);
  const Vec3 disturbance(0, 0, -0.05);  // e.g. a thrust bias
  const MotionBounds bounds{3.0, 3.0};
  PidGains pd_only;
  pd_only.ki = 0.0;
  PidReach pd(pd_only), pid;
  UavState a, b;
  for (int k = 0; k < 3000; ++k) {
    a = step_double_integrator(a, pd.accel(a, goal, 0.1) + disturbance, 0.1, bounds);
    b = step_double_integrator(b, pid.accel(b, goal, 0.1) + disturbance, 0.1, bounds);
  }
  EXPECT_NEAR(a.p.z(), -0.05 / pd_only.kp, 1e-4);  // PD keeps the offset d / kp
  EXPECT_LT(std::abs(b.p.z()), 1e-3);               // PID removes it
  // Anti-windup: far from the goal nothing integrates; inside the zone it saturates at the limit.
  PidReach far;
  UavState s;
  for (int k = 0; k < 100; ++k) far.accel(s, Vec3(100, 0, 0), 0.1);
  EXPECT_EQ(far.integral(), Vec3::Zero());
  for (int k = 0; k < 1000; ++k) far.accel(s, Vec3(0.9, 0, 0), 0.1);
  EXPECT_DOUBLE_EQ(far.integral().x(), far.gains().integral_limit);
  far.reset();
  EXPECT_EQ(far.integral(), Vec3::Zero());
}

TEST(PidReach, RejectsBadGains) {
  PidGains g;
  g.kd = -1.0;
  EXPECT_THROW(PidReach{g}, InputError);
}

}  // namespace
}  // namespace sightline::thc
