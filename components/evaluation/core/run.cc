#include "components/evaluation/core/run.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "components/common/core/errors.h"
#include "components/vio/core/rigid_alignment.h"

namespace ralc::evaluation {

namespace fs = std::filesystem;

std::vector<StampedPose> ReadTrajectoryCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw common::InputError(path, "", "cannot read the file");
  std::string line;
  if (!std::getline(in, line)) throw common::InputError(path, "", "empty file (expected a CSV header)");
  const bool with_id = line.rfind("id,", 0) == 0;
  if (!with_id && line.rfind("stamp_ns,x,y,yaw", 0) != 0) {
    throw common::InputError(path, "", "header must start with stamp_ns,x,y,yaw or id,stamp_ns,x,y,yaw", 1);
  }
  std::vector<StampedPose> out;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::istringstream row(line);
    std::string field;
    std::vector<double> v;
    while (std::getline(row, field, ',') && v.size() < 5) {
      try {
        v.push_back(std::stod(field));
      } catch (const std::exception&) {
        throw common::InputError(path, "", "not a number: '" + field + "'", number);
      }
    }
    const std::size_t need = with_id ? 5 : 4;
    if (v.size() < need) throw common::InputError(path, "", "expected " + std::to_string(need) + " columns", number);
    StampedPose p;
    const std::size_t o = with_id ? 1 : 0;
    if (with_id) p.id = static_cast<std::uint64_t>(v[0]);
    p.stamp_ns = static_cast<common::TimeNs>(std::llround(v[o]));
    p.pose = Pose2{v[o + 1], v[o + 2], v[o + 3]};
    if (!std::isfinite(p.pose.x) || !std::isfinite(p.pose.y) || !std::isfinite(p.pose.theta)) {
      throw common::InputError(path, "", "non-finite pose", number);
    }
    out.push_back(p);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.stamp_ns < b.stamp_ns; });
  return out;
}

std::optional<Pose2> PoseAt(const std::vector<StampedPose>& trajectory, common::TimeNs stamp_ns,
                            common::TimeNs tolerance_ns) {
  const auto it = std::lower_bound(trajectory.begin(), trajectory.end(), stamp_ns,
                                   [](const StampedPose& p, common::TimeNs t) { return p.stamp_ns < t; });
  const StampedPose* best = nullptr;
  if (it != trajectory.end()) best = &*it;
  if (it != trajectory.begin()) {
    const StampedPose& prev = *std::prev(it);
    if (best == nullptr || stamp_ns - prev.stamp_ns < best->stamp_ns - stamp_ns) best = &prev;
  }
  if (best == nullptr || std::llabs(best->stamp_ns - stamp_ns) > tolerance_ns) return std::nullopt;
  return best->pose;
}

Grid GridFromPlan(const sim::FloorPlan& plan) { return sim::ToOccupancyGrid(plan); }

Grid ReadMapServerGrid(const std::string& yaml_path) { return GridFromPlan(sim::LoadMapServer(yaml_path)); }

ClosureScores JudgeClosures(const std::vector<ClosureRecord>& closures, const std::vector<StampedPose>& truth,
                            const ClosureBounds& bounds) {
  ClosureScores s;
  s.accepted = closures.size();
  for (const auto& c : closures) {
    const auto a = PoseAt(truth, c.from_stamp_ns), b = PoseAt(truth, c.to_stamp_ns);
    if (!a || !b) continue;
    ++s.judged;
    const Pose2 t = pose_graph::Between(*a, *b);
    const double et = std::hypot(c.measurement.x - t.x, c.measurement.y - t.y);
    const double er = std::abs(pose_graph::WrapAngle(c.measurement.theta - t.theta));
    s.max_error_m = std::max(s.max_error_m, et);
    s.max_error_rad = std::max(s.max_error_rad, er);
    if (et > bounds.max_error_m || er > bounds.max_error_rad) ++s.false_closures;
  }
  return s;
}

