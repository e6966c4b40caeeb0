#include "components/common/runtime/node_context.h"

#include <limits>

#include "components/common/core/process_info.h"
#include "components/common/runtime/lockstep_client.h"

namespace ralc::runtime {

using common::TimeNs;
using common::TimerClock;

TimerService::TimerService(const common::Clock& component_clock, std::shared_ptr<dds::Strand> strand,
                           bool manual_component)
    : component_clock_(component_clock),
      strand_(std::move(strand)),
      manual_component_(manual_component),
      thread_([this] { Loop(); }) {}

TimerService::~TimerService() { Stop(); }

common::TimerQueue::Id TimerService::Add(double period_s, std::function<void()> callback, TimerClock clock) {
  const TimeNs period = common::SecondsToNs(period_s);
  if (period <= 0) throw std::invalid_argument("timer period must be positive");
  common::TimerQueue::Id id;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const TimeNs now = clock == TimerClock::kWall ? wall_.Now() : component_clock_.Now();
    const bool catch_up = clock == TimerClock::kComponent && component_clock_.IsSimulated();
    id = queue_.Add(period, now + period, clock, catch_up);
    callbacks_[id] = std::make_shared<std::function<void()>>(std::move(callback));
    ++generation_;
  }
  cv_.notify_all();
  return id;
}

void TimerService::Remove(common::TimerQueue::Id id) {
  std::lock_guard<std::mutex> lock(mutex_);
  queue_.Remove(id);
  callbacks_.erase(id);
}

void TimerService::Notify() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++generation_;
  }
  cv_.notify_all();
}

void TimerService::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::vector<std::shared_ptr<std::function<void()>>> TimerService::CallbacksFor(
    const std::vector<common::TimerQueue::Id>& ids) const {
  std::vector<std::shared_ptr<std::function<void()>>> run;
  for (const auto id : ids) {
    auto it = callbacks_.find(id);
    if (it != callbacks_.end()) run.push_back(it->second);  // removed meanwhile: skipped
  }
  return run;
}

void TimerService::RunDueComponentTimers() {
  std::vector<std::shared_ptr<std::function<void()>>> run;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    run = CallbacksFor(queue_.PopDue(std::numeric_limits<TimeNs>::min(), component_clock_.Now()));
  }
  for (auto& cb : run) (*cb)();
}

void TimerService::Loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    const TimeNs component_now = manual_component_ ? std::numeric_limits<TimeNs>::min() : component_clock_.Now();
    const auto due = queue_.PopDue(wall_.Now(), component_now);
    if (!due.empty()) {
      const auto run = CallbacksFor(due);
      lock.unlock();
      for (auto& cb : run) strand_->Run([&] { (*cb)(); });
      lock.lock();
      continue;
    }
    // Sleep until the next wall deadline, the next component deadline (when that clock is real time),
    // or a Notify(). The two clocks have different epochs, so compare delays, not deadlines.
    std::optional<TimeNs> delay_ns;
    if (auto w = queue_.NextDeadline(TimerClock::kWall)) delay_ns = *w - wall_.Now();
    if (!component_clock_.IsSimulated() && !manual_component_) {
      if (auto c = queue_.NextDeadline(TimerClock::kComponent)) {
        const TimeNs d = *c - component_clock_.Now();
        if (!delay_ns || d < *delay_ns) delay_ns = d;
      }
    }
    const std::uint64_t generation = generation_;
    auto changed = [&] { return stop_ || generation_ != generation; };
    if (delay_ns) {
      cv_.wait_for(lock, std::chrono::nanoseconds(std::max<TimeNs>(0, *delay_ns)), changed);
    } else {
      cv_.wait(lock, changed);
    }
  }
}

NodeContext::NodeContext(std::string name, dds::Participant& participant, const common::Clock& clock,
                         std::shared_ptr<dds::Strand> strand, TimerService& timers, common::HealthReport& health,
                         std::shared_ptr<spdlog::logger> logger,
                         std::function<void(int, const std::string&)> request_stop, LockstepClient* lockstep)
    : name_(std::move(name)),
      participant_(participant),
      clock_(clock),
      strand_(std::move(strand)),
      timers_(timers),
      health_(health),
      logger_(std::move(logger)),
      request_stop_(std::move(request_stop)),
      lockstep_(lockstep),
      restarts_(common::RestartCount()) {}

void NodeContext::Rejected(std::string_view topic, const std::string& reason) {
  const std::uint64_t total = health_.Rejected(topic, reason);
  std::uint64_t n = 0;
  {
    std::lock_guard<std::mutex> lock(rejected_mutex_);
    auto it = rejected_per_topic_.find(topic);
    if (it == rejected_per_topic_.end()) it = rejected_per_topic_.emplace(std::string(topic), 0).first;
    n = ++it->second;
  }
  if (n <= 5 || n % 100 == 0) {
    logger_->warn("refused a sample of {} ({} from this topic, {} in all): {}", topic, n, total, reason);
  }
}

void LockstepHold(LockstepClient* client, const std::string& topic, std::uint64_t seq, std::function<void()> deliver) {
  client->Hold(topic, seq, std::move(deliver));
}

bool LockstepTracing(const LockstepClient* client) { return client->tracing(); }

void LockstepAdvertised(LockstepClient* client, const std::string& topic) { client->Advertised(topic); }

void LockstepHoldTraced(LockstepClient* client, const std::string& topic, std::uint64_t seq, std::uint64_t digest,
                        std::function<void()> deliver) {
  client->Hold(topic, seq, digest, std::move(deliver));
}

dds::SeqHook NodeContext::PublishedHook(const std::string& topic) {
  return [client = lockstep_, topic](std::uint64_t seq) { client->Published(topic, seq); };
}

dds::SeqHook NodeContext::ReceivedHook(const std::string& topic) {
  lockstep_->Subscribed(topic);
  return [client = lockstep_, topic](std::uint64_t seq) { client->Received(topic, seq); };
}

}  // namespace ralc::runtime
