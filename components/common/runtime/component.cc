#include "components/common/runtime/component.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <condition_variable>
#include <mutex>

#include "components/common/core/logging.h"
#include "components/common/core/process_info.h"
#include "components/common/core/signals.h"
#include "components/common/core/topics.h"
#include "components/common/dds/participant.h"
#include "components/common/dds/status_conversion.h"
#include "components/common/runtime/lockstep_client.h"
#include "idl/ralc_msgs.h"

namespace ralc::runtime {
namespace {

using common::InputError;

// Where the process is asked to stop from: signals, --max-runtime, the node.
class StopSignal {
 public:
  void Request(int exit_code, const std::string& reason) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (requested_) return;
      requested_ = true;
      exit_code_ = exit_code;
      reason_ = reason;
    }
    cv_.notify_all();
  }
  // Waits until requested or `timeout_s` (> 0) passed; on timeout requests itself with exit 0.
  void Wait(double timeout_s) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (timeout_s > 0) {
      if (!cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return requested_; })) {
        requested_ = true;
        exit_code_ = common::kExitOk;
        reason_ = "max runtime reached";
      }
    } else {
      cv_.wait(lock, [&] { return requested_; });
    }
  }
  int exit_code() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return exit_code_;
  }
  std::string reason() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return reason_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool requested_ = false;
  int exit_code_ = common::kExitOk;
  std::string reason_;
};

}  // namespace

ComponentRunner::ComponentRunner(ComponentInfo info) : info_(std::move(info)) {}

int ComponentRunner::BadInput(const std::string& message) const {
  std::cerr << info_.name << ": error: " << message << std::endl;
  return common::kExitBadInput;
}

int ComponentRunner::ParseFlags(int argc, char** argv) {
  common::BlockStopSignals();

  CLI::App app{info_.description, "ralc_" + info_.name};
  flags_.name = info_.name;
  app.add_option("--config", flags_.config_path, "YAML configuration (keys mirror the component's options)");
  app.add_option("--set", flags_.overrides, "Override one configuration key: KEY=VALUE (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--domain", flags_.domain, "DDS domain id (default $RALC_DOMAIN_ID, else 0)");
  app.add_option("--profile", flags_.profile, "Fast DDS XML profile file (default: localhost-only profile)");
  app.add_option("--name", flags_.name, "Participant and heartbeat name");
  app.add_option("--max-runtime", flags_.max_runtime_s, "Stop cleanly after this many wall seconds (0: never)");
  app.add_option("--log-level", flags_.log_level, "trace|debug|info|warn|error|critical|off");
  app.add_flag("--sim-time", flags_.sim_time, "Follow the simulator clock (sim/clock)");
  app.add_flag("--lockstep", flags_.lockstep, "Take part in the simulator's lockstep (implies --sim-time)");
  app.add_flag("--check-config", flags_.check_config, "Validate the configuration and exit");
  app.add_flag("--print-config", flags_.print_config, "Print the effective configuration and exit");
  try {
    flags_.domain = dds::DefaultDomainId();
    app.parse(argc, argv);
    dds::ValidateDomainId(flags_.domain);
    common::ParseLogLevel(flags_.log_level);
    if (flags_.max_runtime_s < 0) throw InputError("", "--max-runtime", "must be >= 0");
    if (flags_.name.empty()) throw InputError("", "--name", "must not be empty");
    if (flags_.lockstep) flags_.sim_time = true;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return BadInput(e.what());
  } catch (const InputError& e) {
    return BadInput(e.what());
  }
  return -1;
}

