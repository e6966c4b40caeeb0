#pragma once

#include <atomic>
#include <functional>
#include <thread>

namespace ralc::common {

// Blocks SIGINT and SIGTERM in the calling thread. Call it first thing in main, before any thread exists,
// so that every thread (Fast DDS's included) inherits the mask and only a SignalWatcher sees them.
void BlockStopSignals();

// Waits for SIGINT/SIGTERM (which must be blocked, see above) on its own thread and calls `on_signal` with
// the signal's name for each one.
class SignalWatcher {
 public:
  explicit SignalWatcher(std::function<void(const char* name)> on_signal);
  ~SignalWatcher();
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;

 private:
  void Loop();

  std::function<void(const char*)> on_signal_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace ralc::common
