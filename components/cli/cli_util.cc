#include <signal.h>

#include <atomic>
#include <functional>
#include <memory>
#include <thread>

#include "components/cli/commands.h"

namespace ralc::cli {

std::function<void()> WatchStopSignals(std::atomic<bool>& flag) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  auto done = std::make_shared<std::atomic<bool>>(false);
  auto thread = std::make_shared<std::thread>([set, done, &flag] {
    const timespec period{0, 50'000'000};
    while (!done->load()) {
      const int sig = sigtimedwait(&set, nullptr, &period);
      if (sig == SIGINT || sig == SIGTERM) flag = true;
    }
  });
  return [done, thread] {
    done->store(true);
    if (thread->joinable()) thread->join();
  };
}

}  // namespace ralc::cli
