// bad_data_test's stranger, as a process of its own (its shared-memory ports go with it): publishes
// garbage on every ralc topic of a domain for a while. Usage: bad_data_publisher DOMAIN SECONDS SEED.
// Well-formed samples of each topic's type filled with hostile values (IdlRegistry::Garbage), and every
// fifth round bytes that do not even deserialize. Prints "sent N" at the end.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "components/cli/project_types.h"
#include "components/common/core/topics.h"
#include "components/common/dds/participant.h"
#include "components/monitor/node/raw_endpoints.h"

int main(int argc, char** argv) {
  using namespace ralc;
  if (argc != 4) {
    std::fprintf(stderr, "usage: bad_data_publisher DOMAIN SECONDS SEED\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const double seconds = std::atof(argv[2]);
  std::uint64_t seed = std::strtoull(argv[3], nullptr, 10);
  ralc::dds::Participant stranger(ralc::dds::ParticipantOptions{"stranger", domain, ralc::dds::ResolveProfileFile("")});
  const monitor::IdlRegistry& types = cli::ProjectTypes();
  std::vector<std::pair<std::string, std::unique_ptr<monitor::RawPublication>>> pubs;
  for (const auto& t : common::topics::kAllTopics) {
    monitor::RawPublicationOptions o;
    o.topic = std::string(t.name);
    o.type = std::string(t.type);
    // Latched and status topics are read transient-local: a volatile writer would match no reader.
    o.transient_local = t.qos_profile == common::topics::kQosLatched || t.qos_profile == common::topics::kQosStatus;
    pubs.emplace_back(o.type, std::make_unique<monitor::RawPublication>(stranger, o));
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));  // discovery
  monitor::GarbageOptions g;
  g.max_sequence = 16;
  g.max_bytes = 32 * 1024;
  std::mt19937_64 rng(seed);
  std::uint64_t sent = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (int round = 0; std::chrono::steady_clock::now() < end; ++round) {
    for (auto& [type, pub] : pubs) {
      std::string bytes = types.Garbage(type, seed++, g);
      if (round % 5 == 4) {  // not even the type's shape: random bytes after the encapsulation header
        bytes.resize(4 + rng() % 64);
        for (std::size_t k = 4; k < bytes.size(); ++k) bytes[k] = static_cast<char>(rng());
      }
      pub->Write(std::vector<unsigned char>(bytes.begin(), bytes.end()));
      ++sent;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  std::printf("sent %llu\n", static_cast<unsigned long long>(sent));
  return 0;
}
