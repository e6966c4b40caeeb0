#include "components/common/core/logging.h"

#include <spdlog/sinks/stdout_color_sinks.h>

#include "components/common/core/errors.h"

namespace ralc::common {

spdlog::level::level_enum ParseLogLevel(const std::string& text, const std::string& flag) {
  static const char* const kNames[] = {"trace", "debug", "info", "warn", "error", "critical", "off"};
  for (int i = 0; i < 7; ++i) {
    if (text == kNames[i]) return static_cast<spdlog::level::level_enum>(i);
  }
  throw InputError("", flag, "expected one of trace|debug|info|warn|error|critical|off, got '" + text + "'");
}

std::shared_ptr<spdlog::logger> SetUpLogging(const std::string& component, spdlog::level::level_enum level) {
  auto sink = std::make_shared<spdlog::sinks::stdout_color_sink_mt>(spdlog::color_mode::automatic);
  auto logger = std::make_shared<spdlog::logger>(component, sink);
  logger->set_level(level);
  logger->set_pattern("%H:%M:%S.%e [%^%l%$] [%n] %v");
  logger->flush_on(spdlog::level::trace);
  spdlog::set_default_logger(logger);
  return logger;
}

}  // namespace ralc::common
