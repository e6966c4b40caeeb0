#pragma once

// The last N ids seen (operator commands: `ralc ctl` repeats a command until acknowledged, and a
// component acts on each id once).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>

namespace ralc::common {

class RecentIds {
 public:
  explicit RecentIds(std::size_t capacity = 32) : capacity_(capacity) {}

  bool Contains(std::uint64_t id) const { return std::find(ids_.begin(), ids_.end(), id) != ids_.end(); }
  // False when it was there already.
  bool Add(std::uint64_t id) {
    if (Contains(id)) return false;
    ids_.push_back(id);
    if (ids_.size() > capacity_) ids_.pop_front();
    return true;
  }

 private:
  std::size_t capacity_;
  std::deque<std::uint64_t> ids_;
};

}  // namespace ralc::common
