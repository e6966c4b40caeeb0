#pragma once

// Sensor models of the simulated home robot (the paper's: IMU, stereo camera for visual features, depth
// camera; plus wheel encoders). Each model takes the world and explicit time, draws its noise from its own
// random stream, and returns a measurement in domain types (no DDS). All randomness derives from one seed.

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "components/common/core/clock.h"
#include "components/common/core/config.h"
#include "sim_bridge/core/world.h"

namespace ralc::sim {

using common::TimeNs;

// A random stream per sensor: the same seed and name always give the same sequence, and sensors do not
// disturb each other's streams (adding a sensor does not change the others' noise).
std::mt19937_64 MakeStream(std::uint64_t seed, const std::string& name);

// A sensor's fixed mounting on the robot: its frame in the base frame.
struct Mount {
  double x_m = 0;
  double y_m = 0;
  double yaw_rad = 0;
};

// --- Depth camera: a fan of rays (one image row of a depth camera). -----------------------------------
struct DepthOptions {
  bool enabled = true;
  double rate_hz = 10.0;
  double fov_deg = 87.0;
  int rays = 88;
  double min_range_m = 0.2;
  double max_range_m = 4.0;
  double noise_base_m = 0.002;  // sigma(r) = base + quad * r^2 (stereo-depth-like growth)
  double noise_quad_per_m = 0.0025;
  double dropout_prob = 0.01;                 // a ray reads NaN
  std::vector<double> mount{0.12, 0.0, 0.0};  // x, y, yaw in the base frame

  double Sigma(double range_m) const { return noise_base_m + noise_quad_per_m * range_m * range_m; }
  static const common::config::Schema<DepthOptions>& Schema();
};

struct DepthScanData {
  TimeNs stamp_ns = 0;
  float angle_min_rad = 0;
  float angle_increment_rad = 0;
  float range_min_m = 0;
  float range_max_m = 0;
  std::vector<float> ranges;  // +inf: no return within max range; NaN: dropout or closer than min range
};

class DepthCamera {
 public:
  DepthCamera(const DepthOptions& options, std::uint64_t seed);
  DepthScanData Measure(const SimWorld& world, TimeNs stamp);
  const DepthOptions& options() const { return options_; }

 private:
  DepthOptions options_;
  std::mt19937_64 rng_;
};

// --- Wheel encoders. -----------------------------------------------------------------------------------
struct WheelOptions {
  bool enabled = true;
  double rate_hz = 50.0;
  int ticks_per_revolution = 4096;
  // A typical robot's calibration (docs/slam.md "In the band"): the true wheel is this fraction larger
  // than the nominal radius.
  double left_radius_error = 0.01;
  double right_radius_error = -0.008;
  double slip_sigma = 0.01;  // relative noise on each interval's rotation (slip, backlash)

  static const common::config::Schema<WheelOptions>& Schema();
};

struct WheelTicksData {
  TimeNs stamp_ns = 0;
  std::int64_t left_ticks = 0;
  std::int64_t right_ticks = 0;
  std::uint32_t ticks_per_revolution = 0;
};

class WheelEncoders {
 public:
  WheelEncoders(const WheelOptions& options, std::uint64_t seed);
  WheelTicksData Measure(const SimWorld& world, TimeNs stamp);

 private:
  WheelOptions options_;
  std::mt19937_64 rng_;
  bool first_ = true;
  double last_left_ = 0, last_right_ = 0;  // true wheel angles at the previous sample
  double left_ = 0, right_ = 0;            // measured cumulative angles
};

// --- IMU. ----------------------------------------------------------------------------------------------
struct ImuOptions {
  bool enabled = true;
  double rate_hz = 100.0;
  double gyro_noise_density = 0.004;       // rad/s/sqrt(Hz): white noise sigma = density * sqrt(rate)
  double gyro_bias_random_walk = 0.00004;  // rad/s^2/sqrt(Hz): bias sigma grows as walk * sqrt(t)
  double gyro_initial_bias = 0.005;        // rad/s, z axis
  double gyro_scale_error = 0.01;          // the rate reads this fraction too large (scale factor error)
  double accel_noise_density = 0.02;       // m/s^2/sqrt(Hz)
  double gravity_m_s2 = 9.81;

