// sim::Tour: random tours stay reachable, routes are driven point by point and repeated, bad route points
// are named.
#include "sim_bridge/core/tour.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "components/common/core/errors.h"
#include "sim_bridge/core/world.h"
#include "sim_bridge/test/test_plans.h"

namespace ralc::sim {
namespace {

TEST(Tour, DrivesARouteInOrderAndRepeatsIt) {
  const FloorPlan plan = testing::MakeRoom(6.0, 4.0);
  const Pose2 start{1.0, 1.0, 0.0};
  SimWorld world(plan, RobotOptions{}, start);
  const std::vector<std::pair<double, double>> route = {{5.0, 1.0}, {5.0, 3.0}, {1.0, 3.0}};
  Tour tour(plan, start, route);
  std::vector<int> visits;  // route indices in the order the robot came within 0.3 m of them
  for (int k = 0; k < 20 * 200 && tour.laps() < 2; ++k) {
    const auto [v, w] = tour.Command(world.RobotPose());
    world.SetCommand(v, w);
    world.Step(0.05, 5);
    const Pose2 p = world.RobotPose();
    for (int i = 0; i < 3; ++i) {
      if (std::hypot(p.x - route[i].first, p.y - route[i].second) < 0.3 && (visits.empty() || visits.back() != i))
        visits.push_back(i);
    }
  }
  EXPECT_EQ(tour.laps(), 2u);
  ASSERT_GE(visits.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(visits[k], static_cast<int>(k % 3)) << "visit " << k;
}

TEST(Tour, NamesARoutePointItCannotReach) {
  const FloorPlan plan = testing::MakeRoom(6.0, 4.0);
  try {
    Tour tour(plan, Pose2{1.0, 1.0, 0.0}, {{5.0, 1.0}, {9.0, 1.0}});
    FAIL() << "a point outside the room was accepted";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("route[1]"), std::string::npos) << e.what();
  }
  // Within 0.5 m of a reachable cell (here: too close to the wall for the clearance) snaps to it.
  EXPECT_NO_THROW(Tour(plan, Pose2{1.0, 1.0, 0.0}, {{5.9, 1.0}}));
  EXPECT_THROW(Tour(plan, Pose2{1.0, 1.0, 0.0}, std::vector<std::pair<double, double>>{}), common::InputError);
}

}  // namespace
}  // namespace ralc::sim
