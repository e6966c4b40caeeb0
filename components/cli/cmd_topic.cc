// `ralc topic list|info|echo|hz|bw` and `ralc node list`: what runs on a domain, like `ros2 topic` / `ros2 node`.
// Topics and types come from discovery (monitor::GraphWatcher); hz and bw read raw serialized payloads
// (monitor::RawSubscription), so a 1 MB map costs a copy, never a deserialization; echo decodes those
// payloads with the project's IDL read at run time (monitor::IdlRegistry). Nodes come from the
// components' heartbeats on system/status.

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <tuple>

#include "components/cli/commands.h"
#include "components/cli/guarded.h"
#include "components/cli/project_types.h"
#include "components/common/core/errors.h"
#include "components/common/core/signals.h"
#include "components/common/core/topics.h"
#include "components/common/dds/participant.h"
#include "components/common/dds/pubsub.h"
#include "components/monitor/core/idl_types.h"
#include "components/monitor/core/node_table.h"
#include "components/monitor/core/rate_meter.h"
#include "components/monitor/node/graph_watcher.h"
#include "components/monitor/node/raw_endpoints.h"
#include "idl/ralc_idl_text.h"
#include "idl/ralc_msgs.h"

namespace ralc::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct DomainFlags {
  int domain = -1;
  std::string profile;
  double wait_s = 2.0;
};

// With DDS Security ($RALC_SECURITY_DIR) a tool authenticates with every participant before it hears
// anything from it: a secured two_rooms stack listed 4 of its 9 processes after 2 s, 8 after 3 s, all
// after 4 s. Without an explicit --wait, the discovery windows of list/info are stretched to 5 s then.
void StretchWaitForSecurity(const CLI::App* cmd, DomainFlags* f) {
  constexpr double kSecuredWaitS = 5.0;
  if (cmd->count("--wait") == 0 && !dds::ResolveSecurityDir("").empty()) f->wait_s = std::max(f->wait_s, kSecuredWaitS);
}

void AddDomainFlags(CLI::App* cmd, DomainFlags* f) {
  cmd->add_option("--domain", f->domain, "DDS domain id (default: $RALC_DOMAIN_ID, else 0)");
  cmd->add_option("--profile", f->profile, "Fast DDS XML profile (default: $RALC_DDS_PROFILE, else localhost-only)");
}

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

std::unique_ptr<monitor::GraphWatcher> Watch(const DomainFlags& f, const std::string& tool) {
  const int domain = f.domain >= 0 ? f.domain : dds::DefaultDomainId();
  dds::ValidateDomainId(domain);
  return std::make_unique<monitor::GraphWatcher>(tool, domain, dds::ResolveProfileFile(f.profile));
}

