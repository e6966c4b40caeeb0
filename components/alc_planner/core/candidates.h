#pragma once

// ALC candidates and the ALC target (paper, "Region Discovery Phase"; the construction is ours, the paper
// defers it to ALCv2): places the robot has seen well, where driving back is likely to close a loop.
//
//   candidates: keyframes with at least min_features visual features, grouped greedily (richest first)
//     with the keyframes within cluster_radius_m whose heading is within cluster_heading_rad of the
//     seed's (a forward camera sees a place again only facing about the same way); a group of at least
//     min_keyframes is a candidate, at the seed's pose, its richness the mean feature count.
//   target: for each candidate (inside the region when one is given), Delta U from the joint marginal of
//     the robot's and the candidate's poses (uncertainty.h) and the travel distance (A* on the map; a
//     candidate without a path is skipped); reward = log Delta U - distance_weight * distance +
//     richness_weight * log(richness). The best reward is the target; the planner is active when the
//     target's Delta U exceeds du_threshold.
//
// Pure C++: the joint marginal and the path length come from callbacks (the pose graph's covariance
// service and the navigator's planner in the node; closed forms in tests).

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "components/alc_planner/core/uncertainty.h"

namespace ralc::alc_planner {

struct KeyframeInfo {
  std::uint64_t id = 0;
  Pose2 pose;  // map frame
  int features = 0;
};

struct Candidate {
  std::uint64_t keyframe_id = 0;  // the seed: the closure would be attempted against it
  Pose2 pose;
  std::vector<std::uint64_t> members;
  double richness = 0;  // mean feature count of the members
};

struct CandidateOptions {
  int min_features = 20;
  double cluster_radius_m = 1.0;
  double cluster_heading_rad = 0.8;
  int min_keyframes = 3;
};

std::vector<Candidate> BuildCandidates(const std::vector<KeyframeInfo>& keyframes, const CandidateOptions& options);

struct TargetOptions {
  double du_threshold = 1.5;     // Delta U above which the planner is active
  double distance_weight = 0.2;  // per metre of travel, against log Delta U
  double richness_weight = 0.5;  // on log(richness)
  double min_distance_m = 1.0;   // candidates nearer than this are where the robot is: skipped
  Eigen::Matrix3d closure_noise =
      (Eigen::Matrix3d() << 0.05 * 0.05, 0, 0, 0, 0.05 * 0.05, 0, 0, 0, 0.03 * 0.03).finished();
};

struct Evaluated {
  Candidate candidate;
  double delta_u = 1;
  double distance_m = 0;
  double reward = 0;
};

struct TargetChoice {
  std::optional<Evaluated> target;  // the best reward, if any candidate was usable
  bool active = false;              // target's Delta U above the threshold
  std::vector<Evaluated> evaluated;
  std::vector<std::string> skipped;  // "<id>: <reason>"
};

// `joint(id)`: the 6x6 joint covariance of (robot, keyframe id), nullopt when unknown; `path_length(p)`:
// the travel distance to p, nullopt when unreachable. `inside(p)`: whether p counts (the region), null:
// all do.
TargetChoice SelectTarget(const std::vector<Candidate>& candidates, const Pose2& robot,
                          const std::function<std::optional<Eigen::Matrix<double, 6, 6>>(std::uint64_t)>& joint,
                          const std::function<std::optional<double>(const Pose2&)>& path_length,
                          const std::function<bool(const Pose2&)>& inside, const TargetOptions& options);

}  // namespace ralc::alc_planner
