// `ralc doctor`: is this machine and domain fit to run ralc? The profile (loads, has every QoS profile,
// localhost-only or not), the domain id, discovery (who is there), shared memory (space, zombie files),
// the clock (the simulator's, and each host's wall clock against this one from the heartbeats' stamps),
// and type compatibility (every topic's type against topics.h and the project's IDL; every component's
// IDL hash and version against this build's). Each check prints ok / warn / FAIL; exit 1 on any FAIL.

#include <sys/statvfs.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "components/cli/commands.h"
#include "components/cli/project_types.h"
#include "components/common/core/errors.h"
#include "components/common/core/topics.h"
#include "components/common/dds/participant.h"
#include "components/common/dds/pubsub.h"
#include "components/launch/core/shm_janitor.h"
#include "components/monitor/core/idl_types.h"
#include "components/monitor/node/graph_watcher.h"
#include "idl/ralc_idl_text.h"
#include "idl/ralc_msgs.h"

namespace ralc::cli {
namespace {

struct DoctorArgs {
  int domain = -1;
  std::string profile;
  double wait_s = 3.0;
  bool json = false;
};

struct Finding {
  std::string area, level, what;  // level: ok, warn, fail
};

std::int64_t WallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The participants that should send a heartbeat and of which none was read. Not components, so never
// counted: the CLI's own tools, launchers, `ralc explore`.
template <class Beats>
int SilentParticipants(const std::vector<std::string>& participants, const Beats& beats) {
  std::set<std::string> named;
  for (const auto& [key, m] : beats) named.insert(m.name());
  return static_cast<int>(std::count_if(participants.begin(), participants.end(), [&](const std::string& p) {
    return named.count(p) == 0 && p.rfind("ralc_", 0) != 0 && p.rfind("launch_", 0) != 0 && p != "explore";
  }));
}

// The UDP interface whitelist of a profile, from its XML text (empty: every interface).
std::vector<std::string> Whitelist(const std::string& xml) {
  std::vector<std::string> out;
  static const std::regex address("<address>\\s*([^<\\s]+)\\s*</address>");
  const auto block_start = xml.find("<interfaceWhiteList>");
  if (block_start == std::string::npos) return out;
  const auto block_end = xml.find("</interfaceWhiteList>", block_start);
  const std::string block = xml.substr(block_start, block_end - block_start);
  for (std::sregex_iterator it(block.begin(), block.end(), address), end; it != end; ++it) out.push_back((*it)[1]);
  return out;
}

int RunDoctor(const DoctorArgs& a) {
  std::vector<Finding> f;
  auto add = [&](const std::string& area, const std::string& level, const std::string& what) {
    f.push_back({area, level, what});
  };
  const int domain = a.domain >= 0 ? a.domain : dds::DefaultDomainId();
  // Profile.
  std::string profile;
  try {
    profile = dds::ResolveProfileFile(a.profile);
    dds::LoadProfiles(profile);
    add("profile", "ok", profile + " loads");
    const auto missing = dds::MissingQosProfiles();
    if (missing.empty()) {
      add("profile", "ok", "every QoS profile of topics.h is defined");
    } else {
      std::string m;
      for (const auto& p : missing) m += (m.empty() ? "" : ", ") + p;
      add("profile", "fail", "missing QoS profiles: " + m);
    }
    std::ifstream in(profile);
    std::stringstream text;
    text << in.rdbuf();
    const auto wl = Whitelist(text.str());
    std::string list;
    for (const auto& w : wl) list += (list.empty() ? "" : ", ") + w;
    if (wl.size() == 1 && wl[0] == "127.0.0.1") {
      add("profile", "ok", "localhost-only (UDP on 127.0.0.1, plus shared memory)");
    } else if (wl.empty()) {
      add("profile", "warn", "no interface whitelist: discovery goes out on every interface");
    } else {
      add("profile", "ok", "UDP on " + list + " (a multi-host profile)");
    }
  } catch (const std::exception& e) {
    add("profile", "fail", e.what());
  }
  // Domain.
  try {
    dds::ValidateDomainId(domain);
    const std::string w = dds::DomainIdWarning(domain);
    add("domain", w.empty() ? "ok" : "warn", w.empty() ? "domain " + std::to_string(domain) : w);
  } catch (const std::exception& e) {
    add("domain", "fail", e.what());
  }
  // Shared memory.
  struct statvfs vfs {};
  if (statvfs("/dev/shm", &vfs) == 0) {
    const double free_mb = static_cast<double>(vfs.f_bavail) * vfs.f_frsize / 1e6;
    char buf[96];
    std::snprintf(buf, sizeof buf, "/dev/shm: %.0f MB free", free_mb);
    add("shm", free_mb < 64 ? "warn" : "ok", buf);
  } else {
    add("shm", "warn", "/dev/shm is missing: Fast DDS falls back to UDP only");
  }
  const auto zombies = launch::FindZombieShm(2.0);
  add("shm", zombies.empty() ? "ok" : "warn",
      zombies.empty()
          ? "no zombie Fast DDS files"
          : std::to_string(zombies.size()) +
                " zombie Fast DDS file(s) of dead processes (ralc launch removes them; or fastdds shm clean)");

  bool have_participant = false;
  std::vector<monitor::TopicSummary> topics;
  std::vector<std::string> participants;
  std::mutex mutex;
  std::map<std::string, ralc_msgs::ComponentStatus> beats;  // by name@host
  std::map<std::string, std::int64_t> received;
  std::optional<ralc_msgs::SimClock> sim_clock;
  if (f.empty() ||
      std::none_of(f.begin(), f.end(), [](const Finding& x) { return x.area == "profile" && x.level == "fail"; })) {
    try {
      monitor::GraphWatcher w("ralc_doctor", domain, profile);
      have_participant = true;
      dds::Subscriber<ralc_msgs::ComponentStatus> sub(w.participant(), common::topics::kStatus,
                                                      [&](const ralc_msgs::ComponentStatus& m) {
                                                        std::lock_guard<std::mutex> lock(mutex);
                                                        beats[m.name() + "@" + m.host()] = m;
                                                        received[m.name() + "@" + m.host()] = WallNs();
                                                      });
      dds::Subscriber<ralc_msgs::SimClock> clock_sub(w.participant(), common::topics::kSimClock,
                                                     [&](const ralc_msgs::SimClock& m) {
                                                       std::lock_guard<std::mutex> lock(mutex);
                                                       sim_clock = m;
                                                     });
      std::this_thread::sleep_for(std::chrono::duration<double>(std::max(a.wait_s, 1.5)));
      // A component's heartbeat can follow its discovery by seconds on a loaded machine: keep listening (up to
      // 5 s more) while a participant that should send one has not, so the verdict does not race discovery.
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      while (std::chrono::steady_clock::now() < give_up) {
        const auto ps = w.Participants();
        {
          std::lock_guard<std::mutex> lock(mutex);
          if (SilentParticipants(ps, beats) == 0) break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      topics = w.Topics();
      participants = w.Participants();
    } catch (const std::exception& e) {
      add("discovery", "fail", std::string("cannot create a participant: ") + e.what());
    }
  }
  if (have_participant) {
    add("discovery", participants.empty() ? "warn" : "ok",
        participants.empty()
            ? "nobody else on domain " + std::to_string(domain) + " (is a stack running?)"
            : std::to_string(participants.size()) + " participant(s), " + std::to_string(topics.size()) + " topic(s)");
    std::lock_guard<std::mutex> lock(mutex);
    // Clock.
    if (sim_clock) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "sim clock at %.1f s, real-time factor %.1f%s", sim_clock->sim_time_ns() * 1e-9,
                    sim_clock->real_time_factor(), sim_clock->lockstep() ? ", lockstep" : "");
      add("clock", "ok", buf);
    } else {
      add("clock", "ok", "no sim/clock on the domain (wall time)");
    }
    std::map<std::string, double> host_offset;
    for (const auto& [key, m] : beats) {
      const double off = 1e-9 * static_cast<double>(received[key] - m.header().stamp_ns());
      auto [it, inserted] = host_offset.try_emplace(m.host(), off);
      if (!inserted && std::abs(off) < std::abs(it->second)) it->second = off;
    }
    for (const auto& [host, off] : host_offset) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "host %s: wall clock %+.3f s from this one (heartbeat stamp to arrival)",
                    host.c_str(), -off);
      add("clock", std::abs(off) > 0.5 ? "warn" : "ok", buf);
    }
    // Types.
    const monitor::IdlRegistry& idl = ProjectTypes();
    int mismatched = 0, unknown = 0;
    for (const auto& t : topics) {
      std::set<std::string> types;
      for (const auto& e : t.writers) types.insert(e.type);
      for (const auto& e : t.readers) types.insert(e.type);
      const common::topics::TopicInfo* known = nullptr;
      for (const auto& k : common::topics::kAllTopics) {
        if (k.name == t.name) known = &k;
      }
      for (const auto& type : types) {
        if (known != nullptr && type != known->type) {
          ++mismatched;
          add("types", "fail", t.name + " carries " + type + " (this build: " + std::string(known->type) + ")");
        } else if (known == nullptr && idl.FindStruct(type) == nullptr) {
          ++unknown;
          add("types", "ok", t.name + " [" + type + "]: not a ralc topic (hz, bw and record work on it)");
        }
      }
    }
    if (mismatched == 0) add("types", "ok", "every ralc topic carries the type this build declares");
    const std::uint32_t mine = ralc_msgs::IdlHash();
    int same = 0;
    for (const auto& [key, m] : beats) {
      if (m.idl_hash() == mine) {
        ++same;
      } else {
        char buf[200];
        std::snprintf(buf, sizeof buf, "%s runs %s with IDL %08x, this build %08x: its messages may not decode",
                      key.c_str(), m.software_version().c_str(), m.idl_hash(), mine);
        add("types", "fail", buf);
      }
    }
    char buf[160];
    std::snprintf(buf, sizeof buf, "%d of %zu component(s) built from this IDL (%08x)", same, beats.size(), mine);
    add("types", same == static_cast<int>(beats.size()) ? "ok" : "fail", buf);
    // Participants that send no heartbeat this build can read: tools, or an older ralc.
    const int silent = SilentParticipants(participants, beats);
    if (silent > 0) {
      add("types", "warn",
          std::to_string(silent) +
              " participant(s) send no heartbeat this build can read (another program, or an older "
              "ralc whose ComponentStatus differs)");
    }
  }
  const bool failed = std::any_of(f.begin(), f.end(), [](const Finding& x) { return x.level == "fail"; });
  if (a.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& x : f) out.push_back({{"area", x.area}, {"level", x.level}, {"what", x.what}});
    std::printf("%s\n", nlohmann::json{{"ok", !failed}, {"findings", out}}.dump(2).c_str());
  } else {
    for (const auto& x : f) {
      std::printf("%-9s %-4s %s\n", x.area.c_str(), x.level == "fail" ? "FAIL" : x.level.c_str(), x.what.c_str());
    }
    std::printf("%s\n", failed ? "ralc doctor: problems found" : "ralc doctor: no problem found");
  }
  return failed ? common::kExitFailure : common::kExitOk;
}

}  // namespace

void AddDoctorCommand(CLI::App& parent, int& exit_code) {
  static DoctorArgs args;
  CLI::App* cmd = parent.add_subcommand(
      "doctor", "Check the profile, discovery, shared memory, clocks and type versions on a domain");
  cmd->add_option("--domain", args.domain, "DDS domain id (default: $RALC_DOMAIN_ID, else 0)");
  cmd->add_option("--profile", args.profile, "Fast DDS XML profile (default: localhost-only)");
  cmd->add_option("--wait", args.wait_s, "seconds of discovery")->capture_default_str();
  cmd->add_flag("--json", args.json, "findings as JSON");
  cmd->callback([&exit_code] { exit_code = RunDoctor(args); });
}

}  // namespace ralc::cli