std::optional<Pose2> AlignToTruth(const std::vector<StampedPose>& keyframes, const std::vector<StampedPose>& truth) {
  std::vector<vio::PointPair> pairs;
  std::vector<int> use;
  for (const auto& k : keyframes) {
    const auto g = PoseAt(truth, k.stamp_ns);
    if (!g) continue;
    use.push_back(static_cast<int>(pairs.size()));
    pairs.push_back({{g->x, g->y}, {k.pose.x, k.pose.y}, 1.0});
  }
  if (pairs.size() < 3) return std::nullopt;
  return vio::FitRigid(pairs, use);
}

namespace {

std::optional<nlohmann::json> ReadJson(const fs::path& path) {
  if (!fs::exists(path)) return std::nullopt;
  std::ifstream in(path);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw common::InputError(path.string(), "", std::string("malformed JSON: ") + e.what());
  }
}

std::vector<StampedPose> ReadIfPresent(const fs::path& path) {
  return fs::exists(path) ? ReadTrajectoryCsv(path.string()) : std::vector<StampedPose>{};
}

// Matched (estimate, truth) poses at the keyframes' stamps; `source` gives the estimate at each stamp.
void Matched(const std::vector<StampedPose>& keyframes, const std::vector<StampedPose>& source,
             const std::vector<StampedPose>& truth, std::vector<Pose2>* est, std::vector<Pose2>* tru) {
  for (const auto& k : keyframes) {
    const auto g = PoseAt(truth, k.stamp_ns);
    const auto e = PoseAt(source, k.stamp_ns);
    if (!g || !e) continue;
    est->push_back(*e);
    tru->push_back(*g);
  }
}

// The map-from-reference transform from the two runs' alignments with the ground truth (before the
// registration); nullopt when either cannot be aligned.
std::optional<Pose2> AlignedMapFromReference(const std::vector<StampedPose>& keyframes,
                                             const std::vector<StampedPose>& truth, const fs::path& ref_dir) {
  const auto T_plan_map = AlignToTruth(keyframes, truth);
  const auto T_plan_ref =
      AlignToTruth(ReadIfPresent(ref_dir / "keyframes.csv"), ReadIfPresent(ref_dir / "ground_truth.csv"));
  if (!T_plan_map || !T_plan_ref) return std::nullopt;
  return T_plan_map->Inverse() * *T_plan_ref;
}

}  // namespace

