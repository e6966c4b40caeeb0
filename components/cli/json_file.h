#pragma once

// A run's JSON report, read leniently by the commands that summarise runs (`ralc explore`,
// `ralc bench explore`): a missing or malformed file is an empty object, so that a run that died early
// is still scored with what it left.

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace ralc::cli {

inline nlohmann::json ReadJsonOr(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) return nlohmann::json::object();
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nlohmann::json::object();
  }
}

}  // namespace ralc::cli
