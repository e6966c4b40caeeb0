#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace ralc::common {

// Nanoseconds on some clock: wall time (since the Unix epoch) or simulated time (since the sim start).
using TimeNs = std::int64_t;

inline constexpr TimeNs kNsPerSecond = 1'000'000'000;

inline constexpr TimeNs SecondsToNs(double s) { return static_cast<TimeNs>(s * 1e9); }
inline constexpr double NsToSeconds(TimeNs ns) { return static_cast<double>(ns) * 1e-9; }

// The one clock abstraction of ralc. Cores never read a clock: nodes read this and pass explicit times.
class Clock {
 public:
  virtual ~Clock() = default;
  // Current time in nanoseconds.
  virtual TimeNs Now() const = 0;
  // True when time only advances when something sets it (the simulator's clock).
  virtual bool IsSimulated() const = 0;
};

// Wall time: the system clock since the Unix epoch.
class WallClock final : public Clock {
 public:
  TimeNs Now() const override;
  bool IsSimulated() const override { return false; }
};

// Monotonic time (steady clock, arbitrary epoch): for periods and timeouts, never for stamps.
class MonotonicClock final : public Clock {
 public:
  TimeNs Now() const override;
  bool IsSimulated() const override { return false; }
};

// A clock that only moves when Set() is called: the simulator's clock as seen by a component, or a test's
// hand-driven clock. Time never goes backwards: a Set() to an earlier time is ignored (and reported).
class ManualClock final : public Clock {
 public:
  explicit ManualClock(TimeNs start = 0) : now_(start) {}

  TimeNs Now() const override { return now_.load(std::memory_order_acquire); }
  bool IsSimulated() const override { return true; }

  // Advances to `t`. Returns false (and keeps the current time) when `t` is earlier than Now().
  bool Set(TimeNs t);

  // Blocks until Now() >= t or the wall-clock timeout passes. Returns true when the time was reached.
  bool WaitUntil(TimeNs t, std::chrono::nanoseconds wall_timeout) const;

 private:
  std::atomic<TimeNs> now_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
};

}  // namespace ralc::common
