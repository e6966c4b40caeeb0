#include "components/common/dds/log_bridge.h"

#include <spdlog/spdlog.h>

#include <cstdlib>
#include <fastdds/dds/log/Log.hpp>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "components/common/core/clock.h"
#include "components/common/core/repeat_limiter.h"

namespace fdds = eprosima::fastdds::dds;

namespace ralc::dds {
namespace {

struct BridgeState {
  std::mutex mutex;
  bool capturing = false;
  std::vector<std::string> captured;
  common::RepeatLimiter repeats{10.0};  // warnings and errors: each text at most once per 10 s
  common::MonotonicClock clock;
};

// Never destroyed: Fast DDS's logging thread may still consume an entry while the process's statics go
// at exit (ThreadSanitizer saw the repeat limiter's map freed under it).
BridgeState& State() {
  static BridgeState* s = new BridgeState;
  return *s;
}

class BridgeConsumer : public fdds::LogConsumer {
 public:
  void Consume(const fdds::Log::Entry& entry) override {
    const std::string category = entry.context.category != nullptr ? entry.context.category : "";
    const std::string function = entry.context.function != nullptr ? entry.context.function : "";
    auto& s = State();
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      if (s.capturing) {
        s.captured.push_back(entry.message + (function.empty() ? "" : " (" + function + ")"));
        return;
      }
    }
    // Fast DDS 2.x warns this when the shared-memory transport recycles a buffer no reader is processing
    // (discovery traffic to peers that went away); it does not mean data loss (eProsima/Fast-DDS#6206).
    // It also warns when a submessage arrives for an entity with no reader ("Data received when NO readers
    // are listening", "No Reader accepts this message"), which is what a reader just deleted (a monitoring
    // tool closing a topic) or not matched yet sees; the writer's protocol repeats what a reliable reader
    // needs. With DDS Security, "No key material yet" is a writer sending to a peer whose key exchange
    // has not finished (the first second of a secured stack); reliable writers send it again.
    const bool benign = entry.message.find("Buffer is being invalidated") != std::string::npos ||
                        entry.message.find("Data received when NO readers are listening") != std::string::npos ||
                        entry.message.find("No Reader accepts this message") != std::string::npos ||
                        entry.message.find("No key material yet") != std::string::npos;
    const bool error = entry.kind == fdds::Log::Kind::Error;
    if (error || (entry.kind == fdds::Log::Kind::Warning && !benign)) {
      // A link down makes every send warn "Network is unreachable": once per 10 s, with the count.
      std::optional<std::string> text;
      {
        std::lock_guard<std::mutex> lock(s.mutex);
        text = s.repeats.Admit("fastdds [" + category + "] " + entry.message, s.clock.Now());
      }
      if (!text) return;
      if (error) {
        spdlog::error("{}", *text);
      } else {
        spdlog::warn("{}", *text);
      }
    } else {
      spdlog::debug("fastdds [{}] {}", category, entry.message);
    }
  }
};

}  // namespace

void InstallLogBridge() {
  static std::once_flag once;
  std::call_once(once, [] {
    fdds::Log::ClearConsumers();
    fdds::Log::RegisterConsumer(std::make_unique<BridgeConsumer>());
    fdds::Log::SetVerbosity(fdds::Log::Kind::Warning);
    // Fast DDS's logging thread hands entries to spdlog's default logger. At exit the process's statics
    // go, spdlog's registry (and that logger) among them, while the thread may still consume an entry
    // (ThreadSanitizer saw a logger freed under it). Registered after the registry was built, this runs
    // before it is destroyed (it is built here, if nothing built it yet): the queue is written out and the
    // thread stopped first.
    spdlog::default_logger();
    std::atexit([] {
      fdds::Log::Flush();
      fdds::Log::KillThread();
    });
  });
}

LogCapture::LogCapture() {
  InstallLogBridge();
  auto& s = State();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.capturing = true;
  s.captured.clear();
}

LogCapture::~LogCapture() {
  fdds::Log::Flush();
  auto& s = State();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.capturing = false;
  s.captured.clear();
}

std::vector<std::string> LogCapture::Entries() {
  fdds::Log::Flush();
  auto& s = State();
  std::lock_guard<std::mutex> lock(s.mutex);
  return s.captured;
}

}  // namespace ralc::dds
