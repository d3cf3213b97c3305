#include "thc/viewpoints.h"

#include <cmath>

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include "core/error.h"

namespace sightline::thc {
namespace {

constexpr double kDeg = M_PI / 180.0;

double elevation_of(const Vec3& offset) { return std::atan2(offset.z(), std::hypot(offset.x(), offset.y())); }

TEST(Viewpoints, OrderFollowsTheMainTask) {
  EXPECT_EQ(views_for(MainTask::kReachability, 2), (std::vector<View>{View::kFront, View::kTop}));
  EXPECT_EQ(views_for(MainTask::kManipulability, 2), (std::vector<View>{View::kRight, View::kTop}));
  EXPECT_EQ(views_for(MainTask::kReachability, 5),
            (std::vector<View>{View::kFront, View::kTop, View::kRight, View::kLeft, View::kBack}));
  EXPECT_EQ(views_for(MainTask::kManipulability, 5),
            (std::vector<View>{View::kRight, View::kTop, View::kFront, View::kLeft, View::kBack}));
  EXPECT_EQ(views_for(MainTask::kReachability, 7)[5], View::kFront);
  EXPECT_TRUE(views_for(MainTask::kReachability, 0).empty());
  EXPECT_THROW(views_for(MainTask::kReachability, -1), InputError);
}

TEST(Viewpoints, GeometryOfEachView) {
  const ViewpointParams params;
  const Vec3 main(3.0, -2.0, 7.0);
  const double yaw = 0.7;
  const Vec3 h(std::cos(yaw), std::sin(yaw), 0.0);
  const Vec3 right = h.cross(Vec3::UnitZ());
  const double alpha = 5.0;
  struct Case { View view; Vec3 horizontal; double elevation; };
  const Case cases[] = {{View::kFront, h, params.front_elevation_rad},
                        {View::kBack, -h, params.front_elevation_rad},
                        {View::kRight, right, params.right_elevation_rad},
                        {View::kLeft, -right, params.right_elevation_rad},
                        {View::kTop, -h, params.top_elevation_rad}};
  for (const Case& c : cases) {
    const Vec3 offset = viewpoint(c.view, main, h, alpha, params) - main;
    EXPECT_NEAR(offset.norm(), alpha, 1e-12) << to_string(c.view);
    EXPECT_NEAR(elevation_of(offset), c.elevation, 1e-12) << to_string(c.view);
    const Vec3 horizontal = Vec3(offset.x(), offset.y(), 0.0).normalized();
    EXPECT_NEAR((horizontal - c.horizontal).norm(), 0.0, 1e-12) << to_string(c.view);
  }
  // Right is to the right of the heading: heading +x -> right is -y.
  EXPECT_LT(viewpoint(View::kRight, main, Vec3::UnitX(), alpha, params).y(), main.y());
  EXPECT_NEAR(params.front_elevation_rad, 20 * kDeg, 1e-15);
  EXPECT_NEAR(params.top_elevation_rad, 70 * kDeg, 1e-15);
}

TEST(Viewpoints, ManyAuxUavsGetDistinctPointsAtAlpha) {
  const ViewpointParams params;
  const Vec3 main(11, 11, 8);
  for (const MainTask task : {MainTask::kReachability, MainTask::kManipulability}) {
    const std::vector<Vec3> points = viewpoints_for(task, 40, main, Vec3::UnitY(), 5.0, params);
    ASSERT_EQ(points.size(), 40u);
    for (size_t i = 0; i < points.size(); ++i) {
      EXPECT_NEAR((points[i] - main).norm(), 5.0, 1e-12);
      EXPECT_GT(points[i].z(), main.z());
      for (size_t j = 0; j < i; ++j) EXPECT_GT((points[i] - points[j]).norm(), 0.1) << i << " " << j;
    }
    // The first five are the round-0 views.
    EXPECT_NEAR((points[0] - viewpoint(views_for(task, 1)[0], main, Vec3::UnitY(), 5.0, params)).norm(), 0.0, 1e-15);
  }
}

TEST(Viewpoints, HorizontalHeadingFallsBack) {
  EXPECT_NEAR((horizontal_heading(Vec3(3, 4, 9), Vec3::UnitX()) - Vec3(0.6, 0.8, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((horizontal_heading(Vec3(0, 0, 2), Vec3(0, -2, 1)) - Vec3(0, -1, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((horizontal_heading(Vec3(1e-9, 0, 0), Vec3::Zero()) - Vec3::UnitX()).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace sightline::thc