// The QoS profile and rate topics.h documents for a ralc topic ("" for a foreign one).
const common::topics::TopicInfo* Known(const std::string& name) {
  for (const auto& t : common::topics::kAllTopics) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

// Waits up to `wait_s` for a writer of `topic`; nullopt (and a message naming what is there) when none.
std::optional<monitor::TopicSummary> WaitForWriter(monitor::GraphWatcher& w, const std::string& topic, double wait_s,
                                                   int domain) {
  const auto until = Clock::now() + std::chrono::duration<double>(wait_s);
  while (true) {
    for (const auto& t : w.Topics()) {
      if (t.name == topic && !t.writers.empty()) return t;
    }
    if (Clock::now() >= until) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::fprintf(stderr, "ralc: error: no publisher of '%s' on domain %d within %.1f s", topic.c_str(), domain, wait_s);
  const auto topics = w.Topics();
  if (topics.empty()) {
    std::fprintf(stderr, " (nothing discovered: is a stack running on this domain and profile?)\n");
  } else {
    std::fprintf(stderr, "; topics seen: %zu (ralc topic list)\n", topics.size());
  }
  return std::nullopt;
}

// The topics after `wait_s` of discovery, and then once nothing changed for 0.5 s (at most 3 s more):
// under load, endpoints keep arriving after their participants.
std::vector<monitor::TopicSummary> SettledTopics(const monitor::GraphWatcher& w, double wait_s) {
  std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
  auto key = [](const std::vector<monitor::TopicSummary>& ts) {
    std::vector<std::tuple<std::string, std::size_t, std::size_t>> k;
    for (const auto& t : ts) k.emplace_back(t.name, t.writers.size(), t.readers.size());
    return k;
  };
  auto topics = w.Topics();
  const auto give_up = Clock::now() + std::chrono::seconds(3);
  while (Clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    auto now = w.Topics();
    const bool same = key(now) == key(topics);
    topics = std::move(now);
    if (same) break;
  }
  return topics;
}

int RunList(const DomainFlags& f, bool types, bool verbose, bool json) {
  auto w = Watch(f, "ralc_topic_list");
  const auto topics = SettledTopics(*w, f.wait_s);
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& t : topics) {
      out.push_back(
          {{"name", t.name}, {"type", t.type}, {"publishers", t.writers.size()}, {"subscribers", t.readers.size()}});
    }
    std::printf("%s\n", out.dump(2).c_str());
    return common::kExitOk;
  }
  for (const auto& t : topics) {
    std::printf("%s", t.name.c_str());
    if (types || verbose) std::printf(" [%s]", t.type.c_str());
    if (verbose) std::printf(" %zu publisher(s), %zu subscriber(s)", t.writers.size(), t.readers.size());
    std::printf("\n");
  }
  if (topics.empty()) {
    std::fprintf(stderr, "ralc topic list: nothing discovered on domain %d within %.1f s\n",
                 f.domain >= 0 ? f.domain : dds::DefaultDomainId(), f.wait_s);
  }
  return common::kExitOk;
}

int RunInfo(const DomainFlags& f, const std::string& topic, bool verbose) {
  auto w = Watch(f, "ralc_topic_info");
  for (const auto& t : SettledTopics(*w, f.wait_s)) {
    if (t.name != topic) continue;
    std::printf("Topic: %s\nType: %s\n", t.name.c_str(), t.type.c_str());
    if (const auto* k = Known(topic)) {
      std::printf("QoS profile: %s (deploy/profiles), nominal rate: %s\n", std::string(k->qos_profile).c_str(),
                  std::string(k->rate).c_str());
    }
    auto list = [&](const char* what, const std::vector<monitor::EndpointInfo>& es) {
      std::printf("%s count: %zu\n", what, es.size());
      for (const auto& e : es) {
        std::printf("  %s: %s, %s", e.participant.c_str(), e.reliable ? "reliable" : "best_effort",
                    e.durability.c_str());
        if (e.type != t.type) std::printf(", type %s", e.type.c_str());
        if (verbose) std::printf(", guid %s", e.guid.c_str());
        std::printf("\n");
      }
    };
    list("Publisher", t.writers);
    list("Subscription", t.readers);
    return common::kExitOk;
  }
  std::fprintf(stderr, "ralc: error: topic '%s' not found on domain %d within %.1f s\n", topic.c_str(),
               f.domain >= 0 ? f.domain : dds::DefaultDomainId(), f.wait_s);
  return common::kExitFailure;
}

std::string Bytes(double b) {
  char buf[32];
  if (b >= 1e6) {
    std::snprintf(buf, sizeof buf, "%.2f MB", b / 1e6);
  } else if (b >= 1e3) {
    std::snprintf(buf, sizeof buf, "%.2f KB", b / 1e3);
  } else {
    std::snprintf(buf, sizeof buf, "%.0f B", b);
  }
  return buf;
}

