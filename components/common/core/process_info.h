#pragma once

#include <string>

namespace ralc::common {

// Facts about the running process that several layers need.
std::string HostName();        // "unknown" when it cannot be read
std::string ExecutablePath();  // from /proc/self/exe; "" when it cannot be read
std::string ExecutableDir();   // directory of ExecutablePath()

}  // namespace ralc::common
