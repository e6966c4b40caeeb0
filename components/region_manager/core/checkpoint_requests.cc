#include "components/region_manager/core/checkpoint_requests.h"

#include <stdexcept>

namespace ralc::region_manager {

const common::config::Schema<CheckpointRequestOptions>& CheckpointRequestOptions::Schema() {
  using common::config::Range;
  static const auto schema =
      common::config::Schema<CheckpointRequestOptions>()
          .Field("retry_s", &CheckpointRequestOptions::retry_s,
                 "sim time without the checkpointer's report before a save is asked again", Range<double>{0.1, 3600})
          .Field("attempts", &CheckpointRequestOptions::attempts, "asks of one save in all (1: never again)",
                 Range<int>{1, 100});
  return schema;
}

CheckpointRequests::CheckpointRequests(const CheckpointRequestOptions& options) : options_(options) {
  if (!(options_.retry_s > 0)) throw std::invalid_argument("checkpoint retry_s must be > 0");
  if (options_.attempts < 1) throw std::invalid_argument("checkpoint attempts must be >= 1");
}

void CheckpointRequests::Asked(std::uint32_t region_id, common::TimeNs now) { pending_ = Pending{region_id, now, 1}; }

void CheckpointRequests::Saved(std::uint32_t region_id) {
  // A report for another region (an earlier save, or one asked by someone else) confirms nothing here;
  // a later region's checkpoint holds this one's completed region too.
  if (pending_ && region_id >= pending_->region_id) pending_.reset();
}

std::optional<CheckpointRequests::Due> CheckpointRequests::Poll(common::TimeNs now) {
  if (!pending_ || now - pending_->asked_ns < common::SecondsToNs(options_.retry_s)) return std::nullopt;
  Due d;
  d.region_id = pending_->region_id;
  if (pending_->attempts >= options_.attempts) {
    d.attempt = pending_->attempts;
    d.give_up = true;
    pending_.reset();
    ++given_up_;
    return d;
  }
  d.attempt = ++pending_->attempts;
  pending_->asked_ns = now;
  return d;
}

std::optional<std::uint32_t> CheckpointRequests::unconfirmed() const {
  if (!pending_) return std::nullopt;
  return pending_->region_id;
}

}  // namespace ralc::region_manager
