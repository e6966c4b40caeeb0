// `ralc record -o FILE.mcap [TOPICS]`, `ralc record info FILE` and `ralc play FILE`: MCAP recording and
// replay of raw DDS payloads (components/monitor/core/mcap.h). Recordings carry `omgidl` schemas (the
// project's IDL text) and `cdr` messages, so Foxglove and Lichtblick open them; replay republishes every
// payload byte for byte with its original spacing in time.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include "components/cli/commands.h"
#include "components/cli/guarded.h"
#include "components/common/core/errors.h"
#include "components/common/core/signals.h"
#include "components/common/dds/participant.h"
#include "components/monitor/core/mcap.h"
#include "components/monitor/node/graph_watcher.h"
#include "components/monitor/node/raw_endpoints.h"
#include "idl/ralc_idl_text.h"

namespace ralc::cli {
namespace {

using Clock = std::chrono::steady_clock;

// The project's IDL as one omgidl schema text: every file in dependency order, preprocessor lines dropped
// (an omgidl schema is one self-contained text; the modules reopen).
const std::string& ProjectIdlText() {
  static const std::string text = [] {
    std::string all;
    for (const auto& f : ralc_msgs::kIdlFiles) {
      all += "// " + std::string(f.name) + "\n";
      std::size_t start = 0;
      const std::string t(f.text);
      while (start < t.size()) {
        std::size_t end = t.find('\n', start);
        if (end == std::string::npos) end = t.size();
        const std::string line = t.substr(start, end - start);
        if (line.empty() || line[0] != '#') all += line + "\n";
        start = end + 1;
      }
    }
    return all;
  }();
  return text;
}

struct DomainArgs {
  int domain = -1;
  std::string profile;
};

int DomainOf(const DomainArgs& a) {
  const int d = a.domain >= 0 ? a.domain : dds::DefaultDomainId();
  dds::ValidateDomainId(d);
  return d;
}

struct RecordArgs {
  DomainArgs dds;
  std::string out;
  std::vector<std::string> topics;
  double duration_s = 0;
  std::uint64_t messages = 0;
  std::string compression = "none";
  std::size_t chunk_size = 4 * 1024 * 1024;
  bool quiet = false;
};

int RunRecord(const RecordArgs& a) {
  if (a.out.empty()) throw common::InputError("", "-o", "give the output file: ralc record -o FILE.mcap [TOPICS]");
  const int domain = DomainOf(a.dds);
  monitor::McapWriterOptions wo;
  wo.compression = a.compression == "none" ? "" : a.compression;
  wo.chunk_size = a.chunk_size;
  monitor::GraphWatcher watcher("ralc_record", domain, dds::ResolveProfileFile(a.dds.profile));
  monitor::McapWriter writer(a.out, wo);
  const std::set<std::string> wanted(a.topics.begin(), a.topics.end());

  std::mutex mutex;
  std::uint64_t total = 0;
  std::uint64_t bytes = 0;
  std::map<std::string, std::uint16_t> channel_of;
  std::map<std::uint16_t, std::uint32_t> sequence;
  std::vector<std::unique_ptr<monitor::RawSubscription>> subs;
  std::atomic<bool> stop{false};
  common::SignalWatcher signals([&](const char*) { stop = true; });
  const auto start = Clock::now();
  auto last_report = start;
  std::fprintf(stderr, "ralc record: %s on domain %d into %s (Ctrl-C stops)\n",
               wanted.empty() ? "every topic" : (std::to_string(wanted.size()) + " topic(s)").c_str(), domain,
               a.out.c_str());
  while (!stop) {
    // New topics as they are discovered.
    for (const auto& t : watcher.Topics()) {
      if (t.writers.empty() || channel_of.count(t.name) != 0) continue;
      if (!wanted.empty() && wanted.count(t.name) == 0) continue;
      const bool reliable = t.WritersReliable(), latched = t.WritersLatched();
      const std::string type = t.writers.front().type;
      std::uint16_t channel = 0;
      {
        std::lock_guard<std::mutex> lock(mutex);
        const bool ours = type.rfind("ralc_msgs::", 0) == 0;
        const std::uint16_t schema = ours ? writer.AddSchema(type, "omgidl", ProjectIdlText()) : 0;
        channel = writer.AddChannel(schema, t.name, "cdr",
                                    {{"dds_type", type},
                                     {"reliability", reliable ? "reliable" : "best_effort"},
                                     {"durability", latched ? "transient_local" : "volatile"}});
        channel_of[t.name] = channel;
      }
      subs.push_back(std::make_unique<monitor::RawSubscription>(
          watcher.participant(), monitor::RawSubscriptionOptions{t.name, type, reliable, 100, latched},
          [&, channel](const std::vector<unsigned char>& data, const monitor::RawSubscription::Stamps& s) {
            std::lock_guard<std::mutex> lock(mutex);
            if (a.messages > 0 && total >= a.messages) return;
            monitor::McapMessage m;
            m.channel_id = channel;
            m.sequence = sequence[channel]++;
            m.log_time_ns = static_cast<std::uint64_t>(s.received_wall_ns);
            m.publish_time_ns = static_cast<std::uint64_t>(std::max<std::int64_t>(0, s.source_ns));
            m.data = data;
            writer.Write(m);
            ++total;
            bytes += data.size();
          }));
      if (!a.quiet) std::fprintf(stderr, "ralc record: + %s [%s]\n", t.name.c_str(), type.c_str());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto now = Clock::now();
    std::uint64_t n = 0, b = 0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      n = total;
      b = bytes;
    }
    if (a.messages > 0 && n >= a.messages) break;
    if (a.duration_s > 0 && std::chrono::duration<double>(now - start).count() >= a.duration_s) break;
    if (!a.quiet && now - last_report >= std::chrono::seconds(2)) {
      last_report = now;
      std::fprintf(stderr, "ralc record: %zu topic(s), %llu messages, %.1f MB\n", subs.size(),
                   static_cast<unsigned long long>(n), b / 1e6);
    }
  }
  subs.clear();  // no callback after this
  std::lock_guard<std::mutex> lock(mutex);
  writer.Close();
  std::printf("wrote %s: %llu messages on %zu topic(s), %.1f MB of payloads, %.1f s\n", a.out.c_str(),
              static_cast<unsigned long long>(total), channel_of.size(), bytes / 1e6,
              std::chrono::duration<double>(Clock::now() - start).count());
  return total > 0 ? common::kExitOk : common::kExitFailure;
}

int RunInfo(const std::string& file) {
  try {
    const monitor::McapReader r(file);
    const auto& s = r.summary();
    const double span = s.message_count > 0 ? 1e-9 * static_cast<double>(s.end_time_ns - s.start_time_ns) : 0.0;
    std::printf("file:        %s (%.2f MB), library '%s', profile '%s'\n", file.c_str(), s.file_bytes / 1e6,
                s.library.c_str(), s.profile.c_str());
    std::printf(
        "structure:   ok (magic, header, %u chunk(s) with CRCs and message indexes, data end, summary, "
        "summary offsets, footer)\n",
        s.chunk_count);
    std::string compression;
    for (const auto& [c, n] : s.compression_chunks) {
      compression +=
          (compression.empty() ? "" : ", ") + (c.empty() ? std::string("none") : c) + " " + std::to_string(n);
    }
    std::printf("duration:    %.3f s, %llu messages, chunks: %s\n", span,
                static_cast<unsigned long long>(s.message_count), compression.empty() ? "-" : compression.c_str());
    std::map<std::uint16_t, std::string> schema_name;
    for (const auto& sc : s.schemas) schema_name[sc.id] = sc.name + " (" + sc.encoding + ")";
    std::printf("channels:    %zu\n", s.channels.size());
    for (const auto& ch : s.channels) {
      const auto it = s.channel_message_counts.find(ch.id);
      const std::uint64_t n = it == s.channel_message_counts.end() ? 0 : it->second;
      std::printf("  %-40s %-44s %8llu msgs %9.2f Hz\n", ch.topic.c_str(),
                  ch.schema_id == 0 ? "(no schema)" : schema_name[ch.schema_id].c_str(),
                  static_cast<unsigned long long>(n), span > 0 && n > 1 ? (n - 1) / span : 0.0);
    }
    return common::kExitOk;
  } catch (const monitor::McapError& e) {
    std::printf("BAD %s: %s\n", file.c_str(), e.what());
    return common::kExitFailure;
  }
}

struct PlayArgs {
  DomainArgs dds;
  std::string file;
  double rate = 1.0;
  bool loop = false;
  std::vector<std::string> topics;
  double wait_s = 1.0;
};

int RunPlay(const PlayArgs& a) {
  if (a.rate <= 0) throw common::InputError("", "--rate", "must be > 0");
  const int domain = DomainOf(a.dds);
  const monitor::McapReader r(a.file);
  const auto& s = r.summary();
  const std::set<std::string> wanted(a.topics.begin(), a.topics.end());
  std::map<std::uint16_t, std::string> schema_name;
  for (const auto& sc : s.schemas) schema_name[sc.id] = sc.name;
  dds::ParticipantOptions po{"ralc_play", domain, dds::ResolveProfileFile(a.dds.profile)};
  po.identity = "admin";  // with DDS Security ($RALC_SECURITY_DIR): it writes any topic
  dds::Participant participant(po);
  std::map<std::uint16_t, std::unique_ptr<monitor::RawPublication>> pubs;
  for (const auto& ch : s.channels) {
    if (!wanted.empty() && wanted.count(ch.topic) == 0) continue;
    const auto meta = [&](const std::string& k) {
      const auto it = ch.metadata.find(k);
      return it == ch.metadata.end() ? std::string() : it->second;
    };
    std::string type = meta("dds_type");
    if (type.empty()) type = schema_name[ch.schema_id];
    if (type.empty()) {
      std::fprintf(stderr, "ralc play: skipping %s: no type recorded\n", ch.topic.c_str());
      continue;
    }
    pubs[ch.id] = std::make_unique<monitor::RawPublication>(
        participant, monitor::RawPublicationOptions{ch.topic, type, meta("reliability") != "best_effort",
                                                    meta("durability") == "transient_local", 100});
  }
  if (pubs.empty()) throw common::InputError(a.file, "", "no channel to play (check --topics)");
  std::vector<const monitor::McapMessage*> order;
  for (const auto& m : r.messages()) {
    if (pubs.count(m.channel_id) != 0) order.push_back(&m);
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const auto* x, const auto* y) { return x->log_time_ns < y->log_time_ns; });
  std::atomic<bool> stop{false};
  common::SignalWatcher signals([&](const char*) { stop = true; });
  std::fprintf(stderr, "ralc play: %zu messages on %zu topic(s) from %s at %.2fx on domain %d\n", order.size(),
               pubs.size(), a.file.c_str(), a.rate, domain);
  // Discovery first, so that subscribers already running are matched before the first message.
  std::this_thread::sleep_for(std::chrono::duration<double>(a.wait_s));
  std::uint64_t played = 0, failed = 0;
  do {
    const auto start = Clock::now();
    const std::uint64_t t0 = order.empty() ? 0 : order.front()->log_time_ns;
    for (const auto* m : order) {
      if (stop) break;
      const auto at = start + std::chrono::nanoseconds(static_cast<std::int64_t>((m->log_time_ns - t0) / a.rate));
      while (!stop && Clock::now() < at) {
        std::this_thread::sleep_until(std::min(at, Clock::now() + std::chrono::milliseconds(100)));
      }
      if (stop) break;
      if (pubs[m->channel_id]->Write(m->data)) {
        ++played;
      } else {
        ++failed;
      }
    }
  } while (a.loop && !stop);
  // Let reliable samples reach their readers before the writers go.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::printf("played %llu messages (%llu failed)\n", static_cast<unsigned long long>(played),
              static_cast<unsigned long long>(failed));
  return failed == 0 ? common::kExitOk : common::kExitFailure;
}

}  // namespace

