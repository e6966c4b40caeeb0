#pragma once

#include <string>

namespace ralc::common {

// Writes `text` to `path` through a temporary file in the same directory renamed into place, so that a
// reader (or a process killed mid-write) never sees a half-written file. For outputs a process rewrites
// while it runs (reports, trajectories); not synced to disk (the checkpointer does that for its files).
// std::runtime_error naming the file when it cannot be written.
void ReplaceFile(const std::string& path, const std::string& text);

}  // namespace ralc::common
