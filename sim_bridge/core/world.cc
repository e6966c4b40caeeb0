#include "sim_bridge/core/world.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "components/common/core/errors.h"

namespace ralc::sim {

using common::InputError;
using common::config::Range;

const common::config::Schema<RobotOptions>& RobotOptions::Schema() {
  static const auto schema =
      common::config::Schema<RobotOptions>()
          .Field("radius_m", &RobotOptions::radius_m, "robot body radius", Range<double>{0.05, 1.0})
          .Field("wheel_base_m", &RobotOptions::wheel_base_m, "distance between the wheels", Range<double>{0.05, 2.0})
          .Field("wheel_radius_m", &RobotOptions::wheel_radius_m, "wheel radius", Range<double>{0.005, 0.5})
          .Field("max_wheel_speed_rad_s", &RobotOptions::max_wheel_speed_rad_s, "wheel speed limit",
                 Range<double>{0.1, 200.0})
          .Field("max_linear_speed_m_s", &RobotOptions::max_linear_speed_m_s, "forward speed limit",
                 Range<double>{0.01, 5.0})
          .Field("max_angular_speed_rad_s", &RobotOptions::max_angular_speed_rad_s, "turn rate limit",
                 Range<double>{0.01, 20.0})
          .Field("max_linear_accel_m_s2", &RobotOptions::max_linear_accel_m_s2, "forward acceleration limit",
                 Range<double>{0.01, 50.0})
          .Field("max_angular_accel_rad_s2", &RobotOptions::max_angular_accel_rad_s2, "turn acceleration limit",
                 Range<double>{0.01, 200.0});
  return schema;
}

namespace {

enum FixtureKind : std::uintptr_t { kWall = 1, kObstacle = 2, kRobot = 3 };

std::uintptr_t KindOf(b2Fixture* f) { return f->GetUserData().pointer; }

double Clamp(double v, double lo, double hi) { return std::max(lo, std::min(hi, v)); }

double Approach(double current, double target, double max_delta) {
  return current + Clamp(target - current, -max_delta, max_delta);
}

}  // namespace

// Counts robot-vs-world contacts that begin (collisions) and are ongoing.
class SimWorld::ContactCounter : public b2ContactListener {
 public:
  explicit ContactCounter(SimWorld& w) : w_(w) {}
  void BeginContact(b2Contact* c) override {
    if (IsRobotContact(c)) {
      ++w_.collisions_;
      ++w_.contacts_;
      b2WorldManifold m;
      c->GetWorldManifold(&m);
      if (c->GetManifold()->pointCount > 0) w_.last_contact_ = {m.points[0].x, m.points[0].y};
    }
  }
  void EndContact(b2Contact* c) override {
    if (IsRobotContact(c)) --w_.contacts_;
  }

