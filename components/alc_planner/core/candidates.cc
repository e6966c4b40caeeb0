#include "components/alc_planner/core/candidates.h"

#include <algorithm>
#include <cmath>

namespace ralc::alc_planner {

std::vector<Candidate> BuildCandidates(const std::vector<KeyframeInfo>& keyframes, const CandidateOptions& o) {
  std::vector<const KeyframeInfo*> rich;
  for (const KeyframeInfo& k : keyframes) {
    if (k.features >= o.min_features) rich.push_back(&k);
  }
  // Richest first (ties: lower id), so that each group forms around its best-seen keyframe.
  std::sort(rich.begin(), rich.end(), [](const KeyframeInfo* a, const KeyframeInfo* b) {
    return a->features != b->features ? a->features > b->features : a->id < b->id;
  });
  std::vector<bool> used(rich.size(), false);
  std::vector<Candidate> out;
  for (std::size_t i = 0; i < rich.size(); ++i) {
    if (used[i]) continue;
    const KeyframeInfo& seed = *rich[i];
    std::vector<std::size_t> group{i};
    for (std::size_t j = i + 1; j < rich.size(); ++j) {
      if (used[j]) continue;
      const KeyframeInfo& k = *rich[j];
      if (std::hypot(k.pose.x - seed.pose.x, k.pose.y - seed.pose.y) > o.cluster_radius_m) continue;
      if (std::abs(pose_graph::WrapAngle(k.pose.theta - seed.pose.theta)) > o.cluster_heading_rad) continue;
      group.push_back(j);
    }
    if (static_cast<int>(group.size()) < o.min_keyframes) continue;  // the seed may still join a later group
    Candidate c;
    c.keyframe_id = seed.id;
    c.pose = seed.pose;
    double sum = 0;
    for (const std::size_t g : group) {
      used[g] = true;
      c.members.push_back(rich[g]->id);
      sum += rich[g]->features;
    }
    c.richness = sum / static_cast<double>(group.size());
    out.push_back(std::move(c));
  }
  return out;
}

TargetChoice SelectTarget(const std::vector<Candidate>& candidates, const Pose2& robot,
                          const std::function<std::optional<Eigen::Matrix<double, 6, 6>>(std::uint64_t)>& joint,
                          const std::function<std::optional<double>(const Pose2&)>& path_length,
                          const std::function<bool(const Pose2&)>& inside, const TargetOptions& o) {
  TargetChoice choice;
  for (const Candidate& c : candidates) {
    const std::string id = std::to_string(c.keyframe_id) + ": ";
    if (inside && !inside(c.pose)) {
      choice.skipped.push_back(id + "outside the region");
      continue;
    }
    if (std::hypot(c.pose.x - robot.x, c.pose.y - robot.y) < o.min_distance_m) {
      choice.skipped.push_back(id + "the robot is there");
      continue;
    }
    const auto sigma = joint(c.keyframe_id);
    if (!sigma) {
      choice.skipped.push_back(id + "no joint covariance");
      continue;
    }
    const auto distance = path_length(c.pose);
    if (!distance) {
      choice.skipped.push_back(id + "unreachable");
      continue;
    }
    Evaluated e;
    e.candidate = c;
    const UncertaintyReduction u = ComputeUncertaintyReduction(robot, c.pose, *sigma, o.closure_noise);
    e.delta_u = u.ratio;
    e.distance_m = *distance;
    e.reward = u.log_ratio - o.distance_weight * *distance + o.richness_weight * std::log(std::max(1.0, c.richness));
    choice.evaluated.push_back(e);
    if (!choice.target || e.reward > choice.target->reward) choice.target = e;
  }
  choice.active = choice.target && choice.target->delta_u > o.du_threshold;
  return choice;
}

}  // namespace ralc::alc_planner
