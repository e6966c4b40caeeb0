#pragma once

// What a node sees of the runtime: its name, the participant, the component clock, typed publishers and
// subscribers whose callbacks are serialized on the component's strand, timers, health and a way to ask
// for a clean stop. The same NodeContext works in a standalone process (RunComponent) and in a composed
// container that hosts several nodes on one participant.

#include <spdlog/spdlog.h>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "components/common/core/clock.h"
#include "components/common/core/status.h"
#include "components/common/core/timer_queue.h"
#include "components/common/dds/message_checks.h"
#include "components/common/dds/pubsub.h"

namespace ralc::runtime {

// Runs timer callbacks on one thread, under a strand, against wall time and a component clock. When the
// component clock is simulated, Notify() must be called whenever it advances. With `manual_component`
// (lockstep), component-clock timers only run when RunDueComponentTimers() is called.
class TimerService {
 public:
  TimerService(const common::Clock& component_clock, std::shared_ptr<dds::Strand> strand,
               bool manual_component = false);
  ~TimerService();
  TimerService(const TimerService&) = delete;
  TimerService& operator=(const TimerService&) = delete;

  // Adds a periodic timer; the first call is one period from now on its clock.
  common::TimerQueue::Id Add(double period_s, std::function<void()> callback, common::TimerClock clock);
  void Remove(common::TimerQueue::Id id);
  // Wakes the timer thread (the component clock moved).
  void Notify();
  // Stops the thread; no callback runs after this returns.
  void Stop();
  // Runs the component-clock timers due now, in the calling thread (which must hold the strand).
  void RunDueComponentTimers();

 private:
  void Loop();
  // The callbacks of `ids` that still exist (mutex_ held).
  std::vector<std::shared_ptr<std::function<void()>>> CallbacksFor(
      const std::vector<common::TimerQueue::Id>& ids) const;

  const common::Clock& component_clock_;
  common::MonotonicClock wall_;  // wall timers follow the steady clock
  std::shared_ptr<dds::Strand> strand_;
  std::mutex mutex_;
  std::condition_variable cv_;
  common::TimerQueue queue_;
  std::map<common::TimerQueue::Id, std::shared_ptr<std::function<void()>>> callbacks_;
  bool stop_ = false;
  bool manual_component_;
  std::uint64_t generation_ = 0;
  std::thread thread_;
};

class LockstepClient;

// LockstepClient::Hold, for the templates below (the client's header includes this one).
void LockstepHold(LockstepClient* client, const std::string& topic, std::uint64_t seq, std::function<void()> deliver);
// True when `client` writes a trace (then Hold takes a digest of each message, LockstepHoldTraced).
bool LockstepTracing(const LockstepClient* client);
void LockstepAdvertised(LockstepClient* client, const std::string& topic);
void LockstepHoldTraced(LockstepClient* client, const std::string& topic, std::uint64_t seq, std::uint64_t digest,
                        std::function<void()> deliver);

class NodeContext {
 public:
  // `request_stop(exit_code, reason)` ends the hosting process (or container) cleanly. With a lockstep
  // client, every publisher and subscription reports its messages to it.
  NodeContext(std::string name, dds::Participant& participant, const common::Clock& clock,
              std::shared_ptr<dds::Strand> strand, TimerService& timers, common::HealthReport& health,
              std::shared_ptr<spdlog::logger> logger, std::function<void(int, const std::string&)> request_stop,
              LockstepClient* lockstep = nullptr);

  const std::string& name() const { return name_; }
  // How often the launcher had started this process before (common::RestartCount()): above 0, the
  // component joins a stack that ran on without it (docs/faults.md). Its messages' Header.seq start at
  // restarts() * kRestartSeqStride.
  int restarts() const { return restarts_; }
  static constexpr std::uint64_t kRestartSeqStride = std::uint64_t{1} << 40;
  dds::Participant& participant() { return participant_; }
  const common::Clock& clock() const { return clock_; }
  common::TimeNs Now() const { return clock_.Now(); }
  spdlog::logger& log() { return *logger_; }