 private:
  static bool IsRobotContact(b2Contact* c) {
    return (KindOf(c->GetFixtureA()) == kRobot) != (KindOf(c->GetFixtureB()) == kRobot);
  }
  SimWorld& w_;
};

SimWorld::SimWorld(const FloorPlan& plan, const RobotOptions& robot, const Pose2& dock)
    : plan_(plan), robot_(robot), world_(std::make_unique<b2World>(b2Vec2(0.0f, 0.0f))) {
  contact_listener_ = std::make_unique<ContactCounter>(*this);
  world_->SetContactListener(contact_listener_.get());

  b2BodyDef wall_def;
  wall_def.type = b2_staticBody;
  walls_ = world_->CreateBody(&wall_def);
  const double res = plan_.resolution_m;
  for (const CellRect& r : MergeSolidCells(plan_)) {
    b2PolygonShape box;
    const double hx = 0.5 * (r.col1 - r.col0) * res, hy = 0.5 * (r.row1 - r.row0) * res;
    const double cx = plan_.origin_x + r.col0 * res + hx, cy = plan_.origin_y + r.row0 * res + hy;
    box.SetAsBox(static_cast<float>(hx), static_cast<float>(hy), b2Vec2(static_cast<float>(cx), static_cast<float>(cy)),
                 0.0f);
    b2FixtureDef fd;
    fd.shape = &box;
    fd.friction = 0.3f;
    fd.userData.pointer = kWall;
    walls_->CreateFixture(&fd);
    ++wall_fixtures_;
  }

  if (!IsFree(dock.x, dock.y, robot_.radius_m)) {
    char where[64];
    std::snprintf(where, sizeof(where), "(%.2f, %.2f)", dock.x, dock.y);
    throw InputError(plan_.source, "dock", std::string("dock ") + where + " is inside or against a wall");
  }
  b2BodyDef body_def;
  body_def.type = b2_dynamicBody;
  body_def.position.Set(static_cast<float>(dock.x), static_cast<float>(dock.y));
  body_def.angle = static_cast<float>(dock.yaw);
  body_def.bullet = true;
  body_ = world_->CreateBody(&body_def);
  b2CircleShape circle;
  circle.m_radius = static_cast<float>(robot_.radius_m);
  b2FixtureDef fd;
  fd.shape = &circle;
  fd.density = 10.0f;
  fd.friction = 0.3f;
  fd.restitution = 0.0f;
  fd.userData.pointer = kRobot;
  body_->CreateFixture(&fd);
}

SimWorld::~SimWorld() { world_->SetContactListener(nullptr); }

void SimWorld::SetCommand(double v_m_s, double w_rad_s) {
  cmd_v_ = Clamp(v_m_s, -robot_.max_linear_speed_m_s, robot_.max_linear_speed_m_s);
  cmd_w_ = Clamp(w_rad_s, -robot_.max_angular_speed_rad_s, robot_.max_angular_speed_rad_s);
}

void SimWorld::Step(double dt_s, int substeps) {
  const double h = dt_s / std::max(1, substeps);
  for (int i = 0; i < std::max(1, substeps); ++i) {
    // Acceleration limits on the body twist, then the wheel-speed limit (scaling both wheels together so
    // the path curvature is kept).
    v_ = Approach(v_, cmd_v_, robot_.max_linear_accel_m_s2 * h);
    w_ = Approach(w_, cmd_w_, robot_.max_angular_accel_rad_s2 * h);
    double wl = (v_ - w_ * robot_.wheel_base_m / 2) / robot_.wheel_radius_m;
    double wr = (v_ + w_ * robot_.wheel_base_m / 2) / robot_.wheel_radius_m;
    const double peak = std::max(std::abs(wl), std::abs(wr));
    if (peak > robot_.max_wheel_speed_rad_s) {
      const double k = robot_.max_wheel_speed_rad_s / peak;
      wl *= k;
      wr *= k;
      v_ *= k;
      w_ *= k;
    }
    wheels_.left_speed_rad_s = wl;
    wheels_.right_speed_rad_s = wr;
    wheels_.left_angle_rad += wl * h;
    wheels_.right_angle_rad += wr * h;
    // The motors impose the body velocity; Box2D's contact solver takes away what walls forbid.
    const double yaw = body_->GetAngle();
    body_->SetLinearVelocity(b2Vec2(static_cast<float>(v_ * std::cos(yaw)), static_cast<float>(v_ * std::sin(yaw))));
    body_->SetAngularVelocity(static_cast<float>(w_));
    world_->Step(static_cast<float>(h), 8, 3);
  }
}

Pose2 SimWorld::RobotPose() const {
  const b2Vec2 p = body_->GetPosition();
  return Pose2{p.x, p.y, std::remainder(static_cast<double>(body_->GetAngle()), 2 * M_PI)};
}

double SimWorld::LinearSpeed() const {
  const b2Vec2 v = body_->GetLinearVelocity();
  const double yaw = body_->GetAngle();
  return v.x * std::cos(yaw) + v.y * std::sin(yaw);
}

double SimWorld::AngularSpeed() const { return body_->GetAngularVelocity(); }

bool SimWorld::Teleport(const Pose2& pose) {
  // Box2D keeps floats: a non-finite pose, or a heading of 1e300 rad (inf as a float), would turn the robot's
  // transform into NaN (found by bad_data_test: a later ray cast aborted on Box2D's assertion).
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.yaw)) return false;
  if (!IsFree(pose.x, pose.y, robot_.radius_m)) return false;
  body_->SetTransform(b2Vec2(static_cast<float>(pose.x), static_cast<float>(pose.y)),
                      static_cast<float>(std::remainder(pose.yaw, 2 * M_PI)));
  body_->SetLinearVelocity(b2Vec2(0, 0));
  body_->SetAngularVelocity(0);
  v_ = w_ = cmd_v_ = cmd_w_ = 0;
  return true;
}

int SimWorld::AddObstacle(double x, double y, double half_w, double half_h, double yaw) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw) || !(half_w > 0) || !(half_h > 0) ||
      !std::isfinite(half_w) || !std::isfinite(half_h)) {
    throw std::invalid_argument("an obstacle needs a finite pose and a positive, finite size");
  }
  b2BodyDef def;
  def.type = b2_staticBody;
  def.position.Set(static_cast<float>(x), static_cast<float>(y));
  def.angle = static_cast<float>(std::remainder(yaw, 2 * M_PI));
  b2Body* b = world_->CreateBody(&def);
  b2PolygonShape box;
  box.SetAsBox(static_cast<float>(half_w), static_cast<float>(half_h));
  b2FixtureDef fd;
  fd.shape = &box;
  fd.friction = 0.3f;
  fd.userData.pointer = kObstacle;
  b->CreateFixture(&fd);
  const int id = next_obstacle_++;
  obstacles_[id] = b;
  return id;
}