Metrics EvaluateRun(const std::string& run_dir, const EvaluateOptions& options) {
  const fs::path dir(run_dir);
  if (!fs::is_directory(dir)) throw common::InputError(run_dir, "", "not a directory");
  Metrics m;
  const auto truth = ReadIfPresent(dir / "ground_truth.csv");
  const auto odometry = ReadIfPresent(dir / "odometry.csv");
  const auto keyframes = ReadIfPresent(dir / "keyframes.csv");
  if (truth.size() >= 2) {
    double travelled = 0;
    for (std::size_t i = 1; i < truth.size(); ++i)
      travelled += std::hypot(truth[i].pose.x - truth[i - 1].pose.x, truth[i].pose.y - truth[i - 1].pose.y);
    m["path_length_m"] = travelled;
    m["duration_s"] = common::NsToSeconds(truth.back().stamp_ns - truth.front().stamp_ns);
  }
  if (!keyframes.empty()) m["keyframes_final"] = static_cast<double>(keyframes.size());
  // The trajectory of `source` at the keyframes' stamps against the ground truth, as <prefix>_m etc.
  auto score = [&](const std::vector<StampedPose>& source, const std::string& ate, const std::string& rpe) {
    std::vector<Pose2> est, tru;
    Matched(keyframes, source, truth, &est, &tru);
    if (est.size() < 3) return;
    const auto s = CompareTrajectories(est, tru, options.rpe_segment_m);
    m[ate + "_m"] = s.ate_m;
    m[rpe + "_m"] = s.rpe_m;
    m[rpe + "_rad"] = s.rpe_rad;
  };
  if (!keyframes.empty() && !truth.empty()) {
    score(keyframes, "ate", "rpe");
    if (!odometry.empty()) score(odometry, "ate_odom", "rpe_odom");
  }
  if (const auto pg = ReadJson(dir / "pose_graph.json")) {
    try {
      std::vector<ClosureRecord> closures;
      for (const auto& c : pg->at("closures")) {
        closures.push_back({c.at("from").get<std::uint64_t>(), c.at("to").get<std::uint64_t>(),
                            c.at("from_stamp_ns").get<common::TimeNs>(), c.at("to_stamp_ns").get<common::TimeNs>(),
                            Pose2{c.at("x").get<double>(), c.at("y").get<double>(), c.at("theta").get<double>()}});
      }
      m["loop_closures"] = static_cast<double>(closures.size());
      m["closure_candidates"] = pg->at("candidates_tried").get<double>();
      double rejected = 0;
      for (const auto& [reason, count] : pg->at("rejected").items()) rejected += count.get<double>();
      m["closures_rejected"] = rejected;
      m["pgo_runs"] = pg->at("optimizations").get<double>();
      if (m["pgo_runs"] > 0) {
        m["pgo_time_mean_ms"] = 1e3 * pg->at("total_optimization_s").get<double>() / m["pgo_runs"];
        if (pg->contains("total_optimization_cpu_s")) {
          m["pgo_cpu_time_mean_ms"] = 1e3 * pg->at("total_optimization_cpu_s").get<double>() / m["pgo_runs"];
        }
      }
      m["keyframes_created"] = pg->at("keyframes").get<double>();
      // keyframes.csv holds every keyframe (marginalized ones through their anchors): the graph's own
      // count at the end is the report's.
      if (pg->contains("nodes")) m["keyframes_final"] = pg->at("nodes").get<double>();
      if (!truth.empty()) {
        const auto s = JudgeClosures(closures, truth, options.closure_bounds);
        m["false_closures"] = static_cast<double>(s.false_closures);
        m["closures_judged"] = static_cast<double>(s.judged);
        m["max_closure_error_m"] = s.max_error_m;
        m["max_closure_error_rad"] = s.max_error_rad;
      }
    } catch (const nlohmann::json::exception& e) {
      throw common::InputError((dir / "pose_graph.json").string(), "", e.what());
    }
  }
  if (const auto sensing = ReadJson(dir / "sensing.json")) {
    try {
      m["submaps"] = sensing->at("submaps").get<double>();
    } catch (const nlohmann::json::exception& e) {
      throw common::InputError((dir / "sensing.json").string(), "", e.what());
    }
  }
  const fs::path map_yaml = dir / "map.yaml";
  if (!fs::exists(map_yaml)) {
    if (!options.reference_dir.empty() || !options.plan.empty()) {
      throw common::InputError(map_yaml.string(), "",
                               "not found: the map metrics (plan, reference) need the run's map");
    }
    return m;
  }
  const Grid map = ReadMapServerGrid(map_yaml.string());
  // The map's frame is the pose graph's; the keyframes against the ground truth place it in the plan.
  const auto T_plan_map = AlignToTruth(keyframes, truth);
  if (!options.plan.empty() && T_plan_map) {
    const Grid plan = GridFromPlan(sim::LoadPlan(options.plan, options.plans_dir));
    const auto plan_classes = Classify(plan);
    const auto known = ResampleInto(map, T_plan_map->Inverse(), plan);
    m["coverage"] =
        Coverage(known, plan_classes, plan, truth.front().pose.x, truth.front().pose.y, options.robot_radius_m);
    // The map's occupied cells near the plan's walls (any non-free plan cell).
    std::vector<bool> walls(plan_classes.size());
    for (std::size_t i = 0; i < walls.size(); ++i) walls[i] = plan_classes[i] != CellClass::kFree;
    const auto to_wall = DistanceTransform(walls, plan.width, plan.height, 1e9);
    const auto map_classes = Classify(map);
    std::size_t occupied = 0, on_walls = 0;
    for (int r = 0; r < map.height; ++r) {
      for (int c = 0; c < map.width; ++c) {
        if (map_classes[static_cast<std::size_t>(r) * map.width + c] != CellClass::kOccupied) continue;
        ++occupied;
        const Pose2 p = *T_plan_map * Pose2{map.origin_x + (c + 0.5) * map.resolution_m,
                                            map.origin_y + (r + 0.5) * map.resolution_m, 0.0};
        const int pc = static_cast<int>(std::floor((p.x - plan.origin_x) / plan.resolution_m));
        const int pr = static_cast<int>(std::floor((p.y - plan.origin_y) / plan.resolution_m));
        const double tolerance = options.wall_tolerance_m + 0.5 * plan.resolution_m;
        if (pc >= 0 && pr >= 0 && pc < plan.width && pr < plan.height) {
          on_walls += to_wall[static_cast<std::size_t>(pr) * plan.width + pc] * plan.resolution_m <= tolerance;
        } else {
          // Outside the plan (solid to the simulator): on a wall when near the plan's edge.
          const double dx =
              std::max({plan.origin_x - p.x, 0.0, p.x - (plan.origin_x + plan.width * plan.resolution_m)});
          const double dy =
              std::max({plan.origin_y - p.y, 0.0, p.y - (plan.origin_y + plan.height * plan.resolution_m)});
          on_walls += std::hypot(dx, dy) <= tolerance;
        }
      }
    }
    if (occupied > 0) m["map_on_walls"] = static_cast<double>(on_walls) / occupied;
  }
  if (!options.reference_dir.empty()) {
    const fs::path ref_dir(options.reference_dir);
    if (!fs::exists(ref_dir / "map.yaml")) {
      throw common::InputError(options.reference_dir, "", "no map.yaml in the reference run");
    }
    const Grid ref = ReadMapServerGrid((ref_dir / "map.yaml").string());
    const auto aligned = AlignedMapFromReference(keyframes, truth, ref_dir);
    if (!aligned) {
      throw common::InputError(options.reference_dir, "",
                               "keyframes.csv and ground_truth.csv are needed in both runs to align the maps");
    }
    const Pose2 T_aligned = *aligned;
    const auto ref_classes = Classify(ref);
    const auto unregistered =
        CompareMaps(ResampleInto(map, T_aligned, ref), ref_classes, ref.width, ref.height, ref.resolution_m);
    m["miou_unregistered"] = unregistered.miou;
    const Pose2 T_map_ref = RegisterMaps(map, ref, T_aligned, options.registration);
    const Pose2 shift = T_map_ref * T_aligned.Inverse();
    m["map_registration_m"] = std::hypot(shift.x, shift.y);
    m["map_registration_rad"] = std::abs(shift.theta);
    const auto scores =
        CompareMaps(ResampleInto(map, T_map_ref, ref), ref_classes, ref.width, ref.height, ref.resolution_m);
    m["iou_occupied"] = scores.iou_occupied;
    m["iou_free"] = scores.iou_free;
    m["miou"] = scores.miou;
    m["dte_occupied_m"] = scores.dte_occupied_m;
    m["dte_free_m"] = scores.dte_free_m;
    m["mdte_m"] = scores.mdte_m;
  }
  return m;
}