int ComponentRunner::Run(const std::function<std::unique_ptr<Node>(NodeContext&)>& make_node) {
  std::string profile;
  try {
    profile = dds::ResolveProfileFile(flags_.profile);
    dds::LoadProfiles(profile);
  } catch (const InputError& e) {
    return BadInput(e.what());
  }
  auto logger = common::SetUpLogging(flags_.name, common::ParseLogLevel(flags_.log_level));

  StopSignal stop;
  common::SignalWatcher signals([&](const char* name) { stop.Request(common::kExitOk, name); });
  common::HealthReport health;
  common::ComponentState state = common::ComponentState::kStarting;
  const common::MonotonicClock monotonic;
  const common::TimeNs started = monotonic.Now();

  std::unique_ptr<dds::Participant> participant;
  try {
    participant = std::make_unique<dds::Participant>(dds::ParticipantOptions{flags_.name, flags_.domain, profile});
  } catch (const InputError& e) {
    return BadInput(e.what());
  } catch (const std::exception& e) {
    logger->critical("{}", e.what());
    return common::kExitFailure;
  }

  int exit_code = common::kExitOk;
  {
    common::WallClock wall;
    common::ManualClock sim_clock;
    const common::Clock& clock = flags_.sim_time ? static_cast<const common::Clock&>(sim_clock) : wall;
    auto strand = std::make_shared<dds::Strand>([&](const std::string& what) {
      logger->error("callback failed: {}", what);
      health.Set(common::Severity::kError, "callback failed: " + what);
    });
    TimerService timers(clock, strand, /*manual_component=*/flags_.lockstep);

    const std::string host = common::HostName();
    const auto pid = static_cast<std::uint32_t>(getpid());
    std::uint64_t heartbeat_seq = 0;
    dds::Publisher<ralc_msgs::ComponentStatus> status_pub(*participant, common::topics::kStatus);
    auto publish_status = [&] {
      ralc_msgs::ComponentStatus msg;
      msg.header().stamp_ns(wall.Now());
      msg.header().frame_id("");
      msg.header().seq(heartbeat_seq++);
      msg.name(flags_.name);
      msg.host(host);
      msg.pid(pid);
      msg.state(dds::ToMsg(state));
      const auto h = health.Get();
      msg.severity(dds::ToMsg(h.severity));
      msg.message(h.message);
      msg.uptime_s(common::NsToSeconds(monotonic.Now() - started));
      status_pub.Write(msg);
    };

    std::unique_ptr<dds::Subscriber<ralc_msgs::SimClock>> clock_sub;
    std::unique_ptr<LockstepClient> lockstep;
    if (flags_.lockstep) {
      lockstep = std::make_unique<LockstepClient>(flags_.name, *participant, sim_clock, timers, strand);
    } else if (flags_.sim_time) {
      clock_sub = std::make_unique<dds::Subscriber<ralc_msgs::SimClock>>(*participant, common::topics::kSimClock,
                                                                         [&](const ralc_msgs::SimClock& c) {
                                                                           sim_clock.Set(c.sim_time_ns());
                                                                           timers.Notify();
                                                                         });
    }

    auto request_stop = [&](int code, const std::string& reason) { stop.Request(code, reason); };
    NodeContext ctx(flags_.name, *participant, clock, strand, timers, health, logger, request_stop, lockstep.get());
    std::unique_ptr<Node> node;
    try {
      node = make_node(ctx);
    } catch (const InputError& e) {
      timers.Stop();
      return BadInput(e.what());
    } catch (const std::exception& e) {
      logger->critical("cannot start: {}", e.what());
      timers.Stop();
      return common::kExitFailure;
    }

    if (lockstep) lockstep->Start();
    state = common::ComponentState::kActive;
    strand->Run(publish_status);
    timers.Add(1.0, publish_status, common::TimerClock::kWall);
    logger->info("active (domain {}, profile {}, pid {})", flags_.domain, profile, pid);

    stop.Wait(flags_.max_runtime_s);
    exit_code = stop.exit_code();
    logger->info("stopping: {}", stop.reason());

    strand->Run([&] {
      state = common::ComponentState::kStopping;
      publish_status();
    });
    timers.Stop();
    strand->Close();
    node.reset();
    clock_sub.reset();
    lockstep.reset();
    state = common::ComponentState::kStopped;
    publish_status();
  }
  participant.reset();
  logger->info("stopped (exit code {})", exit_code);
  return exit_code;
}

}  // namespace ralc::runtime
