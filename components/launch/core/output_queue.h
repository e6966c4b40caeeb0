#pragma once

// The launcher's output, written from a thread of its own: a reader that stops reading `ralc launch`'s
// output (a paused pager, a stuck ssh session, a test that reads only now and then) fills the pipe, and a
// write to a full pipe blocks. Written inline, that stopped the launcher's supervision, its reading of its
// children's output, and so the children themselves. Here the launcher only queues lines; at most
// `capacity_bytes` wait, later lines are dropped and counted, and the count is written as a line of its
// own once the output moves again. Lines go to the FILE's descriptor with write(2), not through the
// FILE's buffer: others writing to the same FILE should flush their lines.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

namespace ralc::launch {

class OutputQueue {
 public:
  explicit OutputQueue(std::FILE* out, std::size_t capacity_bytes = 1u << 20);
  // Waits up to 2 s for the queued lines to be written; a writer still blocked then is abandoned.
  ~OutputQueue();
  OutputQueue(const OutputQueue&) = delete;
  OutputQueue& operator=(const OutputQueue&) = delete;

  // kKeep lines (the launcher's own: starts, restarts, exit codes) may fill four times the capacity, so
  // a flood of children's output does not drop them.
  enum class Priority { kNormal, kKeep };
  // Queues one line (without its newline). Never blocks on the output.
  void Push(std::string line, Priority priority = Priority::kNormal);
  // Waits until every line queued so far was written (or dropped). False on timeout.
  bool Flush(std::chrono::milliseconds timeout);
  // Lines dropped so far because the queue was full.
  std::uint64_t dropped() const;

 private:
  struct State;
  std::shared_ptr<State> state_;  // shared with the writer thread, which may outlive this object
};

}  // namespace ralc::launch
