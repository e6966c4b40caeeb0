#pragma once

// The region manager's side of a checkpoint (issue #8; docs/checkpoints.md): a completed region's save is
// asked for until the checkpointer reports it saved. A save asked for while the checkpointer is down
// (restarting after a crash) or failing (a component did not answer) would otherwise be lost, and the
// next recovery would restore an older region's checkpoint. Asked again every `retry_s` of sim time, at
// most `attempts` times in all; a newer region's save replaces an older one still unconfirmed (the
// newer checkpoint holds the older region too).

#include <cstdint>
#include <optional>

#include "components/common/core/clock.h"
#include "components/common/core/config.h"

namespace ralc::region_manager {

struct CheckpointRequestOptions {
  double retry_s = 60.0;  // sim time without a "saved" report before asking again
  int attempts = 3;       // asks in all (1: never again)

  static const common::config::Schema<CheckpointRequestOptions>& Schema();
};

class CheckpointRequests {
 public:
  explicit CheckpointRequests(const CheckpointRequestOptions& options = {});

  // A save of `region_id` was asked for now (the first time).
  void Asked(std::uint32_t region_id, common::TimeNs now);
  // The checkpointer reported `region_id` saved: nothing more to ask.
  void Saved(std::uint32_t region_id);
  // Forget what was asked (a restore replaced the regions).
  void Clear() { pending_.reset(); }

  struct Due {
    std::uint32_t region_id = 0;
    int attempt = 0;       // this ask's number (2 for the first repeat)
    bool give_up = false;  // every attempt was made and none confirmed: stop asking
  };
  // What to do at `now`: ask again (or give up) when retry_s passed without a report.
  std::optional<Due> Poll(common::TimeNs now);

  std::optional<std::uint32_t> unconfirmed() const;
  std::uint32_t given_up() const { return given_up_; }

 private:
  struct Pending {
    std::uint32_t region_id;
    common::TimeNs asked_ns;
    int attempts;
  };
  CheckpointRequestOptions options_;
  std::optional<Pending> pending_;
  std::uint32_t given_up_ = 0;
};

}  // namespace ralc::region_manager
