#include "components/common/core/process_info.h"

#include <unistd.h>

#include <filesystem>

namespace ralc::common {

std::string HostName() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof(buf) - 1) != 0) return "unknown";
  return buf;
}

std::string ExecutablePath() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.string();
}

std::string ExecutableDir() {
  const std::string exe = ExecutablePath();
  return exe.empty() ? std::string() : std::filesystem::path(exe).parent_path().string();
}

}  // namespace ralc::common
