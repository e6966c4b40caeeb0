// `ralc ctl pause|resume|dock|goto X Y [YAW]|estop [--clear]|status` and `ralc teleop`: the operator's
// commands to a running stack, on control/command. The explorer acts on pause, resume, dock, goto and the
// teleop take-over; the navigator latches the e-stop and follows teleop velocities. Each command carries a
// random id; `ralc ctl` waits until the component that acts on it acknowledges that id
// (exploration/state, navigation/status: control_command_id, control_accepted, control_message) and exits
// 0 when it was carried out, 1 when refused or unanswered.

#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>
#include <random>
#include <thread>

#include "components/cli/commands.h"
#include "components/cli/guarded.h"
#include "components/common/core/errors.h"
#include "components/common/core/signals.h"
#include "components/common/core/topics.h"
#include "components/common/dds/participant.h"
#include "components/common/dds/pubsub.h"
#include "components/navigator/core/teleop_keys.h"
#include "idl/ralc_msgs.h"

namespace ralc::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct CtlArgs {
  std::string verb;          // pause | resume | dock | goto | estop | status
  std::vector<double> xy;    // goto: X Y [YAW]
  bool clear = false;        // estop --clear
  bool wait_done = false;    // goto/dock: wait for the goal's outcome
  double wait_s = 10.0;      // for discovery and the acknowledgement
  double timeout_s = 300.0;  // --wait-done
  int domain = -1;
  std::string profile;
};

struct TeleopArgs {
  double speed = 0.2;  // m/s
  double turn = 0.8;   // rad/s
  double rate_hz = 20;
  double wait_s = 10.0;
  int domain = -1;
  std::string profile;
};

Clock::time_point After(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

std::uint64_t NewCommandId() {
  static std::mt19937_64 rng{std::random_device{}() ^
                             static_cast<std::uint64_t>(Clock::now().time_since_epoch().count())};
  std::uint64_t id = 0;
  while (id == 0) id = rng();
  return id;
}

std::string Source(const char* tool) {
  char host[128] = "?";
  gethostname(host, sizeof(host) - 1);
  return std::string(tool) + "@" + host + " (pid " + std::to_string(getpid()) + ")";
}

const char* ModeName(ralc_msgs::ControlMode m) {
  switch (m) {
    case ralc_msgs::CONTROL_MODE_AUTO: return "auto";
    case ralc_msgs::CONTROL_MODE_PAUSED: return "paused";
    case ralc_msgs::CONTROL_MODE_GOTO: return "goto";
    case ralc_msgs::CONTROL_MODE_TELEOP: return "teleop";
    case ralc_msgs::CONTROL_MODE_ESTOP: return "estop";
  }
  return "?";
}

// The stack's side of the conversation: the explorer's and the navigator's latest reports, and the
// command publisher.
class Operator {
 public:
  Operator(const std::string& name, int domain, const std::string& profile)
      : participant_(Options(name, domain, profile)),
        domain_(domain),
        state_sub_(participant_, common::topics::kExplorationState,
                   [this](const ralc_msgs::ExplorationState& m) {
                     std::lock_guard<std::mutex> lock(mutex_);
                     state_ = m;
                     cv_.notify_all();
                   }),
        nav_sub_(participant_, common::topics::kNavigationStatus,
                 [this](const ralc_msgs::NavigationStatus& m) {
                   std::lock_guard<std::mutex> lock(mutex_);
                   nav_ = m;
                   cv_.notify_all();
                 }),
        pub_(participant_, common::topics::kControlCommand) {}

  int domain() const { return domain_; }

  static dds::ParticipantOptions Options(const std::string& name, int domain, const std::string& profile) {
    dds::ParticipantOptions o{name, domain, dds::ResolveProfileFile(profile)};
    o.shared_memory = false;  // a short-lived tool: see ParticipantOptions::shared_memory
    o.identity = "operator";  // with DDS Security ($RALC_SECURITY_DIR)
    return o;
  }

  // Waits for a reader of control/command (an explorer or a navigator).
  void WaitForStack(double wait_s) {
    if (pub_.WaitForMatched(1, std::chrono::milliseconds(static_cast<long>(wait_s * 1000)))) return;
    throw std::runtime_error("nothing reads control/command on domain " + std::to_string(domain_) + " within " +
                             Seconds(wait_s) + " (is a stack running? ralc node list --domain " +
                             std::to_string(domain_) + ")");
  }

  void Send(ralc_msgs::ControlCommand& m) {
    m.header().stamp_ns(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
            .count());
    m.header().seq(seq_++);
    pub_.Write(m);
  }
  void Flush() { pub_.WaitForAcknowledgments(std::chrono::seconds(2)); }

  // Waits until `done` holds on the latest reports (under the lock), or the deadline.
  template <typename Pred>
  bool WaitUntil(Clock::time_point deadline, Pred done) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_until(lock, deadline, [&] { return done(state_, nav_); });
  }
  std::optional<ralc_msgs::ExplorationState> state() {
    std::lock_guard<std::mutex> lock(mutex_);
    return state_;
  }
  std::optional<ralc_msgs::NavigationStatus> nav() {
    std::lock_guard<std::mutex> lock(mutex_);
    return nav_;
  }

  static std::string Seconds(double s) {
    char b[32];
    std::snprintf(b, sizeof(b), "%.1f s", s);
    return b;
  }

 private:
  dds::Participant participant_;
  int domain_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<ralc_msgs::ExplorationState> state_;
  std::optional<ralc_msgs::NavigationStatus> nav_;
  dds::Subscriber<ralc_msgs::ExplorationState> state_sub_;
  dds::Subscriber<ralc_msgs::NavigationStatus> nav_sub_;
  dds::Publisher<ralc_msgs::ControlCommand> pub_;
  std::uint64_t seq_ = 0;
};

