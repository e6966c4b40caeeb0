#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

namespace ralc::dds {

// Serializes the callbacks of one component: subscription callbacks (Fast DDS's threads) and timer
// callbacks (the timer thread) hold the strand while they run, so node code never runs concurrently with
// itself and needs no locks of its own.
//
// Two ways in:
// - Run(f) waits for the strand and runs f: timers, start-up, anything that holds no Fast DDS lock.
// - Notify(source) is what a DataReader listener calls. Fast DDS calls a listener holding the reader's
//   mutex, and a write made under a strand takes the mutex of every reader of the same process (Fast
//   DDS's intraprocess delivery runs on the writing thread). A listener that waited for the strand
//   could therefore wait for a thread that waits for it: a component writing a topic it reads, or two
//   composed nodes writing to each other (reproduced in pubsub_test). So Notify never waits. When the
//   strand is free it drains the source right away on the calling thread (the raw listener's latency);
//   when another thread holds it, or this thread does (a callback writing a topic it reads), it queues
//   the source and the strand's worker thread (started on first need) drains it once the strand is
//   free. A callback therefore never runs inside another one.
//
// Once closed, callbacks are dropped: a component closes its strand before destroying its node.
class Strand {
 public:
  using ErrorHandler = std::function<void(const std::string& what)>;
  using SourceId = std::uint64_t;

  // `on_error` is called (under the strand) when a callback throws; the exception does not propagate
  // into Fast DDS.
  explicit Strand(ErrorHandler on_error = nullptr) : on_error_(std::move(on_error)) {}
  ~Strand();
  Strand(const Strand&) = delete;
  Strand& operator=(const Strand&) = delete;

  // Runs `f` under the strand unless it is closed, waiting for the strand. Returns false when dropped.
  // May be called from a callback (it nests). Must not be called holding a Fast DDS reader's mutex (that
  // is, from a raw listener): use Notify.
  template <class F>
  bool Run(F&& f) {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    if (closed_) return false;
    Owner owner(*this);
    Invoke(f);
    return true;
  }

  // A source of callbacks, typically a subscriber: `drain` takes and handles what it has. It runs under
  // the strand, on whichever thread gets there first.
  SourceId AddSource(std::function<void()> drain);
  // After it returns the source's drain is not running and never runs again. Waits for the strand.
  void RemoveSource(SourceId id);
  // The source has something: drained now when the strand is free, else as soon as it is. Never waits
  // for the strand. Unknown (removed) sources are ignored.
  void Notify(SourceId id);

  // Waits for a running callback to finish, then drops every later one.
  void Close() {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    closed_ = true;
  }

  bool closed() const {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    return closed_;
  }

  // Callbacks the worker thread ran (queued by Notify because the strand was held); for tests.
  std::uint64_t deferred_runs() const { return deferred_runs_.load(); }

 private:
  // Marks the calling thread as the strand's holder while it runs a callback (nested Runs keep it).
  class Owner {
   public:
    explicit Owner(Strand& s) : s_(s), outer_(s.owner_.load() != std::this_thread::get_id()) {
      if (outer_) s_.owner_.store(std::this_thread::get_id());
    }
    ~Owner() {
      if (outer_) s_.owner_.store(std::thread::id());
    }
    Owner(const Owner&) = delete;
    Owner& operator=(const Owner&) = delete;

   private:
    Strand& s_;
    bool outer_;
  };

  template <class F>
  void Invoke(F& f) {
    try {
      f();
    } catch (const std::exception& e) {
      if (on_error_) on_error_(e.what());
    } catch (...) {
      if (on_error_) on_error_("unknown exception");
    }
  }

  // Drains every queued source under the strand (the strand's mutex is held by the caller).
  void DrainQueued();
  void Queue(SourceId id);
  void WorkerLoop();

  mutable std::recursive_mutex mutex_;  // the strand; recursive: a callback may Run or remove a source
  bool closed_ = false;                 // guarded by mutex_
  std::atomic<std::thread::id> owner_{};
  ErrorHandler on_error_;

  // Sources and the queue: guarded by queue_mutex_, which is only ever held briefly and never while
  // waiting for anything else.
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::unordered_map<SourceId, std::shared_ptr<std::function<void()>>> sources_;
  std::vector<SourceId> queued_;
  SourceId next_id_ = 1;
  bool stop_ = false;
  std::thread worker_;
  std::atomic<std::uint64_t> deferred_runs_{0};
};

}  // namespace ralc::dds
