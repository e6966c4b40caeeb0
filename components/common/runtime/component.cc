#include "components/common/runtime/component.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <condition_variable>
#include <mutex>

#include "components/common/core/logging.h"
#include "components/common/core/process_info.h"
#include "components/common/core/sd_notify.h"
#include "components/common/core/signals.h"
#include "components/common/core/topics.h"
#include "components/common/dds/message_checks.h"
#include "components/common/dds/participant.h"
#include "components/common/dds/status_conversion.h"
#include "components/common/runtime/lockstep_client.h"
#include "idl/ralc_idl_text.h"
#include "idl/ralc_msgs.h"

namespace ralc::runtime {
namespace {

using common::InputError;

// How far ahead of a free-running component's sim clock a sim/clock sample may be (a minute of sim time:
// a tick is 50 ms; at 10x real time a 6 s hiccup of delivery).
constexpr common::TimeNs kMaxSimClockJumpNs = 60'000'000'000;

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
  flags_.identity = info_.name;
  app.add_option("--security", flags_.security_dir,
                 "DDS Security: a directory made by `ralc security init` (default $RALC_SECURITY_DIR; none: off)");
  app.add_option("--identity", flags_.identity, "The identity of --security to take (default: the component's type)");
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

struct NodeHost::Impl {
  Impl(const RunnerFlags& f, const std::string& profile_path, std::shared_ptr<spdlog::logger> log,
       std::function<void(int, const std::string&)> stop)
      : flags(f), profile(profile_path), logger(std::move(log)), request_stop(std::move(stop)) {}

  void PublishStatus() {
    ralc_msgs::ComponentStatus msg;
    msg.header().stamp_ns(wall.Now());
    msg.header().frame_id("");
    msg.header().seq(heartbeat_seq++);
    msg.name(flags.name);
    msg.host(host);
    msg.pid(pid);
    msg.state(dds::ToMsg(state));
    const auto h = health.Get();
    msg.severity(dds::ToMsg(h.severity));
    // Stopping: why (a launcher on another host tells a component that ended by itself, e.g. "finished",
    // from one its launcher stopped, "SIGTERM").
    const bool stopping = state == common::ComponentState::kStopping || state == common::ComponentState::kStopped;
    msg.message(stopping && !stop_reason.empty() ? "stopping: " + stop_reason : h.message);
    msg.uptime_s(common::NsToSeconds(monotonic.Now() - started));
    msg.software_version(std::string(RALC_VERSION) + " (" + RALC_GIT_COMMIT + ")");
    msg.idl_hash(idl_hash);
    const auto rejected = health.rejections();
    msg.rejected_messages(rejected.count);
    msg.last_rejected(rejected.last);
    status_pub->Write(msg);
    // Under systemd (Type=notify): READY=1 once active, WATCHDOG=1 with every heartbeat while active (a
    // component whose strand hangs stops both, and WatchdogSec= restarts it), STOPPING=1 when stopping.
    if (notify_systemd) {
      if (state == common::ComponentState::kActive) {
        common::SdNotify(notified_ready ? "WATCHDOG=1" : "READY=1\nSTATUS=active");
        notified_ready = true;
      } else if (stopping && !notified_stopping) {
        common::SdNotify("STOPPING=1\nSTATUS=stopping: " + stop_reason);
        notified_stopping = true;
      }
    }
  }

  const bool notify_systemd = common::SdNotifyEnabled();
  bool notified_ready = false, notified_stopping = false;

