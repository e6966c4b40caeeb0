#include "components/launch/core/stack.h"

#include <algorithm>
#include <filesystem>
#include <set>

namespace ralc::launch {

using common::InputError;
using common::config::Range;
using common::config::Violation;
namespace fs = std::filesystem;

const common::config::Schema<RestartPolicy>& RestartPolicy::Schema() {
  static const auto schema =
      common::config::Schema<RestartPolicy>()
          .Choice("policy", &RestartPolicy::policy, "when to restart the process",
                  {"never", "on-failure", "on-abnormal", "always"})
          .Field("delay_s", &RestartPolicy::delay_s, "wait before restarting", Range<double>{0.0, 3600.0})
          .Field("max_retries", &RestartPolicy::max_retries, "restarts before giving up", Range<int>{0, 1000000});
  return schema;
}

namespace {
std::optional<Violation> CheckName(const std::string& key, const std::string& name, const std::string& what) {
  if (name.empty()) return Violation{key, "missing (every " + what + " needs a name)"};
  for (const char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) {
      return Violation{key, "'" + name + "' may only contain letters, digits, '_' and '-'"};
    }
  }
  return std::nullopt;
}

std::string HostList(const std::vector<HostSpec>& hosts) {
  std::string out;
  for (const auto& h : hosts) out += (out.empty() ? "" : ", ") + h.name;
  return out;
}
}  // namespace

const common::config::Schema<HostSpec>& HostSpec::Schema() {
  static const auto schema = common::config::Schema<HostSpec>()
                                 .Field("name", &HostSpec::name, "host name, as given to `ralc launch --host`")
                                 .Field("description", &HostSpec::description, "what runs there")
                                 .Field("profile", &HostSpec::profile, "Fast DDS XML profile of this host's processes")
                                 .Check([](const HostSpec& h) -> std::optional<Violation> {
                                   if (h.name == "all")
                                     return Violation{"name", "'all' is reserved (`--host all` runs every host here)"};
                                   return CheckName("name", h.name, "host");
                                 });
  return schema;
}

const common::config::Schema<ProcessSpec>& ProcessSpec::Schema() {
  static const auto schema =
      common::config::Schema<ProcessSpec>()
          .Field("name", &ProcessSpec::name, "unique name; prefixes the process output")
          .Field("host", &ProcessSpec::host, "the host it runs on (multi-host stacks)")
          .Field("component", &ProcessSpec::component, "ralc component to run (build/bin/ralc_<component>)")
          .Field("executable", &ProcessSpec::executable, "or any program")
          .Field("config", &ProcessSpec::config, "component YAML configuration")
          .Field("args", &ProcessSpec::args, "extra command-line arguments")
          .StringMap("env", &ProcessSpec::env, "extra environment variables")
          .Field("required", &ProcessSpec::required, "failing for good fails the launch")
          .Choice("ready", &ProcessSpec::ready, "when the next process may start", {"auto", "heartbeat", "started"})
          .Field("ready_timeout_s", &ProcessSpec::ready_timeout_s, "time allowed to become ready",
                 Range<double>{0.1, 3600.0})
          .Field("heartbeat_timeout_s", &ProcessSpec::heartbeat_timeout_s,
                 "restart a ready component silent this long (0: never)", Range<double>{0.0, 3600.0})
          .Field("stop_timeout_s", &ProcessSpec::stop_timeout_s, "SIGKILL this long after SIGTERM",
                 Range<double>{0.0, 600.0})
          .Field("shutdown_on_exit", &ProcessSpec::shutdown_on_exit, "the launch ends when this process ends")
          .Nested("restart", &ProcessSpec::restart, RestartPolicy::Schema(), "restart policy")
          .Check([](const ProcessSpec& p) -> std::optional<Violation> {
            if (auto bad = CheckName("name", p.name, "process")) return bad;
            if (p.component.empty() == p.executable.empty()) {
              return Violation{"component", "give exactly one of 'component' and 'executable'"};
            }
            if (!p.config.empty() && p.executable.size() > 0) {
              return Violation{"config", "only components take a config file"};
            }
            return std::nullopt;
          });
  return schema;
}

