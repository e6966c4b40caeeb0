#include "components/launch/core/output_queue.h"

#include <unistd.h>

#include <cerrno>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

namespace ralc::launch {

struct OutputQueue::State {
  std::FILE* out = nullptr;
  std::size_t capacity = 0;
  std::mutex mutex;
  std::condition_variable cv;    // lines queued, or stop
  std::condition_variable idle;  // everything queued so far was written
  // A line, or the count of the lines dropped just before (`weight` lines pushed).
  struct Entry {
    std::string text;
    std::uint64_t weight = 1;
  };
  std::deque<Entry> lines;
  std::size_t bytes = 0;
  std::uint64_t dropped_total = 0;
  std::uint64_t dropped_unreported = 0;
  std::uint64_t pushed = 0;   // lines queued or dropped
  std::uint64_t handled = 0;  // lines written or dropped
  bool stop = false;
  bool done = false;    // the writer thread ended
  bool failed = false;  // the output refused a write (writer thread only)

  // With a file descriptor, straight to it: a write blocked on a stuck reader then holds no stdio lock,
  // so the process can still exit (exit() flushes every FILE and would wait for that lock forever).
  void Write(const std::string& text) {
    const int fd = fileno(out);
    if (fd < 0) {
      std::fwrite(text.data(), 1, text.size(), out);
      std::fflush(out);
      return;
    }
    std::size_t done_bytes = 0;
    while (done_bytes < text.size() && !failed) {
      const ssize_t n = ::write(fd, text.data() + done_bytes, text.size() - done_bytes);
      if (n > 0) {
        done_bytes += static_cast<std::size_t>(n);
      } else if (n < 0 && errno != EINTR) {
        failed = true;  // closed or broken output: later lines go nowhere
      }
    }
  }

  // Queues the count of the lines dropped since the last count (mutex held).
  void ReportDropped() {
    if (dropped_unreported == 0) return;
    lines.push_back({"[launch] " + std::to_string(dropped_unreported) +
                         " lines of output dropped: the output was not read fast enough",
                     dropped_unreported});
    dropped_unreported = 0;
  }

  void Loop() {
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      cv.wait(lock, [&] { return stop || !lines.empty() || dropped_unreported > 0; });
      if (lines.empty() && dropped_unreported == 0) break;  // stop, and nothing left
      // The lines still queued came before the ones dropped since, so the count goes after them.
      ReportDropped();
      std::deque<Entry> batch;
      batch.swap(lines);
      bytes = 0;
      lock.unlock();
      std::string text;
      std::uint64_t weight = 0;
      for (const auto& entry : batch) {
        text += entry.text;
        text += '\n';
        weight += entry.weight;
      }
      Write(text);
      lock.lock();
      handled += weight;
      idle.notify_all();
    }
    done = true;
    idle.notify_all();
  }
};

OutputQueue::OutputQueue(std::FILE* out, std::size_t capacity_bytes) : state_(std::make_shared<State>()) {
  state_->out = out;
  state_->capacity = capacity_bytes;
  std::thread([s = state_] { s->Loop(); }).detach();
}

OutputQueue::~OutputQueue() {
  Flush(std::chrono::seconds(2));
  std::unique_lock<std::mutex> lock(state_->mutex);
  state_->stop = true;
  state_->cv.notify_all();
  // Bounded: a writer blocked on a reader that never reads keeps the state alive and is left behind.
  state_->idle.wait_for(lock, std::chrono::milliseconds(200), [&] { return state_->done; });
}

void OutputQueue::Push(std::string line, Priority priority) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  ++state_->pushed;
  const std::size_t limit = priority == Priority::kKeep ? 4 * state_->capacity : state_->capacity;
  if (state_->bytes + line.size() + 1 > limit && !state_->lines.empty()) {
    ++state_->dropped_total;
    ++state_->dropped_unreported;
    return;
  }
  state_->ReportDropped();  // the lines dropped before this one are counted before it
  state_->bytes += line.size() + 1;
  state_->lines.push_back({std::move(line), 1});
  state_->cv.notify_one();
}

bool OutputQueue::Flush(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(state_->mutex);
  const std::uint64_t target = state_->pushed;
  // A dropped line counts as handled once its count was written.
  return state_->idle.wait_for(lock, timeout, [&] { return state_->done || state_->handled >= target; });
}

std::uint64_t OutputQueue::dropped() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->dropped_total;
}

}  // namespace ralc::launch