sim::RgbImage RenderMap(const Grid& map, const std::vector<Pose2>& trajectory, int ppc, double robot_radius_m,
                        double max_step_m) {
  sim::RgbImage img;
  img.width = map.width * ppc;
  img.height = map.height * ppc;
  img.rgb.assign(static_cast<std::size_t>(img.width) * img.height * 3, 0);
  const auto classes = Classify(map);
  // Cells the trajectory's disc covers, and its centre line.
  std::vector<std::uint8_t> swept(classes.size(), 0);
  const int rad = static_cast<int>(std::ceil(robot_radius_m / map.resolution_m));
  auto mark = [&](double x, double y, std::uint8_t v, int radius) {
    const int c0 = map.Col(x), r0 = map.Row(y);
    for (int r = r0 - radius; r <= r0 + radius; ++r)
      for (int c = c0 - radius; c <= c0 + radius; ++c)
        if (map.InBounds(c, r) && (c - c0) * (c - c0) + (r - r0) * (r - r0) <= radius * radius)
          swept[map.Index(c, r)] = std::max(swept[map.Index(c, r)], v);
  };
  // Along the trajectory: the disc (1), then the centre line on top (2).
  auto sweep = [&](std::uint8_t v, int radius) {
    for (std::size_t i = 0; i < trajectory.size(); ++i) {
      const Pose2& a = trajectory[i];
      const Pose2& next = i + 1 < trajectory.size() ? trajectory[i + 1] : a;
      const Pose2& b = std::hypot(next.x - a.x, next.y - a.y) <= max_step_m ? next : a;  // a jump: not joined
      const int steps = std::max(1, static_cast<int>(std::hypot(b.x - a.x, b.y - a.y) / (0.5 * map.resolution_m)));
      for (int k = 0; k < steps; ++k) {
        const double t = static_cast<double>(k) / steps;
        mark(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), v, radius);
      }
    }
  };
  sweep(1, rad);
  sweep(2, 0);
  if (!trajectory.empty()) mark(trajectory.front().x, trajectory.front().y, 3, rad);
  for (int row = 0; row < map.height; ++row) {
    for (int col = 0; col < map.width; ++col) {
      const int k = map.Index(col, row);
      std::uint8_t r = 160, g = 160, b = 160;  // unknown
      if (classes[k] == CellClass::kFree) r = 210, g = 230, b = 255;
      if (swept[k] == 1 && classes[k] != CellClass::kOccupied) r = 255, g = 220, b = 60;
      if (swept[k] == 2) r = 150, g = 100, b = 0;
      if (swept[k] == 3) r = 0, g = 170, b = 0;
      if (classes[k] == CellClass::kOccupied) r = g = b = 0;
      for (int dy = 0; dy < ppc; ++dy)
        for (int dx = 0; dx < ppc; ++dx) img.Set(col * ppc + dx, (map.height - 1 - row) * ppc + dy, r, g, b);
    }
  }
  return img;
}

