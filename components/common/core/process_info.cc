#include "components/common/core/process_info.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

namespace ralc::common {

std::string HostName() {
  // A launcher of a multi-host stack names the host as the stack does (robot, laptop).
  if (const char* h = std::getenv("RALC_HOST"); h != nullptr && *h != '\0') return h;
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

int RestartCount() {
  const char* r = std::getenv("RALC_RESTARTS");
  if (r == nullptr || *r == '\0') return 0;
  char* end = nullptr;
  const long n = std::strtol(r, &end, 10);
  return (*end != '\0' || n < 0 || n > 1000000) ? 0 : static_cast<int>(n);
}

}  // namespace ralc::common
