#include "components/common/core/timer_queue.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace ralc::common {

TimerQueue::Id TimerQueue::Add(TimeNs period, TimeNs first_due, TimerClock clock, bool catch_up) {
  if (period <= 0) throw std::invalid_argument("timer period must be positive");
  const Id id = next_id_++;
  timers_[id] = Timer{period, first_due, clock, catch_up};
  return id;
}

void TimerQueue::Remove(Id id) { timers_.erase(id); }

std::vector<TimerQueue::Id> TimerQueue::PopDue(TimeNs wall_now, TimeNs component_now) {
  std::vector<std::pair<TimeNs, Id>> due;
  for (auto& [id, t] : timers_) {
    const TimeNs now = t.clock == TimerClock::kWall ? wall_now : component_now;
    if (t.next > now) continue;
    if (t.catch_up) {
      int n = 0;
      while (t.next <= now && n < kMaxCatchUp) {
        due.emplace_back(t.next, id);
        t.next += t.period;
        ++n;
      }
      if (t.next <= now) t.next = now + t.period;  // beyond the catch-up bound: resynchronize
    } else {
      due.emplace_back(t.next, id);
      const TimeNs missed = (now - t.next) / t.period;
      t.next += (missed + 1) * t.period;
    }
  }
  std::stable_sort(due.begin(), due.end());
  std::vector<Id> ids;
  ids.reserve(due.size());
  for (const auto& d : due) ids.push_back(d.second);
  return ids;
}

std::optional<TimeNs> TimerQueue::NextDeadline(TimerClock clock) const {
  std::optional<TimeNs> best;
  for (const auto& [id, t] : timers_) {
    if (t.clock != clock) continue;
    if (!best || t.next < *best) best = t.next;
  }
  return best;
}

}  // namespace ralc::common
