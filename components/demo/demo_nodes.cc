#include "components/demo/demo_nodes.h"

#include "components/common/core/payload.h"
#include "components/common/core/topics.h"

namespace ralc::demo {

using common::config::Range;

const common::config::Schema<TalkerOptions>& TalkerOptions::Schema() {
  static const auto schema =
      common::config::Schema<TalkerOptions>()
          .Field("rate_hz", &TalkerOptions::rate_hz, "messages per second", Range<double>{0.01, 10000.0})
          .Field("samples", &TalkerOptions::samples, "messages to send, then stop (0: forever)",
                 Range<std::int64_t>{0, 1'000'000'000})
          .Field("payload_bytes", &TalkerOptions::payload_bytes, "payload size in bytes",
                 Range<std::int64_t>{0, 64 * 1024 * 1024})
          .Field("wait_for_listeners", &TalkerOptions::wait_for_listeners,
                 "start sending once this many listeners matched", Range<std::int64_t>{0, 1000})
          .Field("ack_timeout_s", &TalkerOptions::ack_timeout_s,
                 "after the last message, wait this long for acknowledgements", Range<double>{0.0, 600.0});
  return schema;
}

const common::config::Schema<ListenerOptions>& ListenerOptions::Schema() {
  static const auto schema =
      common::config::Schema<ListenerOptions>()
          .Field("expect", &ListenerOptions::expect, "stop after this many intact messages (0: forever)",
                 Range<std::int64_t>{0, 1'000'000'000})
          .Field("timeout_s", &ListenerOptions::timeout_s,
                 "fail if the expected messages did not arrive within this many seconds", Range<double>{0.1, 86400.0})
          .Field("print_every", &ListenerOptions::print_every, "log every N-th message",
                 Range<std::int64_t>{1, 1'000'000});
  return schema;
}

TalkerNode::TalkerNode(runtime::NodeContext& ctx, const TalkerOptions& options)
    : ctx_(ctx), options_(options), pub_(ctx.Advertise<ralc_msgs::BenchPayload>(common::topics::kDemoChatter)) {
  ctx_.AddTimer(1.0 / options_.rate_hz, [this] { Tick(); });
}

void TalkerNode::Tick() {
  if (done_) return;
  if (pub_->MatchedCount() < options_.wait_for_listeners) {
    if (!waiting_logged_)
      ctx_.log().info("waiting for {} listener(s) on {}", options_.wait_for_listeners, pub_->topic_name());
    waiting_logged_ = true;
    return;
  }
  ralc_msgs::BenchPayload msg;
  msg.seq(sent_);
  msg.send_ns(ctx_.Now());
  auto data = common::MakeTestPayload(sent_, static_cast<std::size_t>(options_.payload_bytes));
  msg.checksum(common::Fnv1a32(data.data(), data.size()));
  msg.data(std::move(data));
  if (!pub_->Write(msg)) {
    ctx_.log().warn("write of message {} failed", sent_);
    return;
  }
  ++sent_;
  ctx_.log().info("sent {}{}{} ({} B)", sent_, options_.samples > 0 ? "/" : "",
                  options_.samples > 0 ? std::to_string(options_.samples) : std::string(), options_.payload_bytes);
  if (options_.samples > 0 && sent_ >= static_cast<std::uint64_t>(options_.samples)) {
    done_ = true;
    const bool acked =
        pub_->WaitForAcknowledgments(std::chrono::milliseconds(static_cast<int>(options_.ack_timeout_s * 1000)));
    if (acked) {
      ctx_.RequestStop(common::kExitOk, "sent all " + std::to_string(sent_) + " messages");
    } else {
      ctx_.RequestStop(common::kExitFailure, "listeners did not acknowledge every message");
    }
  }
}

ListenerNode::ListenerNode(runtime::NodeContext& ctx, const ListenerOptions& options) : ctx_(ctx), options_(options) {
  sub_ = ctx_.Subscribe<ralc_msgs::BenchPayload>(common::topics::kDemoChatter,
                                                 [this](const ralc_msgs::BenchPayload& m) { OnMessage(m); });
  if (options_.expect > 0) {
    // A wall timer that fires once: the deadline for the expected messages.
    ctx_.AddTimer(
        options_.timeout_s, [this] { OnTimeout(); }, common::TimerClock::kWall);
  }
}

void ListenerNode::OnMessage(const ralc_msgs::BenchPayload& msg) {
  if (done_) return;
  const bool ok = common::Fnv1a32(msg.data().data(), msg.data().size()) == msg.checksum() &&
                  common::CheckTestPayload(msg.seq(), msg.data());
  ok ? ++intact_ : ++corrupt_;
  if (!ok) ctx_.log().error("message {} arrived corrupted", msg.seq());
  if ((intact_ + corrupt_) % static_cast<std::uint64_t>(options_.print_every) == 0) {
    ctx_.log().info("received seq {} ({} B): {} intact, {} corrupt", msg.seq(), msg.data().size(), intact_, corrupt_);
  }
  if (options_.expect > 0 && intact_ >= static_cast<std::uint64_t>(options_.expect)) {
    done_ = true;
    ctx_.log().info("received {}/{} intact", intact_, options_.expect);
    ctx_.RequestStop(corrupt_ == 0 ? common::kExitOk : common::kExitFailure, "expected messages received");
  }
}

void ListenerNode::OnTimeout() {
  if (done_) return;
  done_ = true;
  ctx_.log().error("timeout: received {}/{} intact ({} corrupt) in {} s", intact_, options_.expect, corrupt_,
                   options_.timeout_s);
  ctx_.RequestStop(common::kExitFailure, "timeout waiting for messages");
}

}  // namespace ralc::demo