  template <class T>
  std::unique_ptr<dds::Publisher<T>> Advertise(const common::topics::TopicInfo& topic) {
    auto pub = std::make_unique<dds::Publisher<T>>(participant_, topic);
    if constexpr (dds::detail::HasHeader<T>::value) pub->SetSeqOffset(kRestartSeqStride * restarts_);
    if (lockstep_ != nullptr) {
      if constexpr (dds::detail::HasHeader<T>::value) LockstepAdvertised(lockstep_, std::string(topic.name));
      pub->SetWriteHook(PublishedHook(std::string(topic.name)));
    }
    return pub;
  }

  // Subscribes with a callback that runs under the component's strand.
  // Every sample is checked first (dds/message_checks.h: content, and the stamp against this
  // component's clock): a bad one is counted in the heartbeat and logged, not delivered; so is a sample
  // whose handler throws.
  template <class T>
  std::unique_ptr<dds::Subscriber<T>> Subscribe(const common::topics::TopicInfo& topic,
                                                std::function<void(const T&)> callback) {
    callback = [this, topic, cb = std::move(callback)](const T& m) {
      std::string fault = dds::CheckMessage(m);
      if constexpr (dds::detail::HasHeader<T>::value) {
        if (fault.empty()) fault = dds::CheckStamp(m.header(), clock_.Now(), topic);
      }
      if (fault.empty()) {
        try {
          cb(m);
          return;
        } catch (const std::exception& e) {
          fault = std::string("the handler failed: ") + e.what();
        }
      }
      Rejected(topic.name, fault);
    };
    dds::SeqHook hook = lockstep_ != nullptr ? ReceivedHook(std::string(topic.name)) : nullptr;
    if constexpr (dds::detail::HasHeader<T>::value) {
      // Lockstep: delivered at the tick boundary, in a fixed order (LockstepClient::Hold).
      if (lockstep_ != nullptr) {
        callback = [client = lockstep_, name = std::string(topic.name), cb = std::move(callback)](const T& m) {
          if (LockstepTracing(client)) {
            LockstepHoldTraced(client, name, m.header().seq(), dds::PayloadDigest(m), [cb, m] { cb(m); });
          } else {
            LockstepHold(client, name, m.header().seq(), [cb, m] { cb(m); });
          }
        };
      }
    }
    return std::make_unique<dds::Subscriber<T>>(participant_, topic, std::move(callback), strand_, std::move(hook));
  }

  // Under lockstep: the client this context reports to (null otherwise).
  LockstepClient* lockstep() { return lockstep_; }

  // A periodic timer on the component clock (or wall time), run under the strand.
  common::TimerQueue::Id AddTimer(double period_s, std::function<void()> callback,
                                  common::TimerClock clock = common::TimerClock::kComponent) {
    return timers_.Add(period_s, std::move(callback), clock);
  }
  void RemoveTimer(common::TimerQueue::Id id) { timers_.Remove(id); }

  // The health the heartbeat reports.
  void SetHealth(common::Severity severity, std::string message) { health_.Set(severity, std::move(message)); }

  // Counts a received sample this component refuses (the checks above, or its own: an unknown id) in
  // its heartbeat, and logs the first few of each topic, then every 100th.
  void Rejected(std::string_view topic, const std::string& reason);

  // Asks for a clean shutdown of the hosting process with `exit_code`.
  void RequestStop(int exit_code, const std::string& reason) { request_stop_(exit_code, reason); }

 private:
  std::string name_;
  dds::Participant& participant_;
  const common::Clock& clock_;
  std::shared_ptr<dds::Strand> strand_;
  TimerService& timers_;
  common::HealthReport& health_;
  dds::SeqHook PublishedHook(const std::string& topic);
  dds::SeqHook ReceivedHook(const std::string& topic);

  std::shared_ptr<spdlog::logger> logger_;
  std::function<void(int, const std::string&)> request_stop_;
  std::mutex rejected_mutex_;
  std::map<std::string, std::uint64_t, std::less<>> rejected_per_topic_;
  LockstepClient* lockstep_;
  int restarts_ = 0;
};

// Base of every node: it owns its publishers, subscribers and timers and is destroyed after the strand is
// closed, so no callback runs during its destruction.
class Node {
 public:
  virtual ~Node() = default;
};

}  // namespace ralc::runtime