  static const common::config::Schema<ImuOptions>& Schema();
};

struct ImuData {
  TimeNs stamp_ns = 0;
  double angular_velocity[3] = {0, 0, 0};
  double linear_acceleration[3] = {0, 0, 0};
  double gyro_bias_z = 0;  // the true bias at this sample (ground truth, for evaluation)
};

class Imu {
 public:
  Imu(const ImuOptions& options, std::uint64_t seed);
  ImuData Measure(const SimWorld& world, TimeNs stamp);
  double bias() const { return bias_; }

 private:
  ImuOptions options_;
  std::mt19937_64 rng_;
  double bias_;
  TimeNs last_ns_ = -1;
  double last_speed_ = 0;
};

// --- Visual landmarks and the camera that sees them. ---------------------------------------------------
struct FeatureOptions {
  bool enabled = true;
  double rate_hz = 10.0;
  double mean_spacing_m = 0.2;      // along walls and furniture, before the density variation
  double poor_wall_fraction = 0.3;  // share of 2 m wall blocks that are nearly featureless
  double repeated_fraction = 0.15;  // share of landmarks whose descriptor repeats elsewhere
  int repeated_descriptors = 12;    // how many descriptors are shared by the repeated landmarks
  double fov_deg = 90.0;
  double max_range_m = 5.0;
  double min_range_m = 0.3;
  double bearing_sigma_rad = 0.005;
  double range_sigma_base_m = 0.01;  // sigma(r) = base + prop * r
  double range_sigma_prop = 0.02;
  double range_sigma_quad_per_m = 0.004;  // stereo depth noise grows with range^2: + quad * r^2
  // Stereo calibration: every range reads this fraction too long (a baseline error). Systematic, so no
  // filter averages it away: with it, visual odometry drifts like a real one (about 1% of distance).
  double range_scale_error = 0.015;
  // Intrinsics: the focal length is this fraction off, so every bearing reads that much too large (an
  // equidistant lens, r = f * angle) and visual odometry turns by that fraction too much. Systematic.
  double focal_length_error = 0.005;
  double detection_prob = 0.9;  // a visible landmark is detected in a frame
  std::vector<double> mount{0.1, 0.0, 0.0};

  static const common::config::Schema<FeatureOptions>& Schema();
};

struct Landmark {
  double x = 0;
  double y = 0;
  std::uint32_t descriptor_id = 0;
  std::uint32_t landmark_id = 0;  // ground truth identity (never published to SLAM)
};

// Landmarks along the boundary between free and solid cells, with a density that varies by 2 m block
// (some walls nearly featureless) and a share of repeated descriptors. Deterministic in the seed.
std::vector<Landmark> PlaceLandmarks(const FloorPlan& plan, const FeatureOptions& options, std::uint64_t seed);

struct FeatureObservationData {
  std::uint32_t descriptor_id = 0;
  float bearing_rad = 0;
  float range_m = 0;
  float response = 0;
  std::uint32_t landmark_id = 0;  // ground truth, for evaluation only
};

struct FeatureFrameData {
  TimeNs stamp_ns = 0;
  std::vector<FeatureObservationData> observations;
};

class FeatureCamera {
 public:
  FeatureCamera(const FeatureOptions& options, std::vector<Landmark> landmarks, std::uint64_t seed);
  FeatureFrameData Measure(const SimWorld& world, TimeNs stamp);
  const std::vector<Landmark>& landmarks() const { return landmarks_; }

 private:
  FeatureOptions options_;
  std::vector<Landmark> landmarks_;
  std::mt19937_64 rng_;
};

// The sensor frame's pose in the map for a robot at `base`.
Pose2 SensorPose(const Pose2& base, const std::vector<double>& mount);

}  // namespace ralc::sim
