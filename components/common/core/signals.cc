#include "components/common/core/signals.h"

#include <signal.h>

namespace ralc::common {
namespace {

sigset_t StopSet() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

}  // namespace

void BlockStopSignals() {
  const sigset_t set = StopSet();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

SignalWatcher::SignalWatcher(std::function<void(const char*)> on_signal)
    : on_signal_(std::move(on_signal)), thread_([this] { Loop(); }) {}

SignalWatcher::~SignalWatcher() {
  done_ = true;
  thread_.join();
}

void SignalWatcher::Loop() {
  const sigset_t set = StopSet();
  const timespec period{0, 50'000'000};
  while (!done_) {
    const int sig = sigtimedwait(&set, nullptr, &period);
    if (sig == SIGINT || sig == SIGTERM) on_signal_(sig == SIGINT ? "SIGINT" : "SIGTERM");
  }
}

}  // namespace ralc::common
