#include "components/common/core/clock.h"

namespace ralc::common {

TimeNs WallClock::Now() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

TimeNs MonotonicClock::Now() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

bool ManualClock::Set(TimeNs t) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (t < now_.load(std::memory_order_relaxed)) return false;
    now_.store(t, std::memory_order_release);
  }
  cv_.notify_all();
  return true;
}

bool ManualClock::WaitUntil(TimeNs t, std::chrono::nanoseconds wall_timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, wall_timeout, [&] { return now_.load(std::memory_order_acquire) >= t; });
}

}  // namespace ralc::common
