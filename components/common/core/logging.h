#pragma once

#include <spdlog/spdlog.h>

#include <memory>
#include <string>

namespace ralc::common {

// Parses "trace|debug|info|warn|error|critical|off". InputError naming `flag` otherwise.
spdlog::level::level_enum ParseLogLevel(const std::string& text, const std::string& flag = "--log-level");

// Makes the process-wide default logger print "HH:MM:SS.mmm [level] [component] message" to stdout
// (colour only on a terminal), flushed per line so that a launcher's prefixed output stays in order.
// Bad-input errors are not logged: they go to stderr as one line (see errors.h).
std::shared_ptr<spdlog::logger> SetUpLogging(const std::string& component, spdlog::level::level_enum level);

// For command-line tools whose standard output is their result (`ralc doctor --json | jq`): the default
// logger (which also carries Fast DDS's warnings, see dds/log_bridge.h) prints to stderr instead, same
// format.
std::shared_ptr<spdlog::logger> SetUpToolLogging(const std::string& tool, spdlog::level::level_enum level);

}  // namespace ralc::common