void AddRecordCommands(CLI::App& parent, int& exit_code) {
  static RecordArgs rec;
  static std::string info_file;
  CLI::App* cmd =
      parent.add_subcommand("record", "Record topics into an MCAP file (raw CDR, omgidl schemas); info FILE");
  cmd->add_option("-o,--output", rec.out, "the MCAP file to write");
  cmd->add_option("topics", rec.topics, "topics to record (default: every topic, also those that appear later)");
  cmd->add_option("--duration", rec.duration_s, "stop after this many seconds (0: at Ctrl-C)");
  cmd->add_option("-n,--messages", rec.messages, "stop after this many messages in all (0: at Ctrl-C)");
  cmd->add_option("--compression", rec.compression, "chunk compression")
      ->check(CLI::IsMember({"none", "zstd"}))
      ->capture_default_str();
  cmd->add_option("--chunk-size", rec.chunk_size, "bytes of records per chunk")->capture_default_str();
  cmd->add_flag("-q,--quiet", rec.quiet, "no progress lines");
  cmd->add_option("--domain", rec.dds.domain, "DDS domain id (default: $RALC_DOMAIN_ID, else 0)");
  cmd->add_option("--profile", rec.dds.profile, "Fast DDS XML profile (default: localhost-only)");
  CLI::App* info = cmd->add_subcommand("info", "Summarise an MCAP file and check its structure (exit 1 when bad)");
  info->add_option("file", info_file, "MCAP file")->required();
  info->callback([&exit_code] { exit_code = RunInfo(info_file); });
  cmd->callback([&exit_code, info] {
    if (info->parsed()) return;
    exit_code = Guarded([] { return RunRecord(rec); });
  });

  static PlayArgs play;
  CLI::App* p = parent.add_subcommand("play", "Republish an MCAP recording on DDS with its original timing");
  p->add_option("file", play.file, "MCAP file (recorded by ralc record)")->required();
  p->add_option("--rate", play.rate, "playback speed factor")->capture_default_str();
  p->add_flag("--loop", play.loop, "start again at the end");
  p->add_option("--topics", play.topics, "only these topics")->delimiter(',');
  p->add_option("--wait", play.wait_s, "seconds of discovery before the first message")->capture_default_str();
  p->add_option("--domain", play.dds.domain, "DDS domain id (default: $RALC_DOMAIN_ID, else 0)");
  p->add_option("--profile", play.dds.profile, "Fast DDS XML profile (default: localhost-only)");
  p->callback([&exit_code] { exit_code = Guarded([] { return RunPlay(play); }); });
}

}  // namespace ralc::cli
