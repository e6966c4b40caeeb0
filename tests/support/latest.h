#pragma once

// The newest sample of a topic, for tests that subscribe and wait on conditions with deadlines.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>

namespace ralc::testing {

template <class T>
struct Latest {
  std::mutex m;
  std::condition_variable cv;
  std::optional<T> value;
  std::size_t count = 0;

  void Set(const T& v) {
    std::lock_guard<std::mutex> l(m);
    value = v;
    ++count;
    cv.notify_all();
  }
  // The newest sample once it satisfies `pred`; nullopt at the deadline.
  std::optional<T> Await(const std::function<bool(const T&)>& pred, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> l(m);
    if (!cv.wait_for(l, timeout, [&] { return value && pred(*value); })) return std::nullopt;
    return value;
  }
  // The same, std::runtime_error("timeout") at the deadline.
  T WaitFor(const std::function<bool(const T&)>& pred,
            std::chrono::milliseconds timeout = std::chrono::milliseconds(10000)) {
    auto v = Await(pred, timeout);
    if (!v) throw std::runtime_error("timeout");
    return *v;
  }
};

}  // namespace ralc::testing