using State = std::optional<ralc_msgs::ExplorationState>;
using Nav = std::optional<ralc_msgs::NavigationStatus>;

int PrintStatus(Operator& op, double wait_s) {
  const auto deadline = After(std::min(wait_s, 3.0));
  op.WaitUntil(deadline, [](const State& s, const Nav& n) { return s.has_value() && n.has_value(); });
  // Both topics are latched with a history of 5: what came first is the oldest; the newest follows at once.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto s = op.state();
  const auto n = op.nav();
  if (!s && !n) {
    std::fprintf(stderr, "ralc ctl: no explorer or navigator reports on domain %d\n", op.domain());
    return common::kExitFailure;
  }
  if (s) {
    std::printf("explorer:  control %s; %s\n", ModeName(s->control()),
                s->control_message().empty() ? "no command yet" : s->control_message().c_str());
  } else {
    std::printf("explorer:  none reporting\n");
  }
  if (n) {
    std::printf("navigator: e-stop %s, teleop %s, goal %llu; %s\n", n->estop() ? "LATCHED" : "off",
                n->teleop() ? "on" : "off", static_cast<unsigned long long>(n->goal_id()), n->message().c_str());
  } else {
    std::printf("navigator: none reporting\n");
  }
  return common::kExitOk;
}

int RunCtl(const CtlArgs& a) {
  const int domain = a.domain >= 0 ? a.domain : dds::DefaultDomainId();
  dds::ValidateDomainId(domain);
  ralc_msgs::ControlCommand m;
  if (a.verb == "pause") {
    m.kind(ralc_msgs::CONTROL_PAUSE);
  } else if (a.verb == "resume") {
    m.kind(ralc_msgs::CONTROL_RESUME);
  } else if (a.verb == "dock") {
    m.kind(ralc_msgs::CONTROL_DOCK);
  } else if (a.verb == "goto") {
    if (a.xy.size() < 2 || a.xy.size() > 3) throw common::InputError("", "goto", "expected X Y [YAW] (map frame)");
    for (const double v : a.xy) {
      if (!std::isfinite(v)) throw common::InputError("", "goto", "X, Y and YAW must be finite");
    }
    m.kind(ralc_msgs::CONTROL_GOTO);
    m.target().x(a.xy[0]);
    m.target().y(a.xy[1]);
    m.target().yaw(a.xy.size() == 3 ? a.xy[2] : 0.0);
    m.use_yaw(a.xy.size() == 3);
  } else if (a.verb == "estop") {
    m.kind(a.clear ? ralc_msgs::CONTROL_ESTOP_CLEAR : ralc_msgs::CONTROL_ESTOP);
  } else if (a.verb != "status") {
    throw common::InputError("", "ctl", "unknown command '" + a.verb + "'");
  }
  Operator op("ralc_ctl", domain, a.profile);
  if (a.verb == "status") return PrintStatus(op, a.wait_s);

  op.WaitForStack(a.wait_s);
  const std::uint64_t id = NewCommandId();
  m.command_id(id);
  m.source(Source("ralc ctl"));
  const auto deadline = After(a.wait_s);
  const bool estop = a.verb == "estop";
  // Sent again every half second until acknowledged: control/command is volatile, and the first match
  // (WaitForStack) may be the navigator's reader alone, the explorer's not yet discovered. The id makes a
  // repeat harmless (each component acts on an id once).
  auto send_until = [&](auto acked) {
    while (Clock::now() < deadline) {
      op.Send(m);
      if (op.WaitUntil(std::min(deadline, After(0.5)), acked)) return true;
    }
    return false;
  };
  if (estop) {
    // Both latch it. The navigator's acknowledgement is the one that counts (it holds the robot); the
    // explorer's, when one reports, is waited for too (it refuses goals until the clear).
    send_until([&](const State& s, const Nav& n) {
      return n && n->control_command_id() == id && (!s || s->control_command_id() == id);
    });
    const auto n = op.nav();
    const auto s = op.state();
    const bool nav_ok = n && n->control_command_id() == id;
    const bool explorer_ok = !s || s->control_command_id() == id;
    if (s && explorer_ok) std::printf("explorer:  %s\n", s->control_message().c_str());
    if (!nav_ok) {
      std::fprintf(stderr, "ralc ctl: no navigator acknowledged the %s within %s: the robot may still move\n",
                   a.clear ? "e-stop's release" : "e-stop", Operator::Seconds(a.wait_s).c_str());
      return common::kExitFailure;
    }
    std::printf("navigator: %s\n", n->control_message().c_str());
    if (!explorer_ok) {
      std::fprintf(stderr, "ralc ctl: the explorer did not acknowledge within %s (the navigator refuses its goals)\n",
                   Operator::Seconds(a.wait_s).c_str());
    }
    return common::kExitOk;
  }
  const bool acked = send_until([&](const State& s, const Nav&) { return s && s->control_command_id() == id; });
  if (!acked) {
    std::fprintf(stderr, "ralc ctl: no explorer acknowledged '%s' within %s\n", a.verb.c_str(),
                 Operator::Seconds(a.wait_s).c_str());
    return common::kExitFailure;
  }
  auto s = op.state();
  std::printf("%s\n", s->control_message().c_str());
  if (!s->control_accepted()) return common::kExitFailure;
  if (a.wait_done && (a.verb == "goto" || a.verb == "dock")) {
    const bool done = op.WaitUntil(After(a.timeout_s), [&](const State& st, const Nav&) {
      return st && (st->control_command_id() != id || st->control() != ralc_msgs::CONTROL_MODE_GOTO);
    });
    s = op.state();
    if (!done) {
      std::fprintf(stderr, "ralc ctl: the goal did not end within %s\n", Operator::Seconds(a.timeout_s).c_str());
      return common::kExitFailure;
    }
    if (s->control_command_id() != id) {
      std::fprintf(stderr, "ralc ctl: another command took over: %s\n", s->control_message().c_str());
      return common::kExitFailure;
    }
    std::printf("%s\n", s->control_message().c_str());
    return s->control_message().find("; reached") != std::string::npos ? common::kExitOk : common::kExitFailure;
  }
  return common::kExitOk;
}