// hz and bw: one line per second of what the window holds; `duration_s` > 0 stops then, as does
// `messages` > 0 once that many arrived, or Ctrl-C. Exit 1 when nothing arrived.
int RunRate(const DomainFlags& f, const std::string& topic, std::size_t window, double duration_s,
            std::uint64_t messages, bool bandwidth, bool json) {
  const int domain = f.domain >= 0 ? f.domain : dds::DefaultDomainId();
  auto w = Watch(f, bandwidth ? "ralc_topic_bw" : "ralc_topic_hz");
  const auto t = WaitForWriter(*w, topic, f.wait_s, domain);
  if (!t) return common::kExitFailure;
  const bool reliable = t->WritersReliable();
  std::mutex mutex;
  monitor::RateMeter meter(window);
  monitor::RawSubscription sub(
      w->participant(), monitor::RawSubscriptionOptions{topic, t->writers.front().type, reliable, 20},
      [&](const std::vector<unsigned char>& bytes, const monitor::RawSubscription::Stamps& stamps) {
        std::lock_guard<std::mutex> lock(mutex);
        meter.Add(stamps.received_steady_ns, bytes.size());
      });
  std::atomic<bool> stop{false};
  common::SignalWatcher signals([&](const char*) { stop = true; });
  const auto start = Clock::now();
  auto last_print = start;
  std::optional<monitor::RateStats> last;
  while (!stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const auto now = Clock::now();
    std::uint64_t total = 0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      total = meter.total();
      last = meter.Stats();
    }
    const bool done = (duration_s > 0 && std::chrono::duration<double>(now - start).count() >= duration_s) ||
                      (messages > 0 && total >= messages);
    if (now - last_print >= std::chrono::seconds(1) || done) {
      last_print = now;
      if (!last) {
        if (!json)
          std::printf("waiting for messages on %s (%lu so far)\n", topic.c_str(), static_cast<unsigned long>(total));
      } else if (json) {
        std::printf("%s\n", nlohmann::json({{"topic", topic},
                                            {"rate_hz", last->rate_hz},
                                            {"period_min_s", last->period_min_s},
                                            {"period_max_s", last->period_max_s},
                                            {"period_std_s", last->period_std_s},
                                            {"bytes_per_s", last->bytes_per_s},
                                            {"mean_bytes", last->mean_bytes},
                                            {"window", last->messages},
                                            {"messages", last->total_messages}})
                                .dump()
                                .c_str());
      } else if (bandwidth) {
        std::printf("%s/s from %zu messages\n    mean: %s min: %s max: %s\n", Bytes(last->bytes_per_s).c_str(),
                    last->messages, Bytes(last->mean_bytes).c_str(),
                    Bytes(static_cast<double>(last->min_bytes)).c_str(),
                    Bytes(static_cast<double>(last->max_bytes)).c_str());
      } else {
        std::printf("average rate: %.3f\n    min: %.3fs max: %.3fs std dev: %.5fs window: %zu\n", last->rate_hz,
                    last->period_min_s, last->period_max_s, last->period_std_s, last->messages);
      }
      std::fflush(stdout);
    }
    if (done) break;
  }
  return last ? common::kExitOk : common::kExitFailure;
}

void EmitYaml(const nlohmann::ordered_json& j, YAML::Emitter& out) {
  if (j.is_object()) {
    out << YAML::BeginMap;
    for (const auto& [k, v] : j.items()) {
      out << YAML::Key << k << YAML::Value;
      EmitYaml(v, out);
    }
    out << YAML::EndMap;
  } else if (j.is_array()) {
    // Arrays of numbers on one line, as ros2 topic echo prints them.
    bool flat = true;
    for (const auto& v : j) flat = flat && !v.is_structured();
    out << (flat ? YAML::Flow : YAML::Block) << YAML::BeginSeq;
    for (const auto& v : j) EmitYaml(v, out);
    out << YAML::EndSeq;
  } else if (j.is_string()) {
    out << YAML::DoubleQuoted << j.get<std::string>();
  } else if (j.is_boolean()) {
    out << (j.get<bool>() ? "true" : "false");
  } else if (j.is_number_unsigned()) {
    out << j.get<std::uint64_t>();
  } else if (j.is_number_integer()) {
    out << j.get<std::int64_t>();
  } else if (j.is_number_float()) {
    out << j.dump();  // shortest round-trip form, as JSON prints it
  } else {
    out << YAML::Null;
  }
}

struct EchoFlags {
  bool once = false;
  std::uint64_t messages = 0;
  std::string field;
  bool json = false;
  bool full_length = false;
  double duration_s = 0;
};