std::optional<Pose2> MapFromReference(const std::string& run_dir, const Grid& map, const std::string& reference_dir,
                                      const Grid& ref, const RegistrationOptions& registration) {
  const fs::path dir(run_dir);
  const auto aligned = AlignedMapFromReference(ReadIfPresent(dir / "keyframes.csv"),
                                               ReadIfPresent(dir / "ground_truth.csv"), fs::path(reference_dir));
  if (!aligned) return std::nullopt;
  return RegisterMaps(map, ref, *aligned, registration);
}

sim::RgbImage RenderOverlay(const Grid& map, const Grid& ref, const Pose2& T_map_ref, int ppc) {
  sim::RgbImage img;
  img.width = ref.width * ppc;
  img.height = ref.height * ppc;
  img.rgb.assign(static_cast<std::size_t>(img.width) * img.height * 3, 255);
  const auto test = ResampleInto(map, T_map_ref, ref);
  const auto reference = Classify(ref);
  for (int row = 0; row < ref.height; ++row) {
    for (int col = 0; col < ref.width; ++col) {
      const std::size_t k = static_cast<std::size_t>(row) * ref.width + col;
      const CellClass t = test[k], r = reference[k];
      std::uint8_t cr = 255, cg = 255, cb = 255;  // unknown to both
      if (t == CellClass::kOccupied && r == CellClass::kOccupied) {
        cr = cg = cb = 0;
      } else if (r == CellClass::kOccupied) {
        cr = 30, cg = 90, cb = 230;
      } else if (t == CellClass::kOccupied) {
        cr = 230, cg = 40, cb = 30;
      } else if (t == CellClass::kFree) {
        cr = cg = cb = 225;
      } else if (r == CellClass::kFree) {
        cr = 215, cg = 230, cb = 255;
      }
      for (int dy = 0; dy < ppc; ++dy)
        for (int dx = 0; dx < ppc; ++dx) img.Set(col * ppc + dx, (ref.height - 1 - row) * ppc + dy, cr, cg, cb);
    }
  }
  return img;
}

std::string MetricsJson(const Metrics& metrics) {
  std::ostringstream out;
  out << "{\n";
  std::size_t k = 0;
  for (const auto& [key, value] : metrics) {
    out << "  \"" << key << "\": ";
    if (std::isfinite(value) && value == std::floor(value) && std::abs(value) < 1e15) {
      out << static_cast<long long>(value);
    } else if (std::isfinite(value)) {
      out << std::setprecision(6) << value;
    } else {
      out << "null";
    }
    out << (++k < metrics.size() ? ",\n" : "\n");
  }
  out << "}\n";
  return out.str();
}

}  // namespace ralc::evaluation
