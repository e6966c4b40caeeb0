#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "components/common/core/clock.h"

namespace ralc::common {

// Which clock a periodic timer follows.
enum class TimerClock {
  kWall,       // wall time (heartbeats, watchdogs)
  kComponent,  // the component's clock: wall time, or the simulator's clock under --sim-time
};

// Periodic timers over two explicit clocks. Pure bookkeeping: the caller supplies the times and runs the
// callbacks of what PopDue returns. A wall timer that fell behind fires once and skips the periods it
// missed (as a real-time loop should); a component-clock timer on a simulated clock fires once for every
// period the simulated time crossed, so that a planning cycle at 1 Hz of sim time runs once per simulated
// second however fast the simulation goes.
class TimerQueue {
 public:
  using Id = std::uint64_t;

  // Adds a timer with `period` > 0, first due at `first_due` on its clock. `catch_up` selects the
  // fire-every-missed-period behaviour.
  Id Add(TimeNs period, TimeNs first_due, TimerClock clock, bool catch_up);
  void Remove(Id id);
  bool empty() const { return timers_.empty(); }

  // Timers due at the given times, in deadline order (a catch-up timer appears once per missed period),
  // and their deadlines advanced.
  std::vector<Id> PopDue(TimeNs wall_now, TimeNs component_now);

  // The earliest deadline on `clock`, if any timer follows it.
  std::optional<TimeNs> NextDeadline(TimerClock clock) const;

 private:
  struct Timer {
    TimeNs period;
    TimeNs next;
    TimerClock clock;
    bool catch_up;
  };
  static constexpr int kMaxCatchUp = 10'000;

  std::map<Id, Timer> timers_;
  Id next_id_ = 1;
};

}  // namespace ralc::common