  const std::uint32_t idl_hash = ralc_msgs::IdlHash();
  std::string stop_reason;
  RunnerFlags flags;
  std::string profile;
  std::shared_ptr<spdlog::logger> logger;
  std::function<void(int, const std::string&)> request_stop;
  common::HealthReport health;
  common::ComponentState state = common::ComponentState::kStarting;
  const common::MonotonicClock monotonic;
  const common::TimeNs started = monotonic.Now();
  const std::string host = common::HostName();
  const std::uint32_t pid = static_cast<std::uint32_t>(getpid());
  std::uint64_t heartbeat_seq = 0;
  common::WallClock wall;
  common::ManualClock sim_clock;
  std::unique_ptr<dds::Participant> participant;
  std::shared_ptr<dds::Strand> strand;
  std::unique_ptr<TimerService> timers;
  std::unique_ptr<dds::Publisher<ralc_msgs::ComponentStatus>> status_pub;
  std::unique_ptr<dds::Subscriber<ralc_msgs::SimClock>> clock_sub;
  std::unique_ptr<LockstepClient> lockstep;
  std::unique_ptr<NodeContext> ctx;
  std::unique_ptr<Node> node;
  bool stopped = false;
};

NodeHost::NodeHost(const RunnerFlags& flags, const std::string& profile, std::shared_ptr<spdlog::logger> logger,
                   std::function<void(int, const std::string&)> request_stop)
    : impl_(std::make_unique<Impl>(flags, profile, std::move(logger), std::move(request_stop))) {
  Impl& m = *impl_;
  dds::ParticipantOptions participant{flags.name, flags.domain, profile};
  participant.security_dir = flags.security_dir;
  participant.identity = flags.identity;
  m.participant = std::make_unique<dds::Participant>(participant);
  const common::Clock& clock = flags.sim_time ? static_cast<const common::Clock&>(m.sim_clock) : m.wall;
  m.strand = std::make_shared<dds::Strand>([&m](const std::string& what) {
    m.logger->error("callback failed: {}", what);
    m.health.Set(common::Severity::kError, "callback failed: " + what);
  });
  m.timers = std::make_unique<TimerService>(clock, m.strand, /*manual_component=*/flags.lockstep);
  m.status_pub = std::make_unique<dds::Publisher<ralc_msgs::ComponentStatus>>(*m.participant, common::topics::kStatus);
  if (flags.lockstep) {
    m.lockstep =
        std::make_unique<LockstepClient>(flags.name, *m.participant, m.sim_clock, *m.timers, m.strand, &m.health);
  } else if (flags.sim_time) {
    m.clock_sub = std::make_unique<dds::Subscriber<ralc_msgs::SimClock>>(
        *m.participant, common::topics::kSimClock, [&m](const ralc_msgs::SimClock& c) {
          // The simulator advances its clock a tick (50 ms) at a time: a sample far ahead of this
          // component's clock, once it runs, is not the simulator's (a garbage clock would fire every
          // timer and make every fresh sample look stale).
          std::string fault = dds::CheckMessage(c);
          const common::TimeNs now = m.sim_clock.Now();
          if (fault.empty() && now > 0 && c.sim_time_ns() > now + kMaxSimClockJumpNs) {
            fault = "sim_time_ns: " + std::to_string((c.sim_time_ns() - now) / 1'000'000) + " ms ahead of the clock";
          }
          if (!fault.empty()) {
            m.health.Rejected(common::topics::kSimClock.name, fault);
            return;
          }
          m.sim_clock.Set(c.sim_time_ns());
          m.timers->Notify();
        });
  }
  m.ctx = std::make_unique<NodeContext>(flags.name, *m.participant, clock, m.strand, *m.timers, m.health, m.logger,
                                        m.request_stop, m.lockstep.get());
}

NodeHost::~NodeHost() {
  if (impl_ && impl_->node) Stop("destroyed");
  if (impl_ && !impl_->stopped) {
    impl_->timers->Stop();
    impl_->strand->Close();
  }
}

void NodeHost::Start(const std::function<std::unique_ptr<Node>(NodeContext&)>& make_node) {
  Impl& m = *impl_;
  m.node = make_node(*m.ctx);
  if (m.lockstep) m.lockstep->Start();
  m.state = common::ComponentState::kActive;
  m.strand->Run([&m] { m.PublishStatus(); });
  m.timers->Add(
      1.0, [&m] { m.PublishStatus(); }, common::TimerClock::kWall);
  if (const int restarts = common::RestartCount(); restarts > 0) {
    m.logger->info("active (domain {}, profile {}, pid {}), restart {}: joined the running stack", m.flags.domain,
                   m.profile, m.pid, restarts);
  } else {
    m.logger->info("active (domain {}, profile {}, pid {})", m.flags.domain, m.profile, m.pid);
  }
}

void NodeHost::Stop(const std::string& reason) {
  Impl& m = *impl_;
  if (m.stopped) return;
  m.stopped = true;
  m.logger->info("stopping: {}", reason);
  m.strand->Run([&m, reason] {
    m.stop_reason = reason;  // under the strand, with the state the heartbeats read it with
    m.state = common::ComponentState::kStopping;
    m.PublishStatus();
  });
  m.timers->Stop();
  m.strand->Close();
  m.node.reset();
  m.clock_sub.reset();
  m.lockstep.reset();
  m.state = common::ComponentState::kStopped;
  m.PublishStatus();
  // The last heartbeats reach their readers before the participant goes (bounded: a reader that died
  // unnoticed never acknowledges). A launch on another host ends on the explorer's "stopping"; in a
  // secured two-host run it was lost with the participant, and the robot's launch waited for its max
  // runtime.
  m.status_pub->WaitForAcknowledgments(std::chrono::seconds(1));
}

int ComponentRunner::Run(const std::function<std::unique_ptr<Node>(NodeContext&)>& make_node) {
  return RunHosts({{flags_, make_node}});
}

int ComponentRunner::RunHosts(const std::vector<HostedNode>& nodes,
                              const std::function<void(spdlog::logger&)>& on_started) {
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
  auto request_stop = [&](int code, const std::string& reason) { stop.Request(code, reason); };
  std::vector<std::unique_ptr<NodeHost>> hosts;  // started ones, in order
  auto stop_all = [&](const std::string& reason) {
    for (auto it = hosts.rbegin(); it != hosts.rend(); ++it) (*it)->Stop(reason);
    hosts.clear();
  };
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const HostedNode& n = nodes[i];
    auto node_logger = i == 0 ? logger : common::SetUpLogging(n.flags.name, common::ParseLogLevel(n.flags.log_level));
    std::unique_ptr<NodeHost> host;
    try {
      host = std::make_unique<NodeHost>(n.flags, profile, node_logger, request_stop);
      host->Start(n.make_node);
    } catch (const InputError& e) {
      host.reset();
      stop_all("start failed");
      return BadInput(e.what());
    } catch (const std::exception& e) {
      logger->critical("cannot start: {}", e.what());
      host.reset();
      stop_all("start failed");
      return common::kExitFailure;
    }
    hosts.push_back(std::move(host));
  }
  if (on_started) on_started(*logger);
  stop.Wait(flags_.max_runtime_s);
  const int exit_code = stop.exit_code();
  stop_all(stop.reason());
  logger->info("stopped (exit code {})", exit_code);
  return exit_code;
}

}  // namespace ralc::runtime
