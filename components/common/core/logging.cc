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

namespace {

std::shared_ptr<spdlog::logger> MakeDefault(const std::string& name, spdlog::sink_ptr sink,
                                            spdlog::level::level_enum level) {
  auto logger = std::make_shared<spdlog::logger>(name, std::move(sink));
  logger->set_level(level);
  logger->set_pattern("%H:%M:%S.%e [%^%l%$] [%n] %v");
  logger->flush_on(spdlog::level::trace);
  spdlog::set_default_logger(logger);
  return logger;
}

}  // namespace

std::shared_ptr<spdlog::logger> SetUpLogging(const std::string& component, spdlog::level::level_enum level) {
  return MakeDefault(component, std::make_shared<spdlog::sinks::stdout_color_sink_mt>(spdlog::color_mode::automatic),
                     level);
}

std::shared_ptr<spdlog::logger> SetUpToolLogging(const std::string& tool, spdlog::level::level_enum level) {
  return MakeDefault(tool, std::make_shared<spdlog::sinks::stderr_color_sink_mt>(spdlog::color_mode::automatic), level);
}

}  // namespace ralc::common
