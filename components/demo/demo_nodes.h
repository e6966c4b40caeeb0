#pragma once

// Two tiny components that show the runtime at work and that the multi-process tests use: a talker that
// publishes checkable payloads on demo/chatter, and a listener that verifies and counts them.

#include <cstdint>
#include <memory>
#include <string>

#include "components/common/core/config.h"
#include "components/common/runtime/node_context.h"
#include "idl/ralc_msgs.h"

namespace ralc::demo {

struct TalkerOptions {
  double rate_hz = 10.0;      // messages per second of the component clock
  std::int64_t samples = 20;  // messages to send, then stop (0: forever)
  std::int64_t payload_bytes = 64;
  std::int64_t wait_for_listeners = 1;  // start sending once this many listeners matched
  double ack_timeout_s = 5.0;           // after the last message, wait this long for listeners to acknowledge

  static const common::config::Schema<TalkerOptions>& Schema();
};

struct ListenerOptions {
  std::int64_t expect = 20;      // stop (exit 0) after this many intact messages (0: forever)
  double timeout_s = 30.0;       // fail (exit 1) if `expect` messages did not arrive within this time
  std::int64_t print_every = 1;  // log every N-th message

  static const common::config::Schema<ListenerOptions>& Schema();
};

class TalkerNode : public runtime::Node {
 public:
  TalkerNode(runtime::NodeContext& ctx, const TalkerOptions& options);

 private:
  void Tick();

  runtime::NodeContext& ctx_;
  TalkerOptions options_;
  std::unique_ptr<dds::Publisher<ralc_msgs::BenchPayload>> pub_;
  std::uint64_t sent_ = 0;
  bool waiting_logged_ = false;
  bool done_ = false;
};

class ListenerNode : public runtime::Node {
 public:
  ListenerNode(runtime::NodeContext& ctx, const ListenerOptions& options);

 private:
  void OnMessage(const ralc_msgs::BenchPayload& msg);
  void OnTimeout();

  runtime::NodeContext& ctx_;
  ListenerOptions options_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::BenchPayload>> sub_;
  std::uint64_t intact_ = 0;
  std::uint64_t corrupt_ = 0;
  bool done_ = false;
};

}  // namespace ralc::demo
