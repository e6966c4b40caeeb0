// `ralc checkpoint list|inspect|verify`: the per-region checkpoints of an exploration
// (components/checkpointer/core/checkpoint_file.h, docs/checkpoints.md).
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "components/checkpointer/core/checkpoint_file.h"
#include "components/cli/commands.h"
#include "components/common/core/errors.h"

namespace ralc::cli {

namespace {

namespace fs = std::filesystem;
using checkpointer::CheckpointDir;
using checkpointer::CheckpointError;

// A run directory (`ralc explore --out DIR`) holds its checkpoints in DIR/checkpoints/.
std::string CheckpointsOf(const std::string& dir) {
  const fs::path sub = fs::path(dir) / "checkpoints";
  if (fs::is_directory(sub) && CheckpointDir(dir).List().empty()) return sub.string();
  return dir;
}

std::string WallTime(std::int64_t unix_ns) {
  const std::time_t t = static_cast<std::time_t>(unix_ns / 1000000000LL);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

const char* PhaseName(checkpoint::RegionPhase p) {
  switch (p) {
    case checkpoint::REGION_DISCOVERY: return "discovery";
    case checkpoint::REGION_REFINEMENT: return "refinement";
    case checkpoint::REGION_COMPLETED: return "completed";
    default: return "unknown";
  }
}

nlohmann::json Summary(const checkpointer::LoadedCheckpoint& c) {
  const auto& h = c.header;
  const auto& g = c.body.pose_graph();
  std::map<std::string, int> by_kind;
  for (const auto& f : g.relatives()) by_kind[checkpoint::FactorKind_Name(f.kind())]++;
  nlohmann::json j;
  j["file"] = c.path;
  j["header"] = {{"format_version", h.format_version()},
                 {"software_version", h.software_version()},
                 {"created", WallTime(h.created_unix_ns())},
                 {"stamp_s", static_cast<double>(h.stamp_ns()) * 1e-9},
                 {"region_id", h.region_id()},
                 {"sequence", h.sequence()},
                 {"plan", h.plan()},
                 {"body_size", h.body_size()},
                 {"body_crc32", h.body_crc32()}};
  j["pose_graph"] = {{"nodes", g.nodes_size()},           {"relative_factors", by_kind},
                     {"dense_factors", g.denses_size()},  {"prior_factors", g.priors_size()},
                     {"keyframes", g.keyframes_size()},   {"marginalized", g.marginalized_size()},
                     {"loop_closures", g.closures_size()}};
  const auto& m = c.body.map();
  j["map"] = {{"submaps", m.submaps_size()},
              {"global",
               {{"width", m.global().width()},
                {"height", m.global().height()},
                {"resolution", m.global().resolution()},
                {"compressed_bytes", m.global().cells_zlib().size()}}}};
  j["regions"] = nlohmann::json::array();
  for (const auto& r : c.body.regions().regions()) {
    j["regions"].push_back({{"id", r.id()},
                            {"phase", PhaseName(r.phase())},
                            {"min", {r.min_x(), r.min_y()}},
                            {"max", {r.max_x(), r.max_y()}},
                            {"keyframes", r.keyframes_size()},
                            {"anchors", r.anchors_size()}});
  }
  const auto& e = c.body.explorer();
  j["explorer"] = {{"method", e.method()}, {"cycle", e.cycle()}, {"regions_completed", e.regions_completed()}};
  for (const auto& [k, v] : e.counters()) j["explorer"]["counters"][k] = v;
  return j;
}

int RunList(const std::string& dir_in) {
  const std::string dir = CheckpointsOf(dir_in);
  if (!fs::is_directory(dir)) {
    std::fprintf(stderr, "ralc checkpoint list: error: %s: not a directory\n", dir.c_str());
    return common::kExitBadInput;
  }
  const auto entries = CheckpointDir(dir).List();
  if (entries.empty()) {
    std::printf("%s: no checkpoints\n", dir.c_str());
    return common::kExitOk;
  }
  std::printf("%-36s %8s %6s %-20s %10s %10s  %s\n", "FILE", "SEQUENCE", "REGION", "CREATED", "SIM TIME", "BYTES",
              "STATUS");
  for (const auto& e : entries) {
    try {
      const auto c = checkpointer::ReadCheckpointFile(e.path);
      std::printf("%-36s %8llu %6u %-20s %9.1fs %10llu  ok\n", e.file.c_str(),
                  static_cast<unsigned long long>(e.sequence), e.region_id,
                  WallTime(c.header.created_unix_ns()).c_str(), static_cast<double>(c.header.stamp_ns()) * 1e-9,
                  static_cast<unsigned long long>(fs::file_size(e.path)));
    } catch (const CheckpointError& err) {
      std::printf("%-36s %8llu %6u %-20s %10s %10llu  BAD: %s\n", e.file.c_str(),
                  static_cast<unsigned long long>(e.sequence), e.region_id, "-", "-",
                  static_cast<unsigned long long>(fs::file_size(e.path)), err.fault().c_str());
    }
  }
  return common::kExitOk;
}

int RunInspect(const std::string& target, bool json) {
  try {
    checkpointer::LoadedCheckpoint c;
    if (fs::is_directory(target)) {
      std::vector<CheckpointError> skipped;
      const auto latest = CheckpointDir(CheckpointsOf(target)).LoadLatest(&skipped);
      // One write per message: stderr is unbuffered, and a message written in pieces can be split by the
      // output of stdout where both reach one reader (checkpoint_cli_test once saw it so).
      for (const auto& s : skipped) std::fprintf(stderr, "ralc checkpoint inspect: skipped %s\n", s.what());
      if (!latest) {
        std::fprintf(stderr, "ralc checkpoint inspect: error: %s: no checkpoint that verifies\n", target.c_str());
        return common::kExitFailure;
      }
      c = *latest;
    } else {
      c = checkpointer::ReadCheckpointFile(target);
    }
    const nlohmann::json j = Summary(c);
    if (json) {
      std::cout << j.dump(2) << std::endl;
      return common::kExitOk;
    }
    const auto& h = j["header"];
    std::printf("%s\n", c.path.c_str());
    std::printf("  format %u, written by %s at %s (sim time %.1f s), plan %s\n", c.header.format_version(),
                c.header.software_version().c_str(), h["created"].get<std::string>().c_str(),
                static_cast<double>(c.header.stamp_ns()) * 1e-9, c.header.plan().c_str());
    std::printf("  after region %u (checkpoint %llu), %llu bytes, CRC-32 %08x\n", c.header.region_id(),
                static_cast<unsigned long long>(c.header.sequence()),
                static_cast<unsigned long long>(c.header.body_size()), c.header.body_crc32());
    std::printf("  pose graph: %s\n", j["pose_graph"].dump().c_str());
    std::printf("  map: %s\n", j["map"].dump().c_str());
    for (const auto& r : j["regions"]) std::printf("  region %s\n", r.dump().c_str());
    std::printf("  explorer: %s\n", j["explorer"].dump().c_str());
    return common::kExitOk;
  } catch (const CheckpointError& e) {
    std::fprintf(stderr, "ralc checkpoint inspect: error: %s\n", e.what());
    return common::kExitFailure;
  }
}

int RunVerify(const std::string& target) {
  if (fs::is_regular_file(target)) {
    try {
      const auto c = checkpointer::ReadCheckpointFile(target);
      std::printf("ok   %s (region %u, checkpoint %llu)\n", target.c_str(), c.header.region_id(),
                  static_cast<unsigned long long>(c.header.sequence()));
      return common::kExitOk;
    } catch (const CheckpointError& e) {
      std::printf("BAD  %s\n", e.what());
      return common::kExitFailure;
    }
  }
  const std::string dir = CheckpointsOf(target);
  const checkpointer::VerifyResult v = CheckpointDir(dir).Verify();
  for (const auto& c : v.good) {
    std::printf("ok   %s (region %u, checkpoint %llu)\n", c.path.c_str(), c.header.region_id(),
                static_cast<unsigned long long>(c.header.sequence()));
  }
  for (const auto& b : v.bad) std::printf("BAD  %s\n", b.what());
  for (const auto& l : v.leftovers)
    std::printf("note %s: the temporary file of an interrupted write (ignored)\n", l.c_str());
  if (v.manifest_stale) std::printf("note %s\n", v.manifest_stale->c_str());
  if (v.manifest_error) std::printf("BAD  %s\n", v.manifest_error->c_str());
  const std::size_t bad = v.bad.size() + (v.manifest_error ? 1 : 0);
  std::printf("%s: %zu checkpoint(s) verify, %zu bad file(s)%s\n", dir.c_str(), v.good.size(), bad,
              v.good.empty() ? " — nothing to resume from" : "");
  return bad == 0 ? common::kExitOk : common::kExitFailure;
}

}  // namespace

void AddCheckpointCommand(CLI::App& parent, int& exit_code) {
  CLI::App* cmd =
      parent.add_subcommand("checkpoint", "Per-region checkpoints of an exploration: list, inspect, verify");
  cmd->require_subcommand(1);
  static std::string list_dir, inspect_target, verify_target;
  static bool inspect_json = false;

  CLI::App* list = cmd->add_subcommand("list", "The checkpoints in DIR (or DIR/checkpoints), newest first");
  list->add_option("DIR", list_dir, "Checkpoint directory or run directory")->required();
  list->callback([&exit_code] { exit_code = RunList(list_dir); });

  CLI::App* inspect = cmd->add_subcommand("inspect", "What a checkpoint holds (a file, or the newest good one of DIR)");
  inspect->add_option("TARGET", inspect_target, "Checkpoint file, checkpoint directory or run directory")->required();
  inspect->add_flag("--json", inspect_json, "Print the summary as JSON");
  inspect->callback([&exit_code] { exit_code = RunInspect(inspect_target, inspect_json); });

  CLI::App* verify = cmd->add_subcommand(
      "verify", "Check every checkpoint (and the manifest); exits non-zero on any bad file, naming it");
  verify->add_option("TARGET", verify_target, "Checkpoint directory, run directory or one file")->required();
  verify->callback([&exit_code] { exit_code = RunVerify(verify_target); });
}

}  // namespace ralc::cli