// The terminal in raw mode (no line buffering, no echo, Ctrl-C as a key) while the object lives.
class RawTerminal {
 public:
  RawTerminal() {
    if (!isatty(STDIN_FILENO) || tcgetattr(STDIN_FILENO, &saved_) != 0) return;
    termios raw = saved_;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO | ISIG);
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    active_ = tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
  }
  ~RawTerminal() {
    if (active_) tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  bool active() const { return active_; }

 private:
  termios saved_{};
  bool active_ = false;
};

int RunTeleop(const TeleopArgs& a) {
  const int domain = a.domain >= 0 ? a.domain : dds::DefaultDomainId();
  dds::ValidateDomainId(domain);
  if (!(a.rate_hz >= 1 && a.rate_hz <= 100)) throw common::InputError("", "--rate", "between 1 and 100 Hz");
  if (!(a.speed > 0 && a.turn > 0)) throw common::InputError("", "--speed", "speeds must be positive");
  Operator op("ralc_teleop", domain, a.profile);
  op.WaitForStack(a.wait_s);
  std::atomic<bool> stop{false};
  common::SignalWatcher signals([&](const char*) { stop = true; });
  RawTerminal terminal;
  navigator::TeleopKeys keys(a.speed, a.turn);
  const std::string source = Source("ralc teleop");
  std::uint64_t session = NewCommandId();
  auto session_start = Clock::now();
  std::fprintf(stderr, "ralc teleop on domain %d (the navigator clamps to the robot's limits)\n%s\n", domain,
               navigator::TeleopKeys::Help().c_str());

  auto send = [&](ralc_msgs::ControlKind kind, std::uint64_t id) {
    ralc_msgs::ControlCommand m;
    m.command_id(id);
    m.kind(kind);
    m.twist().vx(keys.command().v);
    m.twist().wz(keys.command().w);
    m.source(source);
    op.Send(m);
  };
  // In control: no explorer, or the explorer handed control to this session.
  auto in_control = [&] {
    const auto s = op.state();
    return !s || (s->control() == ralc_msgs::CONTROL_MODE_TELEOP && s->control_command_id() == session);
  };
  std::string last_line;
  auto show = [&] {
    const auto s = op.state();
    const auto n = op.nav();
    char line[320];
    std::snprintf(line, sizeof(line), "v %+.2f m/s  w %+.2f rad/s  | explorer: %s | navigator: %s", keys.command().v,
                  keys.command().w, s ? ModeName(s->control()) : "none",
                  n ? (n->estop()    ? "E-STOP"
                       : n->teleop() ? "teleop"
                                     : "idle")
                    : "none");
    if (line == last_line) return;
    last_line = line;
    std::fprintf(stderr, terminal.active() ? "\r%-100s" : "%s\n", line);
  };

  const auto period = std::chrono::duration<double>(1.0 / a.rate_hz);
  auto next = Clock::now();
  bool quit = false;
  while (!quit && !stop) {
    // Keys until the next send.
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now()).count();
    pollfd pfd{STDIN_FILENO, POLLIN, 0};
    if (poll(&pfd, 1, static_cast<int>(std::max<long long>(0, left))) > 0) {
      char buf[64];
      const ssize_t n = read(STDIN_FILENO, buf, sizeof(buf));
      if (n <= 0 && !terminal.active()) quit = true;  // the end of a piped input
      for (ssize_t i = 0; i < n && !quit; ++i) {
        const auto action = keys.Press(buf[i]);
        if (action == navigator::TeleopKeys::Action::kQuit) quit = true;
        if (action == navigator::TeleopKeys::Action::kEstop) {
          send(ralc_msgs::CONTROL_ESTOP, NewCommandId());
          std::fprintf(stderr, "%se-stop sent: `ralc ctl estop --clear` releases it\n", terminal.active() ? "\n" : "");
        }
        if (action == navigator::TeleopKeys::Action::kMove && !in_control() &&
            Clock::now() - session_start > std::chrono::seconds(1)) {
          // Control was taken back (resume, pause, goto, e-stop) or refused: a key asks for it again.
          session = NewCommandId();
          session_start = Clock::now();
        }
      }
    }
    if (Clock::now() < next) continue;
    next += std::chrono::duration_cast<Clock::duration>(period);
    if (next < Clock::now()) next = Clock::now();
    send(ralc_msgs::CONTROL_TELEOP, session);
    show();
  }
  // Stop: a zero velocity a few times (the navigator also stops when the stream ends).
  keys.Press('s');
  for (int i = 0; i < 3; ++i) {
    send(ralc_msgs::CONTROL_TELEOP, session);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  op.Flush();
  const auto s = op.state();
  std::fprintf(
      stderr, "%sralc teleop: stopped%s\n", terminal.active() ? "\n" : "",
      s && s->control() == ralc_msgs::CONTROL_MODE_TELEOP ? "; the explorer stays paused (ralc ctl resume)" : "");
  return common::kExitOk;
}

}  // namespace