bool SimWorld::RemoveObstacle(int id) {
  auto it = obstacles_.find(id);
  if (it == obstacles_.end()) return false;
  world_->DestroyBody(it->second);
  obstacles_.erase(it);
  return true;
}

namespace {

class ClosestHit : public b2RayCastCallback {
 public:
  float ReportFixture(b2Fixture* fixture, const b2Vec2&, const b2Vec2&, float fraction) override {
    if (KindOf(fixture) == kRobot) return -1.0f;
    if (fraction < best) best = fraction;
    return fraction;
  }
  float best = 2.0f;
};

class AnyOverlap : public b2QueryCallback {
 public:
  AnyOverlap(const b2CircleShape& c, const b2Transform& t) : circle_(c), xf_(t) {}
  bool ReportFixture(b2Fixture* fixture) override {
    if (KindOf(fixture) == kRobot) return true;
    if (b2TestOverlap(&circle_, 0, fixture->GetShape(), 0, xf_, fixture->GetBody()->GetTransform())) {
      hit = true;
      return false;
    }
    return true;
  }
  bool hit = false;

 private:
  const b2CircleShape& circle_;
  b2Transform xf_;
};

}  // namespace

std::optional<double> SimWorld::RayCast(double x, double y, double angle, double max_range_m) const {
  const b2Vec2 p1(static_cast<float>(x), static_cast<float>(y));
  const b2Vec2 p2(static_cast<float>(x + max_range_m * std::cos(angle)),
                  static_cast<float>(y + max_range_m * std::sin(angle)));
  ClosestHit cb;
  world_->RayCast(&cb, p1, p2);
  if (cb.best > 1.0f) return std::nullopt;
  return static_cast<double>(cb.best) * max_range_m;
}

bool SimWorld::IsFree(double x, double y, double radius) const {
  b2CircleShape c;
  c.m_radius = static_cast<float>(radius);
  b2Transform xf;
  xf.Set(b2Vec2(static_cast<float>(x), static_cast<float>(y)), 0.0f);
  b2AABB box;
  box.lowerBound.Set(static_cast<float>(x - radius), static_cast<float>(y - radius));
  box.upperBound.Set(static_cast<float>(x + radius), static_cast<float>(y + radius));
  AnyOverlap cb(c, xf);
  world_->QueryAABB(&cb, box);
  return !cb.hit;
}

std::vector<float> ClearanceMap(const FloorPlan& plan) {
  // Two-pass chamfer distance transform (weights 1 and sqrt 2 per cell): within ~8% of Euclidean, O(cells).
  const float big = 1e9f;
  const int w = plan.width, h = plan.height;
  std::vector<float> d(static_cast<std::size_t>(w) * h);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) d[static_cast<std::size_t>(r) * w + c] = plan.Solid(c, r) ? 0.0f : big;
  }
  const float a = 1.0f, b = 1.41421356f;
  auto at = [&](int c, int r) -> float {
    return (c < 0 || r < 0 || c >= w || r >= h) ? 0.0f : d[static_cast<std::size_t>(r) * w + c];
  };
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      float& x = d[static_cast<std::size_t>(r) * w + c];
      x = std::min({x, at(c - 1, r) + a, at(c, r - 1) + a, at(c - 1, r - 1) + b, at(c + 1, r - 1) + b});
    }
  }
  for (int r = h - 1; r >= 0; --r) {
    for (int c = w - 1; c >= 0; --c) {
      float& x = d[static_cast<std::size_t>(r) * w + c];
      x = std::min({x, at(c + 1, r) + a, at(c, r + 1) + a, at(c + 1, r + 1) + b, at(c - 1, r + 1) + b});
    }
  }
  for (float& x : d) x *= static_cast<float>(plan.resolution_m);
  return d;
}

Pose2 ChooseDock(const FloorPlan& plan) {
  const auto d = ClearanceMap(plan);
  const double cx = plan.origin_x + plan.width_m() / 2, cy = plan.origin_y + plan.height_m() / 2;
  int best = -1;
  double best_score = -1;
  for (int r = 0; r < plan.height; ++r) {
    for (int c = 0; c < plan.width; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * plan.width + c;
      if (plan.Solid(c, r)) continue;
      // Clearance first (quantized to a cell), centrality second.
      const double dist = std::hypot(plan.CellX(c) - cx, plan.CellY(r) - cy);
      const double score = std::floor(d[i] / plan.resolution_m) * 1e6 - dist;
      if (score > best_score) {
        best_score = score;
        best = static_cast<int>(i);
      }
    }
  }
  if (best < 0) throw InputError(plan.source, "", "the plan has no free cell");
  return Pose2{plan.CellX(best % plan.width), plan.CellY(best / plan.width), 0.0};
}

}  // namespace ralc::sim
