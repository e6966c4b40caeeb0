// `ralc bench sim`: simulated seconds per wall second of the simulator core with every sensor on, driven by
// a simple reactive wanderer (forward, turn away from near depth returns). One thread, no DDS: what the
// simulator itself costs.
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"
#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/core/simulator.h"

namespace ralc::cli {
namespace {

struct BenchSimFlags {
  std::string plan = "home";
  double sim_seconds = 300;
  std::int64_t seed = 1;
  bool json = false;
};

int RunBenchSim(const BenchSimFlags& flags) {
  sim::FloorPlan plan;
  try {
    if (!(flags.sim_seconds > 0)) throw common::InputError("", "--seconds", "must be > 0");
    plan = sim::LoadPlan(flags.plan, sim::DefaultPlansDir());
  } catch (const common::InputError& e) {
    std::cerr << "ralc bench sim: error: " << e.what() << std::endl;
    return common::kExitBadInput;
  }
  sim::SimOptions options;
  options.seed = flags.seed;
  sim::Simulator simulator(plan, options);
  const auto ticks = static_cast<std::uint64_t>(std::ceil(flags.sim_seconds / options.tick_s));
  std::size_t imu = 0, wheels = 0, depth = 0, features = 0, observations = 0, rays = 0;
  double v = 0.4, w = 0.0;
  int turning = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint64_t i = 0; i < ticks; ++i) {
    simulator.Command(v, w);
    const sim::TickOutput out = simulator.Tick();
    imu += out.imu.size();
    wheels += out.wheels.size();
    features += out.features.size();
    for (const auto& f : out.features) observations += f.observations.size();
    for (const auto& d : out.depth) {
      ++depth;
      rays += d.ranges.size();
      // Wander: turn on the spot while anything in the middle third is closer than 0.6 m.
      float nearest = std::numeric_limits<float>::infinity();
      const std::size_t n = d.ranges.size();
      for (std::size_t k = n / 3; k < 2 * n / 3; ++k) {
        if (!std::isnan(d.ranges[k])) nearest = std::min(nearest, d.ranges[k]);
      }
      if (nearest < 0.6f || turning > 0) {
        if (turning == 0) turning = 8 + static_cast<int>(i % 12);
        --turning;
        v = 0.0;
        w = (i / 200) % 2 == 0 ? 1.2 : -1.2;
      } else {
        v = 0.4;
        w = 0.15 * std::sin(static_cast<double>(i) / 37.0);
      }
    }
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double sim_s = common::NsToSeconds(simulator.now_ns());
  const double rtf = sim_s / wall_s;
  std::printf("ralc bench sim: plan %s (%.1f m^2 free, %zu landmarks), %.0f s simulated in %.2f s wall\n",
              plan.name.c_str(), plan.FreeArea_m2(), simulator.landmarks().size(), sim_s, wall_s);
  std::printf("  ticks/s %.0f, real-time factor %.1f (target >= 50 on home)\n", ticks / wall_s, rtf);
  std::printf(
      "  produced: %zu IMU, %zu wheel, %zu depth (%zu rays), %zu feature frames (%zu observations); %d collisions\n",
      imu, wheels, depth, rays, features, observations, simulator.world().collisions());
  if (flags.json) {
    nlohmann::json j{{"plan", plan.name},
                     {"sim_seconds", sim_s},
                     {"wall_seconds", wall_s},
                     {"rtf", rtf},
                     {"ticks_per_second", ticks / wall_s},
                     {"imu", imu},
                     {"wheels", wheels},
                     {"depth", depth},
                     {"features", features},
                     {"observations", observations},
                     {"collisions", simulator.world().collisions()},
                     {"target_rtf", 50.0},
                     {"target_met", rtf >= 50.0}};
    std::printf("%s\n", j.dump().c_str());
  }
  return common::kExitOk;
}

}  // namespace

void AddBenchSimCommand(CLI::App& bench, int& exit_code) {
  auto flags = std::make_shared<BenchSimFlags>();
  auto* cmd = bench.add_subcommand("sim", "Simulator speed with all sensors on (sim seconds per wall second)");
  cmd->add_option("--plan", flags->plan, "Built-in plan or floor-plan file")->capture_default_str();
  cmd->add_option("--seconds", flags->sim_seconds, "Simulated seconds to run")->capture_default_str();
  cmd->add_option("--seed", flags->seed, "Random seed")->capture_default_str();
  cmd->add_flag("--json", flags->json, "End with one JSON line (rtf, ...)");
  cmd->callback([flags, &exit_code] { exit_code = RunBenchSim(*flags); });
}

}  // namespace ralc::cli
