#include "components/common/dds/strand.h"

#include <algorithm>

namespace ralc::dds {

Strand::~Strand() {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    stop_ = true;
  }
  queue_cv_.notify_all();
  if (!worker_.joinable()) return;
  // The last owner let go from a callback the worker ran: the worker cannot wait for itself.
  if (worker_.get_id() == std::this_thread::get_id()) {
    worker_.detach();
  } else {
    worker_.join();
  }
}

Strand::SourceId Strand::AddSource(std::function<void()> drain) {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  const SourceId id = next_id_++;
  sources_.emplace(id, std::make_shared<std::function<void()>>(std::move(drain)));
  return id;
}

void Strand::RemoveSource(SourceId id) {
  // Holding the strand, no drain of this source runs (the worker and inline drains hold it too).
  std::lock_guard<std::recursive_mutex> strand(mutex_);
  std::lock_guard<std::mutex> lock(queue_mutex_);
  sources_.erase(id);
  queued_.erase(std::remove(queued_.begin(), queued_.end(), id), queued_.end());
}

void Strand::Notify(SourceId id) {
  if (owner_.load() != std::this_thread::get_id()) {
    std::unique_lock<std::recursive_mutex> strand(mutex_, std::try_to_lock);
    if (strand.owns_lock()) {
      if (closed_) return;
      std::shared_ptr<std::function<void()>> drain;
      {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        auto it = sources_.find(id);
        if (it == sources_.end()) return;
        drain = it->second;
      }
      Owner owner(*this);
      Invoke(*drain);
      return;
    }
  }
  Queue(id);  // held by another thread, or by this one (a callback's own write): never wait here
}

void Strand::Queue(SourceId id) {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    if (stop_ || sources_.count(id) == 0) return;
    if (std::find(queued_.begin(), queued_.end(), id) == queued_.end()) queued_.push_back(id);
    if (!worker_.joinable()) worker_ = std::thread([this] { WorkerLoop(); });
  }
  queue_cv_.notify_one();
}

void Strand::DrainQueued() {
  for (;;) {
    std::vector<std::shared_ptr<std::function<void()>>> drains;
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      for (const SourceId id : queued_) {
        auto it = sources_.find(id);
        if (it != sources_.end()) drains.push_back(it->second);
      }
      queued_.clear();
    }
    if (drains.empty()) return;
    for (auto& drain : drains) {
      Invoke(*drain);
      ++deferred_runs_;
    }
  }
}

void Strand::WorkerLoop() {
  std::unique_lock<std::mutex> lock(queue_mutex_);
  for (;;) {
    queue_cv_.wait(lock, [this] { return stop_ || !queued_.empty(); });
    if (stop_) return;
    lock.unlock();
    {
      // The worker holds no Fast DDS lock, so it may wait for the strand.
      std::lock_guard<std::recursive_mutex> strand(mutex_);
      if (closed_) {
        std::lock_guard<std::mutex> q(queue_mutex_);
        queued_.clear();
      } else {
        Owner owner(*this);
        DrainQueued();
      }
    }
    lock.lock();
  }
}

}  // namespace ralc::dds
