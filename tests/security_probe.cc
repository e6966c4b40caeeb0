// security_test's outsider, as a process of its own: joins a domain, reads every ralc topic and writes
// every one (hostile but well-formed samples, an e-stop among them) for a while, and reports what it got.
// Usage: security_probe DOMAIN SECONDS write|nowrite [SECURITY_DIR IDENTITY] (nowrite: create the writers,
// write nothing: a test of permissions with an identity the stack trusts). Without SECURITY_DIR it has no credentials
// (and ignores $RALC_SECURITY_DIR); with one it takes IDENTITY of it (another CA's, or the stack's own
// with too few permissions). UDP only (no shared-memory state left behind). Prints one JSON object:
// received samples and topics (not counting its own), the most readers any of its writers matched and writers any of
// its readers matched (of other participants: its readers match its own writers), and the endpoints DDS refused to
// create.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "components/cli/project_types.h"
#include "components/common/core/logging.h"
#include "components/common/core/topics.h"
#include "components/common/dds/participant.h"
#include "components/monitor/node/raw_endpoints.h"

int main(int argc, char** argv) {
  using namespace ralc;
  if ((argc != 4 && argc != 6) || (std::string(argv[3]) != "write" && std::string(argv[3]) != "nowrite")) {
    std::fprintf(stderr, "usage: security_probe DOMAIN SECONDS write|nowrite [SECURITY_DIR IDENTITY]\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const double seconds = std::atof(argv[2]);
  const bool write = std::string(argv[3]) == "write";
  common::SetUpToolLogging("security_probe", spdlog::level::warn);  // to stderr: stdout is the report
  if (argc == 4) unsetenv("RALC_SECURITY_DIR");
  ralc::dds::ParticipantOptions po;
  po.name = "outsider", po.domain = domain, po.profile_file = ralc::dds::ResolveProfileFile("");
  po.shared_memory = false;
  if (argc == 6) po.security_dir = argv[4], po.identity = argv[5];
  nlohmann::json report;
  try {
    ralc::dds::Participant outsider(po);
    const monitor::IdlRegistry& types = cli::ProjectTypes();
    std::mutex mutex;
    std::set<std::string> received_topics;
    std::atomic<long> received{0};
    std::vector<std::unique_ptr<monitor::RawSubscription>> subs;
    std::vector<std::pair<std::string, std::unique_ptr<monitor::RawPublication>>> pubs;
    std::vector<std::string> refused_read, refused_write;
    for (const auto& t : common::topics::kAllTopics) {
      const std::string topic(t.name), type(t.type);
      const bool latched = t.qos_profile == common::topics::kQosLatched || t.qos_profile == common::topics::kQosStatus;
      try {
        monitor::RawSubscriptionOptions o;
        o.topic = topic, o.type = type;
        o.reliable = latched;  // best effort matches every writer; latched state read as it is kept
        o.transient_local = latched;
        subs.push_back(std::make_unique<monitor::RawSubscription>(
            outsider, o, [&, topic](const std::vector<unsigned char>&, const monitor::RawSubscription::Stamps& stamps) {
              if (stamps.own_participant) return;  // its own writers
              ++received;
              std::lock_guard<std::mutex> lock(mutex);
              received_topics.insert(topic);
            }));
      } catch (const std::exception&) {
        refused_read.push_back(topic);
      }
      try {
        monitor::RawPublicationOptions o;
        o.topic = topic, o.type = type, o.transient_local = latched;
        pubs.emplace_back(type, std::make_unique<monitor::RawPublication>(outsider, o));
      } catch (const std::exception&) {
        refused_write.push_back(topic);
      }
    }
    monitor::GarbageOptions g;
    g.max_sequence = 8;
    g.max_bytes = 4096;
    std::uint64_t seed = 1;
    long sent = 0;
    int writers_matched = 0, readers_matched = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      for (auto& [type, pub] : pubs) {
        if (write) {
          const std::string bytes = types.Garbage(type, seed++, g);
          pub->Write(std::vector<unsigned char>(bytes.begin(), bytes.end()));
          ++sent;
        }
        readers_matched = std::max(readers_matched, pub->matched_elsewhere());
      }
      for (const auto& s : subs) writers_matched = std::max(writers_matched, s->matched_elsewhere());
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    // The readers go first: a reader's deletion waits for its callback, which takes `mutex`.
    subs.clear();
    pubs.clear();
    std::lock_guard<std::mutex> lock(mutex);
    report = {{"identity", argc == 6 ? argv[5] : "(none)"},
              {"sent", sent},
              {"received", received.load()},
              {"received_topics", std::vector<std::string>(received_topics.begin(), received_topics.end())},
              {"max_readers_matched_by_a_writer", readers_matched},
              {"max_writers_matched_by_a_reader", writers_matched},
              {"refused_read", refused_read},
              {"refused_write", refused_write}};
  } catch (const std::exception& e) {
    report = {{"identity", argc == 6 ? argv[5] : "(none)"}, {"error", e.what()}};
  }
  std::printf("%s\n", report.dump().c_str());
  return 0;
}