const common::config::Schema<StackSpec>& StackSpec::Schema() {
  static const auto schema =
      common::config::Schema<StackSpec>()
          .Field("name", &StackSpec::name, "stack name")
          .Field("description", &StackSpec::description, "what the stack does")
          .Field("domain", &StackSpec::domain, "DDS domain id (-1: --domain, $RALC_DOMAIN_ID or 0)",
                 Range<int>{-1, 232})
          .Field("profile", &StackSpec::profile, "Fast DDS XML profile file")
          .ObjectList("hosts", &StackSpec::hosts, HostSpec::Schema(), "hosts of a multi-host stack")
          .ObjectList("processes", &StackSpec::processes, ProcessSpec::Schema(), "processes, in start order")
          .Check([](const StackSpec& s) -> std::optional<Violation> {
            if (s.processes.empty()) return Violation{"processes", "a stack needs at least one process"};
            std::set<std::string> names;
            for (std::size_t i = 0; i < s.processes.size(); ++i) {
              if (!names.insert(s.processes[i].name).second) {
                return Violation{"processes", "duplicate process name '" + s.processes[i].name + "'"};
              }
            }
            std::set<std::string> hosts;
            for (const auto& h : s.hosts) {
              if (!hosts.insert(h.name).second) return Violation{"hosts", "duplicate host name '" + h.name + "'"};
            }
            for (std::size_t i = 0; i < s.processes.size(); ++i) {
              const auto& p = s.processes[i];
              const std::string key = "processes[" + std::to_string(i) + "].host";
              if (s.hosts.empty() && !p.host.empty()) {
                return Violation{key, "'" + p.host + "': the stack declares no hosts (add a 'hosts' list)"};
              }
              if (!s.hosts.empty() && p.host.empty()) {
                return Violation{key, "missing: process '" + p.name +
                                          "' of a multi-host stack names its host (one of " + HostList(s.hosts) + ")"};
              }
              if (!p.host.empty() && hosts.count(p.host) == 0) {
                return Violation{key, "unknown host '" + p.host + "' (hosts: " + HostList(s.hosts) + ")"};
              }
            }
            return std::nullopt;
          });
  return schema;
}

StackSpec LoadStack(const std::string& path) {
  StackSpec stack = StackSpec::Schema().Load(common::config::LoadYamlFile(path), path);
  stack.file = path;
  stack.base_dir = fs::absolute(path).parent_path().lexically_normal().string();
  if (stack.name.empty()) stack.name = fs::path(path).stem().string();
  auto resolve = [&](const std::string& p) { return (fs::path(stack.base_dir) / p).lexically_normal().string(); };
  if (!stack.profile.empty()) {
    stack.profile = resolve(stack.profile);
    if (!fs::is_regular_file(stack.profile)) throw InputError(path, "profile", "file not found: " + stack.profile);
  }
  for (std::size_t i = 0; i < stack.hosts.size(); ++i) {
    auto& h = stack.hosts[i];
    if (h.profile.empty()) continue;
    h.profile = resolve(h.profile);
    if (!fs::is_regular_file(h.profile)) {
      throw InputError(path, "hosts[" + std::to_string(i) + "].profile", "file not found: " + h.profile);
    }
  }
  for (std::size_t i = 0; i < stack.processes.size(); ++i) {
    auto& p = stack.processes[i];
    const std::string key = "processes[" + std::to_string(i) + "]";
    if (!p.config.empty()) {
      p.config = resolve(p.config);
      if (!fs::is_regular_file(p.config)) throw InputError(path, key + ".config", "file not found: " + p.config);
    }
    if (!p.executable.empty() && p.executable.find('/') != std::string::npos) {
      p.executable = resolve(p.executable);
      if (!fs::is_regular_file(p.executable)) {
        throw InputError(path, key + ".executable", "file not found: " + p.executable);
      }
    }
  }
  return stack;
}

StackSpec SelectHost(const StackSpec& stack, const std::string& host) {
  if (stack.hosts.empty()) {
    if (host.empty() || host == "all") return stack;
    throw InputError(stack.file, "hosts", "--host " + host + ": this stack declares no hosts (it runs on one host)");
  }
  if (host.empty()) {
    throw InputError(stack.file, "hosts",
                     "this stack runs on several hosts (" + HostList(stack.hosts) +
                         "): choose this machine's with --host NAME, or --host all to run every process here");
  }
  if (host == "all") return stack;
  const auto it =
      std::find_if(stack.hosts.begin(), stack.hosts.end(), [&](const HostSpec& h) { return h.name == host; });
  if (it == stack.hosts.end()) {
    throw InputError(stack.file, "hosts", "--host " + host + ": no such host (hosts: " + HostList(stack.hosts) + ")");
  }
  StackSpec out = stack;
  out.processes.clear();
  for (const auto& p : stack.processes) (p.host == host ? out.processes : out.remote).push_back(p);
  if (!it->profile.empty()) out.profile = it->profile;
  if (out.processes.empty()) {
    throw InputError(stack.file, "hosts", "--host " + host + ": no process of this stack runs there");
  }
  return out;
}

}  // namespace ralc::launch