int RunEcho(const DomainFlags& f, const std::string& topic, const EchoFlags& e) {
  const int domain = f.domain >= 0 ? f.domain : dds::DefaultDomainId();
  auto w = Watch(f, "ralc_topic_echo");
  const auto t = WaitForWriter(*w, topic, f.wait_s, domain);
  if (!t) return common::kExitFailure;
  const std::string type = t->writers.front().type;
  const monitor::IdlRegistry& types = ProjectTypes();
  if (types.FindStruct(type) == nullptr) {
    std::fprintf(stderr,
                 "ralc: error: '%s' carries %s, which is not one of the project's types (idl/): echo decodes "
                 "those only; hz and bw work on any topic\n",
                 topic.c_str(), type.c_str());
    return common::kExitFailure;
  }
  const bool reliable = t->WritersReliable(), latched = t->WritersLatched();
  const std::uint64_t wanted = e.once ? 1 : e.messages;
  monitor::DecodeOptions decode;
  decode.max_sequence = e.full_length ? 0 : 128;
  std::mutex mutex;
  std::condition_variable cv;
  std::uint64_t printed = 0, failed = 0;
  std::atomic<bool> stop{false};
  monitor::RawSubscription sub(w->participant(), monitor::RawSubscriptionOptions{topic, type, reliable, 20, latched},
                               [&](const std::vector<unsigned char>& bytes, const monitor::RawSubscription::Stamps&) {
                                 std::lock_guard<std::mutex> lock(mutex);
                                 if (wanted > 0 && printed >= wanted) return;
                                 try {
                                   nlohmann::ordered_json j = types.Decode(type, bytes.data(), bytes.size(), decode);
                                   if (!e.field.empty()) j = monitor::SelectField(j, e.field);
                                   if (e.json) {
                                     std::printf("%s\n", j.dump().c_str());
                                   } else {
                                     YAML::Emitter out;
                                     EmitYaml(j, out);
                                     std::printf("%s\n---\n", out.c_str());
                                   }
                                   std::fflush(stdout);
                                   ++printed;
                                 } catch (const monitor::IdlError& err) {
                                   std::fprintf(stderr, "ralc topic echo: %s\n", err.what());
                                   ++failed;
                                   if (!e.field.empty())
                                     stop = true;  // a wrong --field fails every message the same way
                                 }
                                 cv.notify_all();
                               });
  common::SignalWatcher signals([&](const char*) {
    stop = true;
    cv.notify_all();
  });
  const auto until =
      e.duration_s > 0 ? Clock::now() + std::chrono::duration<double>(e.duration_s) : Clock::time_point::max();
  std::unique_lock<std::mutex> lock(mutex);
  while (!stop && !(wanted > 0 && printed >= wanted) && Clock::now() < until) {
    cv.wait_for(lock, std::chrono::milliseconds(100));
  }
  if (failed > 0 && printed == 0) return common::kExitFailure;
  return printed > 0 || wanted == 0 ? common::kExitOk : common::kExitFailure;
}

std::string StateName(ralc_msgs::ComponentState s) {
  switch (s) {
    case ralc_msgs::COMPONENT_STARTING: return "starting";
    case ralc_msgs::COMPONENT_ACTIVE: return "active";
    case ralc_msgs::COMPONENT_STOPPING: return "stopping";
    case ralc_msgs::COMPONENT_STOPPED: return "stopped";
  }
  return "?";
}

std::string SeverityName(ralc_msgs::Severity s) {
  switch (s) {
    case ralc_msgs::SEVERITY_OK: return "ok";
    case ralc_msgs::SEVERITY_WARN: return "warn";
    case ralc_msgs::SEVERITY_ERROR: return "error";
    case ralc_msgs::SEVERITY_FATAL: return "fatal";
  }
  return "?";
}

