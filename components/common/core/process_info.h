#pragma once

#include <string>

namespace ralc::common {

// Facts about the running process that several layers need.
std::string HostName();        // "unknown" when it cannot be read
std::string ExecutablePath();  // from /proc/self/exe; "" when it cannot be read
std::string ExecutableDir();   // directory of ExecutablePath()
// How often the launcher had started this process before ($RALC_RESTARTS; 0 when unset or not a number):
// above 0, a component rejoins a running stack (docs/faults.md).
int RestartCount();

}  // namespace ralc::common
