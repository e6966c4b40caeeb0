#pragma once

// The simulated world: walls from a floor plan (merged rectangles as Box2D fixtures), movable obstacles
// ("clutter"), and a circular differential-drive robot whose wheel speeds follow a commanded twist under
// speed and acceleration limits. Collisions are physical (Box2D) and counted. Ground truth is exact;
// sensors (separate classes) add noise.

#include <box2d/box2d.h>

#include <map>
#include <memory>
#include <optional>
#include <utility>

#include "components/common/core/config.h"
#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/core/walls.h"

namespace ralc::sim {

struct Pose2 {
  double x = 0;
  double y = 0;
  double yaw = 0;
};

struct RobotOptions {
  double radius_m = 0.17;
  double wheel_base_m = 0.23;  // distance between the wheels
  double wheel_radius_m = 0.035;
  double max_wheel_speed_rad_s = 16.0;  // 0.56 m/s at the rim
  double max_linear_speed_m_s = 0.5;
  double max_angular_speed_rad_s = 2.0;
  double max_linear_accel_m_s2 = 1.0;
  double max_angular_accel_rad_s2 = 4.0;

  static const common::config::Schema<RobotOptions>& Schema();
};

// Wheel state as the motors drive it: cumulative wheel angles keep turning while the body is blocked
// (wheel slip), as real encoders do.
struct WheelState {
  double left_angle_rad = 0;
  double right_angle_rad = 0;
  double left_speed_rad_s = 0;
  double right_speed_rad_s = 0;
};

class SimWorld {
 public:
  // InputError when `dock` lies in or too close to a wall.
  SimWorld(const FloorPlan& plan, const RobotOptions& robot, const Pose2& dock);
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  // The twist the robot should follow: forward speed (m/s) and turn rate (rad/s), clamped to the limits.
  void SetCommand(double v_m_s, double w_rad_s);
  // Advances the physics by `dt_s`, in `substeps` equal steps.
  void Step(double dt_s, int substeps);

  Pose2 RobotPose() const;      // T_map_base
  double LinearSpeed() const;   // body-frame forward speed actually achieved, m/s
  double AngularSpeed() const;  // rad/s
  double LinearAccel() const;   // body-frame forward acceleration over the last step, m/s^2
  const WheelState& wheels() const { return wheels_; }
  int collisions() const { return collisions_; }
  bool InContact() const { return contacts_ > 0; }
  // Where the latest collision began (world frame; the robot's pose when no contact point was reported).
  std::pair<double, double> LastContactPoint() const { return last_contact_; }

  // Moves the robot (e.g. "returned to the dock by hand"); velocities reset. False if the pose is blocked
  // or not finite. The heading is normalized.
  bool Teleport(const Pose2& pose);

  // Adds a box obstacle centred at (x, y) with half extents, rotated by yaw; returns its id.
  // std::invalid_argument for a non-finite pose or a size that is not positive and finite.
  int AddObstacle(double x, double y, double half_w, double half_h, double yaw);
  bool RemoveObstacle(int id);
  std::size_t obstacle_count() const { return obstacles_.size(); }

  // Distance from (x, y) along `angle` to the first wall or obstacle within `max_range_m` (the robot
  // itself is ignored); nullopt when nothing is hit.
  std::optional<double> RayCast(double x, double y, double angle, double max_range_m) const;
  // True when a circle of `radius` at (x, y) touches no wall or obstacle.
  bool IsFree(double x, double y, double radius) const;

  const FloorPlan& plan() const { return plan_; }
  std::size_t wall_fixture_count() const { return wall_fixtures_; }

 private:
  class ContactCounter;

  FloorPlan plan_;
  RobotOptions robot_;
  std::unique_ptr<b2World> world_;
  std::unique_ptr<ContactCounter> contact_listener_;
  b2Body* walls_ = nullptr;
  b2Body* body_ = nullptr;
  std::map<int, b2Body*> obstacles_;
  int next_obstacle_ = 1;
  std::size_t wall_fixtures_ = 0;
  double cmd_v_ = 0, cmd_w_ = 0;
  double v_ = 0, w_ = 0;  // the motion the wheels produce (after limits)
  WheelState wheels_;
  int collisions_ = 0;
  int contacts_ = 0;
  std::pair<double, double> last_contact_{0.0, 0.0};
};

// A free pose far from walls: the free cell with the largest clearance (ties: nearest the plan's centre).
Pose2 ChooseDock(const FloorPlan& plan);

// Distance in metres from each cell to the nearest solid cell (chamfer distance transform); cells outside
// the plan count as solid.
std::vector<float> ClearanceMap(const FloorPlan& plan);

}  // namespace ralc::sim
