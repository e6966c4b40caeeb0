// `ralc map export -o STEM`: the global map as map_server files (STEM.pgm + STEM.yaml, what Nav2's
// map_server loads), from a running mapper (mapping/global_map, latched) or from a checkpoint.

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>

#include "components/checkpointer/core/checkpoint_file.h"
#include "components/checkpointer/core/grid_codec.h"
#include "components/cli/commands.h"
#include "components/cli/guarded.h"
#include "components/common/core/errors.h"
#include "components/common/core/topics.h"
#include "components/common/dds/participant.h"
#include "components/common/dds/pubsub.h"
#include "components/grid/node/map_inputs.h"
#include "components/mapper/core/global_map.h"
#include "idl/ralc_msgs.h"

namespace ralc::cli {
namespace {

namespace fs = std::filesystem;

struct MapExportArgs {
  std::string out;
  std::string checkpoint;  // DIR (or its run directory) or FILE; empty: live
  int domain = -1;
  std::string profile;
  double wait_s = 5.0;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
};

grid::OccupancyGrid FromCheckpoint(const std::string& target, std::string* source) {
  std::optional<checkpointer::LoadedCheckpoint> loaded;
  if (fs::is_regular_file(target)) {
    loaded = checkpointer::ReadCheckpointFile(target);
  } else {
    std::string dir = target;
    if (fs::is_directory(fs::path(target) / "checkpoints")) dir = (fs::path(target) / "checkpoints").string();
    if (!fs::is_directory(dir)) throw common::InputError(target, "", "no such checkpoint file or directory");
    std::vector<checkpointer::CheckpointError> skipped;
    loaded = checkpointer::CheckpointDir(dir).LoadLatest(&skipped);
    for (const auto& e : skipped) std::fprintf(stderr, "ralc map export: skipped %s\n", e.what());
    if (!loaded) throw common::InputError(dir, "", "no checkpoint there verifies");
  }
  if (!loaded->body.has_map() || !loaded->body.map().has_global() || loaded->body.map().global().width() == 0) {
    throw common::InputError(loaded->path, "", "the checkpoint holds no global map");
  }
  *source = loaded->path;
  return checkpointer::GetGrid(loaded->body.map().global());
}

grid::OccupancyGrid FromLive(const MapExportArgs& a, std::string* source) {
  const int domain = a.domain >= 0 ? a.domain : dds::DefaultDomainId();
  dds::ValidateDomainId(domain);
  dds::ParticipantOptions po{"ralc_map_export", domain, dds::ResolveProfileFile(a.profile)};
  po.identity = "monitor";  // with DDS Security ($RALC_SECURITY_DIR)
  dds::Participant participant(po);
  std::mutex mutex;
  std::condition_variable cv;
  std::optional<grid::OccupancyGrid> map;
  std::string bad;
  dds::Subscriber<ralc_msgs::OccupancyGrid> sub(participant, common::topics::kGlobalMap,
                                                [&](const ralc_msgs::OccupancyGrid& m) {
                                                  std::lock_guard<std::mutex> lock(mutex);
                                                  if (map) return;
                                                  map = grid::FromMsg(m);
                                                  if (!map) bad = "a malformed map (its size and data disagree)";
                                                  cv.notify_all();
                                                });
  std::unique_lock<std::mutex> lock(mutex);
  cv.wait_for(lock, std::chrono::duration<double>(a.wait_s), [&] { return map.has_value() || !bad.empty(); });
  if (!map) {
    throw std::runtime_error(!bad.empty()
                                 ? "mapping/global_map: " + bad
                                 : "no map on mapping/global_map within " + std::to_string(a.wait_s) + " s on domain " +
                                       std::to_string(domain) + " (is a mapper running? ralc topic list)");
  }
  *source = "mapping/global_map on domain " + std::to_string(domain);
  return *map;
}

int RunExport(const MapExportArgs& a) {
  if (a.out.empty()) throw common::InputError("", "-o", "give the output stem: ralc map export -o maps/home");
  if (!(a.free_thresh > 0 && a.free_thresh < a.occupied_thresh && a.occupied_thresh < 1)) {
    throw common::InputError("", "--occupied-thresh", "need 0 < free_thresh < occupied_thresh < 1");
  }
  std::string source;
  const grid::OccupancyGrid g = a.checkpoint.empty() ? FromLive(a, &source) : FromCheckpoint(a.checkpoint, &source);
  mapper::MapperOptions o;
  o.resolution_m = g.resolution_m;
  o.occupied_threshold = a.occupied_thresh;
  o.free_threshold = a.free_thresh;
  if (const fs::path parent = fs::path(a.out).parent_path(); !parent.empty()) fs::create_directories(parent);
  mapper::ExportMapServer(g, a.out, o);
  std::size_t known = 0;
  for (const auto v : g.data) known += v >= 0 ? 1 : 0;
  std::printf("wrote %s.pgm and %s.yaml: %dx%d cells at %.3f m, %.1f m^2 known, from %s\n", a.out.c_str(),
              a.out.c_str(), g.width, g.height, g.resolution_m, known * g.resolution_m * g.resolution_m,
              source.c_str());
  return common::kExitOk;
}

}  // namespace

void AddMapCommand(CLI::App& parent, int& exit_code) {
  CLI::App* cmd = parent.add_subcommand("map", "Maps: export for Nav2's map_server");
  cmd->require_subcommand(1);
  static MapExportArgs args;
  CLI::App* ex =
      cmd->add_subcommand("export", "Write STEM.pgm + STEM.yaml (map_server) from a running mapper or a checkpoint");
  ex->add_option("-o,--output", args.out, "output stem (STEM.pgm, STEM.yaml)")->required();
  ex->add_option("--checkpoint", args.checkpoint,
                 "a checkpoint file, or a directory (a run's or its checkpoints/): the newest that verifies");
  ex->add_option("--wait", args.wait_s, "seconds to wait for the live map")->capture_default_str();
  ex->add_option("--occupied-thresh", args.occupied_thresh, "map_server occupied_thresh")->capture_default_str();
  ex->add_option("--free-thresh", args.free_thresh, "map_server free_thresh")->capture_default_str();
  ex->add_option("--domain", args.domain, "DDS domain id (default: $RALC_DOMAIN_ID, else 0)");
  ex->add_option("--profile", args.profile, "Fast DDS XML profile (default: localhost-only)");
  ex->callback([&exit_code] { exit_code = Guarded([] { return RunExport(args); }); });
}

}  // namespace ralc::cli
