// `ralc sim ...`: simulator tools that need no DDS.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"
#include "components/common/core/process_info.h"
#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/core/render.h"
#include "sim_bridge/core/sensors.h"
#include "sim_bridge/core/walls.h"
#include "sim_bridge/core/world.h"

namespace ralc::cli {

namespace {

struct RenderFlags {
  std::string plan;
  std::string output;
  std::vector<double> dock;
  int scale = 2;
  std::int64_t seed = 1;
};

int RunRender(const RenderFlags& flags) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  try {
    const sim::FloorPlan plan = sim::LoadPlan(flags.plan, sim::DefaultPlansDir());
    const auto t_load = Clock::now();
    sim::Pose2 dock;
    if (flags.dock.empty()) {
      dock = sim::ChooseDock(plan);
    } else {
      if (flags.dock.size() != 3) throw common::InputError("", "--dock", "expected x,y,yaw");
      dock = sim::Pose2{flags.dock[0], flags.dock[1], flags.dock[2]};
    }
    // Building the physics world checks the dock against the walls exactly as the simulator will.
    const sim::SimWorld world(plan, sim::RobotOptions{}, dock);
    const auto t_world = Clock::now();
    sim::RenderOptions options;
    options.pixels_per_cell = flags.scale;
    std::vector<std::pair<double, double>> landmarks;
    for (const auto& l : sim::PlaceLandmarks(plan, sim::FeatureOptions{}, static_cast<std::uint64_t>(flags.seed))) {
      landmarks.emplace_back(l.x, l.y);
    }
    sim::WritePng(sim::RenderPlan(plan, dock, landmarks, options), flags.output);
    const auto t_end = Clock::now();
    auto s = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
    std::printf(
        "%s: %d x %d cells at %.3f m (%.1f x %.1f m), free %.1f m^2, %zu wall fixtures, %zu landmarks, dock (%.2f, "
        "%.2f, %.2f)\n",
        plan.name.c_str(), plan.width, plan.height, plan.resolution_m, plan.width_m(), plan.height_m(),
        plan.FreeArea_m2(), world.wall_fixture_count(), landmarks.size(), dock.x, dock.y, dock.yaw);
    std::printf("load %.3f s, world build %.3f s, render %.3f s -> %s\n", s(t_load - t0), s(t_world - t_load),
                s(t_end - t_world), flags.output.c_str());
    return common::kExitOk;
  } catch (const common::InputError& e) {
    std::cerr << "ralc sim render: error: " << e.what() << std::endl;
    return common::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "ralc sim render: " << e.what() << std::endl;
    return common::kExitFailure;
  }
}

}  // namespace

void AddSimCommand(CLI::App& parent, int& exit_code) {
  auto* sim = parent.add_subcommand("sim", "Simulator tools: render a floor plan");
  sim->require_subcommand(1);
  auto flags = std::make_shared<RenderFlags>();
  auto* render = sim->add_subcommand("render", "Draw a plan's walls, free space, landmarks and dock into a PNG");
  render->add_option("--plan", flags->plan, "Built-in plan (home, office, two_rooms) or a map_server .yaml / HouseExpo .json")
      ->required();
  render->add_option("-o,--output", flags->output, "PNG file to write")->required();
  render->add_option("--dock", flags->dock, "Dock pose x,y,yaw in metres/radians (default: chosen automatically)")
      ->delimiter(',');
  render->add_option("--seed", flags->seed, "Seed of the landmark placement")->capture_default_str();
  render->add_option("--scale", flags->scale, "Pixels per map cell")->check(CLI::Range(1, 16))->capture_default_str();
  render->callback([flags, &exit_code] { exit_code = RunRender(*flags); });
}

}  // namespace ralc::cli