int RunNodeList(const DomainFlags& f, bool json) {
  const int domain = f.domain >= 0 ? f.domain : dds::DefaultDomainId();
  dds::ValidateDomainId(domain);
  // A participant that also watches discovery: it knows how many heartbeat writers exist before their
  // first heartbeat arrives.
  monitor::GraphWatcher watcher("ralc_node_list", domain, dds::ResolveProfileFile(f.profile));
  std::mutex mutex;
  monitor::NodeTable table;
  dds::Subscriber<ralc_msgs::ComponentStatus> sub(watcher.participant(), common::topics::kStatus,
                                                  [&](const ralc_msgs::ComponentStatus& m) {
                                                    monitor::HeartbeatSample h;
                                                    h.name = m.name();
                                                    h.host = m.host();
                                                    h.pid = m.pid();
                                                    h.state = StateName(m.state());
                                                    h.severity = SeverityName(m.severity());
                                                    h.message = m.message();
                                                    h.uptime_s = m.uptime_s();
                                                    h.rejected = m.rejected_messages();
                                                    h.last_rejected = m.last_rejected();
                                                    h.received_ns = NowNs();
                                                    std::lock_guard<std::mutex> lock(mutex);
                                                    table.Add(h);
                                                  });
  // Heartbeats come once a second (the newest is kept for late joiners): listen at least 1.5 s, then on
  // (up to 5 s more) while a discovered or matched heartbeat writer has not been heard from yet: discovery
  // under load is slow.
  const double listen_s = std::max(f.wait_s, 1.5);
  std::this_thread::sleep_for(std::chrono::duration<double>(listen_s));
  std::vector<monitor::NodeRow> rows;
  const auto give_up = Clock::now() + std::chrono::seconds(5);
  while (true) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      rows = table.Rows(NowNs());
    }
    std::size_t writers = static_cast<std::size_t>(sub.MatchedCount());
    for (const auto& t : watcher.Topics()) {
      if (t.name == common::topics::kStatus.name) writers = std::max(writers, t.writers.size());
    }
    if (rows.size() >= writers || Clock::now() >= give_up) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& r : rows) {
      out.push_back({{"name", r.last.name},
                     {"host", r.last.host},
                     {"pid", r.last.pid},
                     {"state", r.last.state},
                     {"severity", r.last.severity},
                     {"message", r.last.message},
                     {"uptime_s", r.last.uptime_s},
                     {"restarts", r.restarts},
                     {"rejected", r.last.rejected},
                     {"last_rejected", r.last.last_rejected},
                     {"silent", r.silent}});
    }
    std::printf("%s\n", out.dump(2).c_str());
    return common::kExitOk;
  }
  if (rows.empty()) {
    std::fprintf(stderr, "ralc node list: no heartbeat on domain %d within %.1f s\n", domain, listen_s);
    return common::kExitOk;
  }
  std::printf("%-20s %-16s %8s %-9s %-8s %10s %8s %8s  %s\n", "NAME", "HOST", "PID", "STATE", "SEVERITY", "UPTIME",
              "RESTARTS", "REJECTED", "MESSAGE");
  for (const auto& r : rows) {
    std::printf("%-20s %-16s %8u %-9s %-8s %9.0fs %8d %8llu  %s%s%s\n", r.last.name.c_str(), r.last.host.c_str(),
                r.last.pid, r.last.state.c_str(), r.last.severity.c_str(), r.last.uptime_s, r.restarts,
                static_cast<unsigned long long>(r.last.rejected), r.silent ? "(silent) " : "", r.last.message.c_str(),
                r.last.rejected > 0 ? (" (last refused: " + r.last.last_rejected + ")").c_str() : "");
  }
  return common::kExitOk;
}

}  // namespace

