#pragma once

#include <exception>
#include <functional>
#include <mutex>
#include <string>

namespace ralc::dds {

// Serializes the callbacks of one component: subscription callbacks (run on Fast DDS's receive threads)
// and timer callbacks (run on the timer thread) hold the strand while they run, so node code never runs
// concurrently with itself and needs no locks of its own. Running on the delivering thread (rather than
// handing over to an executor thread) keeps the latency of the raw Fast DDS listener.
// Once closed, callbacks are dropped: a component closes its strand before destroying its node.
class Strand {
 public:
  using ErrorHandler = std::function<void(const std::string& what)>;

  // `on_error` is called (under the strand) when a callback throws; the exception does not propagate
  // into Fast DDS.
  explicit Strand(ErrorHandler on_error = nullptr) : on_error_(std::move(on_error)) {}

  // Runs `f` under the strand unless it is closed. Returns false when it was dropped.
  template <class F>
  bool Run(F&& f) {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    if (closed_) return false;
    try {
      f();
    } catch (const std::exception& e) {
      if (on_error_) on_error_(e.what());
    } catch (...) {
      if (on_error_) on_error_("unknown exception");
    }
    return true;
  }

  // Waits for a running callback to finish, then drops every later one.
  void Close() {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    closed_ = true;
  }

  bool closed() const {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    return closed_;
  }

 private:
  mutable std::recursive_mutex mutex_;  // recursive: a callback may publish to a topic it also reads
  bool closed_ = false;
  ErrorHandler on_error_;
};

}  // namespace ralc::dds