void AddCtlCommands(CLI::App& parent, int& exit_code) {
  static CtlArgs args;
  CLI::App* ctl = parent.add_subcommand("ctl", "Robot control: pause, resume, dock, goto, estop, status");
  ctl->require_subcommand(1);
  auto common_flags = [&exit_code](CLI::App* c) {
    c->add_option("--wait", args.wait_s, "seconds to wait for the stack and its acknowledgement")
        ->capture_default_str();
    c->add_option("--domain", args.domain, "DDS domain id (default: $RALC_DOMAIN_ID, else 0)");
    c->add_option("--profile", args.profile, "Fast DDS XML profile (default: localhost-only)");
    c->callback([&exit_code, c] {
      args.verb = c->get_name();
      exit_code = Guarded([] { return RunCtl(args); });
    });
  };
  common_flags(ctl->add_subcommand("pause", "Hold the exploration; the robot stops where it is"));
  common_flags(ctl->add_subcommand("resume", "Go on exploring (after pause, goto, dock, teleop or a cleared e-stop)"));
  CLI::App* dock = ctl->add_subcommand("dock", "Drive back to the dock (where the exploration began), then pause");
  dock->add_flag("--wait-done", args.wait_done, "wait until the robot is there (exit 1 if it fails)");
  dock->add_option("--timeout", args.timeout_s, "for --wait-done, seconds")->capture_default_str();
  common_flags(dock);
  CLI::App* go = ctl->add_subcommand("goto", "Drive to X Y [YAW] (map frame, metres, radians), then pause");
  go->add_option("xy", args.xy, "X Y [YAW]")->required()->expected(2, 3);
  go->add_flag("--wait-done", args.wait_done, "wait until the robot is there (exit 1 if it fails)");
  go->add_option("--timeout", args.timeout_s, "for --wait-done, seconds")->capture_default_str();
  common_flags(go);
  CLI::App* estop = ctl->add_subcommand("estop", "Emergency stop, latched until `ralc ctl estop --clear`");
  estop->add_flag("--clear", args.clear, "release the e-stop (the exploration stays paused: ralc ctl resume)");
  common_flags(estop);
  common_flags(ctl->add_subcommand("status", "Who drives (explorer's control mode) and the e-stop"));

  static TeleopArgs targs;
  CLI::App* teleop = parent.add_subcommand("teleop", "Drive the robot from the keyboard (pauses the exploration)");
  teleop->add_option("--speed", targs.speed, "forward speed, m/s")->capture_default_str();
  teleop->add_option("--turn", targs.turn, "turn rate, rad/s")->capture_default_str();
  teleop->add_option("--rate", targs.rate_hz, "commands per second")->capture_default_str();
  teleop->add_option("--wait", targs.wait_s, "seconds to wait for the stack")->capture_default_str();
  teleop->add_option("--domain", targs.domain, "DDS domain id (default: $RALC_DOMAIN_ID, else 0)");
  teleop->add_option("--profile", targs.profile, "Fast DDS XML profile (default: localhost-only)");
  teleop->callback([&exit_code] { exit_code = Guarded([] { return RunTeleop(targs); }); });
}

}  // namespace ralc::cli