void AddTopicCommand(CLI::App& parent, int& exit_code) {
  CLI::App* cmd = parent.add_subcommand("topic", "Topics on a domain: list, info, echo, hz, bw");
  cmd->require_subcommand(1);

  static DomainFlags list_flags, info_flags, rate_flags;
  rate_flags.wait_s = 5.0;  // a wait for the first publisher: returns as soon as one is there
  static bool types = false, verbose = false, json = false, info_verbose = false, rate_json = false;
  static std::string info_topic, rate_topic;
  static std::size_t window = 100;
  static double duration_s = 0;
  static std::uint64_t messages = 0;

  CLI::App* list = cmd->add_subcommand("list", "Every topic another participant writes or reads");
  AddDomainFlags(list, &list_flags);
  list->add_option("--wait", list_flags.wait_s, "seconds of discovery before answering")->capture_default_str();
  list->add_flag("-t,--show-types", types, "with each topic's type");
  list->add_flag("-v,--verbose", verbose, "with types and endpoint counts");
  list->add_flag("--json", json, "as JSON");
  list->callback([&exit_code, list] {
    StretchWaitForSecurity(list, &list_flags);
    exit_code = Guarded([] { return RunList(list_flags, types, verbose, json); });
  });

  CLI::App* info = cmd->add_subcommand("info", "A topic's type, QoS and endpoints");
  AddDomainFlags(info, &info_flags);
  info->add_option("topic", info_topic, "topic name")->required();
  info->add_option("--wait", info_flags.wait_s, "seconds of discovery before answering")->capture_default_str();
  info->add_flag("-v,--verbose", info_verbose, "with endpoint GUIDs");
  info->callback([&exit_code, info] {
    StretchWaitForSecurity(info, &info_flags);
    exit_code = Guarded([] { return RunInfo(info_flags, info_topic, info_verbose); });
  });

  static DomainFlags echo_flags;
  echo_flags.wait_s = 5.0;  // a wait for the first publisher: returns as soon as one is there
  static EchoFlags echo;
  static std::string echo_topic;
  CLI::App* ec =
      cmd->add_subcommand("echo", "Print a topic's messages as YAML or JSON (decoded with the project's IDL)");
  AddDomainFlags(ec, &echo_flags);
  ec->add_option("topic", echo_topic, "topic name")->required();
  ec->add_flag("--once", echo.once, "print one message and exit");
  ec->add_option("-n,--messages", echo.messages, "print this many messages and exit (0: until Ctrl-C)");
  ec->add_option("--field", echo.field, "print only this field: a dotted path (header.stamp_ns, nodes.0.pose)");
  ec->add_flag("--json", echo.json, "one JSON object per line instead of YAML documents");
  ec->add_flag("--full-length", echo.full_length, "print sequences of every length (else over 128: a summary)");
  ec->add_option("--duration", echo.duration_s, "stop after this many seconds (0: no limit)");
  ec->add_option("--wait", echo_flags.wait_s, "seconds to wait for a publisher")->capture_default_str();
  ec->callback([&exit_code] { exit_code = Guarded([] { return RunEcho(echo_flags, echo_topic, echo); }); });

  for (const bool bw : {false, true}) {
    CLI::App* rate = cmd->add_subcommand(bw ? "bw" : "hz", bw ? "Bandwidth of a topic (raw payload bytes)"
                                                              : "Message rate of a topic (raw payloads, no decoding)");
    AddDomainFlags(rate, &rate_flags);
    rate->add_option("topic", rate_topic, "topic name")->required();
    rate->add_option("--window", window, "the newest N messages count")
        ->capture_default_str()
        ->check(CLI::Range(2, 1000000));
    rate->add_option("--wait", rate_flags.wait_s, "seconds to wait for a publisher")->capture_default_str();
    rate->add_option("--duration", duration_s, "stop after this many seconds (0: at Ctrl-C)");
    rate->add_option("-n,--messages", messages, "stop after this many messages (0: at Ctrl-C)");
    rate->add_flag("--json", rate_json, "one JSON object per line");
    rate->callback([&exit_code, bw] {
      exit_code =
          Guarded([bw] { return RunRate(rate_flags, rate_topic, window, duration_s, messages, bw, rate_json); });
    });
  }
}

void AddNodeCommand(CLI::App& parent, int& exit_code) {
  CLI::App* cmd = parent.add_subcommand("node", "Components on a domain, from their heartbeats");
  cmd->require_subcommand(1);
  static DomainFlags flags;
  static bool json = false;
  CLI::App* list = cmd->add_subcommand(
      "list", "Name, host, pid, state, severity, uptime, restarts and refused samples of each component");
  AddDomainFlags(list, &flags);
  list->add_option("--wait", flags.wait_s, "seconds to listen (at least 1.5: heartbeats are 1 Hz)")
      ->capture_default_str();
  list->add_flag("--json", json, "as JSON");
  list->callback([&exit_code, list] {
    StretchWaitForSecurity(list, &flags);
    exit_code = Guarded([] { return RunNodeList(flags, json); });
  });
}

}  // namespace ralc::cli
