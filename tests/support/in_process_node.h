#pragma once

// A component's node in the test's own process: its participant on the test's domain, a manual clock
// (timers fire only when the test advances it), a strand, and its log lines kept for the test to wait
// on. Header-only: the tests that use it link the node's library, which brings the runtime.

#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "components/checkpointer/node/snapshot_responder.h"
#include "components/common/core/topics.h"
#include "components/common/dds/participant.h"
#include "components/common/runtime/node_context.h"
#include "tests/support/harness.h"

namespace ralc::testing {

// Log lines, kept.
class LinesSink : public spdlog::sinks::base_sink<std::mutex> {
 public:
  bool Has(const std::string& text) {
    std::lock_guard<std::mutex> l(mutex_);
    for (const auto& line : lines_) {
      if (line.find(text) != std::string::npos) return true;
    }
    return false;
  }
  std::string All() {
    std::lock_guard<std::mutex> l(mutex_);
    std::string out;
    for (const auto& line : lines_) out += line + "\n";
    return out;
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    lines_.emplace_back(msg.payload.begin(), msg.payload.end());
  }
  void flush_() override {}

 private:
  std::vector<std::string> lines_;
};

// The context a node is built on. Construct the node after it and destroy it before (declare it after).
class InProcessContext {
 public:
  explicit InProcessContext(const std::string& name, common::TimeNs start = common::SecondsToNs(10))
      : participant_(dds::ParticipantOptions{name, TestDomain(), dds::ResolveProfileFile("")}),
        clock_(start),
        strand_(std::make_shared<dds::Strand>()),
        timers_(clock_, strand_),
        sink_(std::make_shared<LinesSink>()),
        ctx_(name, participant_, clock_, strand_, timers_, health_, std::make_shared<spdlog::logger>(name, sink_),
             [](int, const std::string&) {}) {}
  ~InProcessContext() { timers_.Stop(); }

  runtime::NodeContext& ctx() { return ctx_; }
  common::ManualClock& clock() { return clock_; }
  LinesSink& log() { return *sink_; }

 private:
  dds::Participant participant_;
  common::ManualClock clock_;
  std::shared_ptr<dds::Strand> strand_;
  runtime::TimerService timers_;
  common::HealthReport health_;
  std::shared_ptr<LinesSink> sink_;
  runtime::NodeContext ctx_;
};

// The checkpointer's side of a component's snapshot requests (take and restore), from the test.
class SnapshotClient {
 public:
  SnapshotClient(dds::Participant& p, std::string component)
      : component_(std::move(component)),
        requests_(p, common::topics::kSnapshotRequest),
        replies_(p, checkpointer::SnapshotReplyTopic(component_), [this](const ralc_msgs::SnapshotReply& r) {
          std::lock_guard<std::mutex> l(m_);
          replies_in_.push_back(r);
        }) {}
  bool WaitForMatched(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    return requests_.WaitForMatched(1, timeout) && replies_.WaitForMatched(1, timeout);
  }
  // A request stamped `stamp` and its reply (nullopt: none within 10 s). The request's id: last_id().
  // The request is sent again (same id) every second until the reply comes: matched on the test's side
  // is not yet matched on the component's, and a volatile reader that matches the writer after a sample
  // was sent never gets it (CI lost a first take once so, the node's test waiting 10 s for nothing). A
  // responder answers a repeated take or restore alike; the first reply counts.
  std::optional<ralc_msgs::SnapshotReply> Ask(ralc_msgs::SnapshotAction action, common::TimeNs stamp,
                                              const std::string& state = {}) {
    ralc_msgs::SnapshotRequest q;
    q.header().stamp_ns(stamp);
    q.header().frame_id("map");
    q.request_id(++id_);
    q.action(action);
    q.region_id(1);
    q.component_name(component_);
    q.state(std::vector<std::uint8_t>(state.begin(), state.end()));
    requests_.Write(q);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    auto resend = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (std::chrono::steady_clock::now() < deadline) {
      if (std::chrono::steady_clock::now() >= resend) {
        requests_.Write(q);
        resend += std::chrono::seconds(1);
      }
      {
        std::lock_guard<std::mutex> l(m_);
        for (const auto& r : replies_in_) {
          if (r.request_id() == q.request_id()) return r;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return std::nullopt;
  }
  // The state a take returned, parsed as `State` (nullopt: no reply, a failure, or no parse).
  template <class State>
  std::optional<State> Take(common::TimeNs stamp) {
    const auto r = Ask(ralc_msgs::SNAPSHOT_TAKE, stamp);
    State s;
    if (!r || !r->success() || !s.ParseFromString(std::string(r->state().begin(), r->state().end()))) {
      return std::nullopt;
    }
    return s;
  }
  std::uint64_t last_id() const { return id_; }

 private:
  std::string component_;
  dds::Publisher<ralc_msgs::SnapshotRequest> requests_;
  std::mutex m_;
  std::vector<ralc_msgs::SnapshotReply> replies_in_;
  dds::Subscriber<ralc_msgs::SnapshotReply> replies_;
  std::uint64_t id_ = 100;
};

}  // namespace ralc::testing
