#pragma once

#include <string>
#include <vector>

namespace ralc::dds {

// Routes Fast DDS's own log (errors and warnings) into spdlog, as "fastdds [category] message", instead of
// Fast DDS's coloured stdout consumer. Idempotent.
void InstallLogBridge();

// While alive, Fast DDS log entries are collected here instead of printed, so that a failed call (e.g.
// loading a malformed XML profile) can report its cause in one line.
class LogCapture {
 public:
  LogCapture();
  ~LogCapture();
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;

  // Waits for Fast DDS's logging thread, then returns the entries seen so far.
  std::vector<std::string> Entries();
};

}  // namespace ralc::dds
