// `ralc bench dds`: round-trip latency between two processes through the typed wrapper
// (ralc::dds::Publisher/Subscriber) and through the raw Fast DDS API, measured in the same run with the same
// XML profile and QoS profile, for a small and a large payload. The peer process is this executable
// (`ralc bench dds-peer`), which echoes every ping as a pong.

#include <signal.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <iostream>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"
#include "components/common/core/process_info.h"
#include "components/common/core/signals.h"
#include "components/common/core/stats.h"
#include "components/common/dds/participant.h"
#include "components/common/dds/pubsub.h"
#include "components/launch/core/process.h"
#include "idl/ralc_msgs.h"

namespace fdds = eprosima::fastdds::dds;

namespace ralc::cli {
namespace {

using Payload = ralc_msgs::BenchPayload;
using Clock = std::chrono::steady_clock;
constexpr std::uint64_t kStopSeq = std::numeric_limits<std::uint64_t>::max();

// One side of the ping-pong: writes on `out_topic`, calls `on_message` for every sample on `in_topic`.
class Endpoint {
 public:
  virtual ~Endpoint() = default;
  virtual bool Write(const Payload& p) = 0;
  // True once the writer and the reader both matched the peer.
  virtual bool WaitMatched(std::chrono::milliseconds timeout) = 0;
};

using Handler = std::function<void(const Payload&)>;

// Through the ralc wrapper.
class TypedEndpoint : public Endpoint {
 public:
  TypedEndpoint(const std::string& name, int domain, const std::string& profile,
                const common::topics::TopicInfo& out_topic, const common::topics::TopicInfo& in_topic, Handler handler)
      : participant_(dds::ParticipantOptions{name, domain, profile}),
        pub_(participant_, out_topic),
        sub_(participant_, in_topic, std::move(handler)) {}
  bool Write(const Payload& p) override { return pub_.Write(p); }
  bool WaitMatched(std::chrono::milliseconds timeout) override {
    return pub_.WaitForMatched(1, timeout) && sub_.WaitForMatched(1, timeout);
  }

 private:
  dds::Participant participant_;
  dds::Publisher<Payload> pub_;
  dds::Subscriber<Payload> sub_;
};

// Straight on the Fast DDS DDS-layer API, as its examples do: same XML file, same profiles.
class RawEndpoint : public Endpoint, public fdds::DataReaderListener {
 public:
  RawEndpoint(const std::string& name, int domain, const std::string& profile,
              const common::topics::TopicInfo& out_topic, const common::topics::TopicInfo& in_topic, Handler handler)
      : handler_(std::move(handler)) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    dds::LoadProfiles(profile);  // the same XML file the typed side loads (loaded once per process)
    fdds::DomainParticipantQos qos;
    factory->get_participant_qos_from_profile(dds::kParticipantProfile, qos);
    qos.name(name);
    participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain), qos);
    if (participant_ == nullptr) throw std::runtime_error("raw: cannot create participant");
    fdds::TypeSupport type(new ralc_msgs::BenchPayloadPubSubType());
    type.register_type(participant_);
    fdds::Publisher* pub = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::Subscriber* sub = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::Topic* out =
        participant_->create_topic(std::string(out_topic.name), type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Topic* in =
        participant_->create_topic(std::string(in_topic.name), type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    writer_ = pub->create_datawriter_with_profile(out, std::string(out_topic.qos_profile), &writer_listener_);
    reader_ = sub->create_datareader_with_profile(in, std::string(in_topic.qos_profile), this);
    if (writer_ == nullptr || reader_ == nullptr) throw std::runtime_error("raw: cannot create writer/reader");
  }
  ~RawEndpoint() override {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  bool Write(const Payload& p) override { return writer_->write(const_cast<Payload*>(&p)); }
  bool WaitMatched(std::chrono::milliseconds timeout) override {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      fdds::PublicationMatchedStatus ps;
      fdds::SubscriptionMatchedStatus ss;
      writer_->get_publication_matched_status(ps);
      reader_->get_subscription_matched_status(ss);
      if (ps.current_count > 0 && ss.current_count > 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) handler_(sample_);
    }
  }

 private:
  Handler handler_;
  Payload sample_;
  fdds::DataWriterListener writer_listener_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

std::unique_ptr<Endpoint> MakeEndpoint(const std::string& mode, const std::string& name, int domain,
                                       const std::string& profile, const common::topics::TopicInfo& out,
                                       const common::topics::TopicInfo& in, Handler handler) {
  if (mode == "typed") return std::make_unique<TypedEndpoint>(name, domain, profile, out, in, std::move(handler));
  return std::make_unique<RawEndpoint>(name, domain, profile, out, in, std::move(handler));
}

struct PeerFlags {
  std::string mode = "typed";
  int domain = 0;
  std::string profile;
  double max_runtime_s = 300;
};

// The echo side: every ping goes back as a pong, until the stop ping, a signal or max runtime.
int RunPeer(const PeerFlags& flags) {
  std::atomic<bool> stop{false};
  common::SignalWatcher signals([&](const char*) { stop = true; });
  int rc = 0;
  try {
    std::atomic<Endpoint*> self{nullptr};  // set once constructed; earlier pings are dropped (and retried)
    std::atomic<bool> got_stop{false};
    auto ep = MakeEndpoint(flags.mode, "bench_peer", flags.domain, flags.profile, common::topics::kBenchPong,
                           common::topics::kBenchPing, [&](const Payload& p) {
                             if (p.seq() == kStopSeq) {
                               got_stop = true;
                               return;
                             }
                             if (Endpoint* e = self.load()) e->Write(p);
                           });
    self = ep.get();
    const auto deadline = Clock::now() + std::chrono::duration<double>(flags.max_runtime_s);
    while (!stop && !got_stop && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    self = nullptr;
    ep.reset();
  } catch (const std::exception& e) {
    std::cerr << "bench peer: " << e.what() << std::endl;
    rc = 1;
  }
  return rc;
}

struct BenchFlags {
  bool json = false;
  int samples_small = 2000;
  int samples_large = 300;
  int rounds = 2;
  std::size_t small_bytes = 100;
  std::size_t large_bytes = 1 << 20;
  int domain = -1;
  std::string profile;
};

// Waits for pongs; the pinger's side of the harness, identical for both modes.
class PongWaiter {
 public:
  void OnPong(const Payload& p) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_ = p.seq();
      size_ok_ = p.data().size() == expected_size_;
    }
    cv_.notify_one();
  }
  void Expect(std::size_t size) {
    std::lock_guard<std::mutex> lock(mutex_);
    expected_size_ = size;
  }
  // True when the pong for `seq` arrived within the timeout (and had the size sent).
  bool WaitFor(std::uint64_t seq, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return last_ == seq; }) && size_ok_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t last_ = kStopSeq;
  std::size_t expected_size_ = 0;
  bool size_ok_ = false;
};

struct Measurement {
  std::vector<double> rtt_us;
  int lost = 0;
};

// One mode, one size: start the peer, ping-pong `n` times after a warm-up, stop the peer.
Measurement MeasureOnce(const std::string& mode, std::size_t bytes, int n, int domain, const std::string& profile) {
  launch::SpawnSpec spec;
  spec.program = common::ExecutablePath();
  spec.args = {"bench", "dds-peer", "--mode", mode, "--domain", std::to_string(domain), "--profile", profile};
  launch::ChildProcess peer(spec);

  PongWaiter waiter;
  waiter.Expect(bytes);
  auto ep = MakeEndpoint(mode, "bench_pinger", domain, profile, common::topics::kBenchPing, common::topics::kBenchPong,
                         [&](const Payload& p) { waiter.OnPong(p); });
  if (!ep->WaitMatched(std::chrono::seconds(15))) throw std::runtime_error(mode + ": peer did not match in 15 s");

  Payload ping;
  ping.data(std::vector<std::uint8_t>(bytes, 0xA5));
  std::uint64_t seq = 0;
  Measurement m;
  const int warmup = std::max(20, n / 10);
  int consecutive_lost = 0;
  for (int i = 0; i < warmup + n;) {
    ping.seq(seq);
    const auto t0 = Clock::now();
    ping.send_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(t0.time_since_epoch()).count());
    ep->Write(ping);
    const bool ok = waiter.WaitFor(seq, std::chrono::milliseconds(i < warmup ? 200 : 2000));
    const auto t1 = Clock::now();
    ++seq;
    if (!ok) {
      // Early pings may be dropped while the peer's reader still discovers this writer: retry.
      if (i >= warmup) ++m.lost;
      if (++consecutive_lost > 50) throw std::runtime_error(mode + ": no pong for 50 pings in a row");
      continue;
    }
    consecutive_lost = 0;
    if (i >= warmup) m.rtt_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++i;
  }
  ping.seq(kStopSeq);
  ping.data({});
  ep->Write(ping);
  if (!peer.Wait(3.0)) {
    peer.Signal(SIGTERM);
    peer.Wait(3.0);
  }
  return m;
}

nlohmann::json SummaryJson(const common::SampleSummary& s, int lost) {
  return {{"n", s.count},    {"median_us", s.median}, {"p99_us", s.p99}, {"min_us", s.min},
          {"max_us", s.max}, {"mean_us", s.mean},     {"lost", lost}};
}

int RunBench(const BenchFlags& flags) {
  int domain = 0;
  std::string profile;
  try {
    domain = flags.domain >= 0 ? flags.domain : dds::DefaultDomainId();
    dds::ValidateDomainId(domain);
    profile = dds::ResolveProfileFile(flags.profile);
    dds::LoadProfiles(profile);
    if (flags.samples_small < 10 || flags.samples_large < 10)
      throw common::InputError("", "--samples", "must be >= 10");
    if (flags.rounds < 1) throw common::InputError("", "--rounds", "must be >= 1");
  } catch (const common::InputError& e) {
    std::cerr << "ralc bench dds: error: " << e.what() << std::endl;
    return common::kExitBadInput;
  }

  struct Case {
    const char* key;
    std::size_t bytes;
    int n;
  };
  const Case cases[] = {{"small", flags.small_bytes, flags.samples_small},
                        {"large", flags.large_bytes, flags.samples_large}};
  nlohmann::json result{{"profile", profile}, {"domain", domain}, {"rounds", flags.rounds}};
  std::printf("ralc bench dds: round trip between two processes, RELIABLE KEEP_LAST 1 (profile ralc.bench)\n");
  std::printf("profile %s, domain %d, %d round(s) per mode, modes interleaved\n\n", profile.c_str(), domain,
              flags.rounds);
  std::printf("%-8s %-6s %8s %12s %12s %12s %6s\n", "payload", "mode", "n", "median_us", "p99_us", "max_us", "lost");
  try {
    for (const auto& c : cases) {
      std::map<std::string, Measurement> all;
      for (int r = 0; r < flags.rounds; ++r) {
        // Alternate which mode goes first, so neither always runs on a warmer machine.
        const char* order[2] = {"typed", "raw"};
        if (r % 2 == 1) std::swap(order[0], order[1]);
        for (const char* mode : order) {
          Measurement m = MeasureOnce(mode, c.bytes, c.n / flags.rounds + 1, domain, profile);
          auto& acc = all[mode];
          acc.rtt_us.insert(acc.rtt_us.end(), m.rtt_us.begin(), m.rtt_us.end());
          acc.lost += m.lost;
        }
      }
      nlohmann::json entry{{"bytes", c.bytes}};
      for (const char* mode : {"typed", "raw"}) {
        const auto s = common::Summarize(all[mode].rtt_us);
        std::printf("%-8s %-6s %8zu %12.1f %12.1f %12.1f %6d\n",
                    c.bytes >= 1024 * 1024 ? (std::to_string(c.bytes >> 20) + "MiB").c_str()
                                           : (std::to_string(c.bytes) + "B").c_str(),
                    mode, s.count, s.median, s.p99, s.max, all[mode].lost);
        entry[mode] = SummaryJson(s, all[mode].lost);
      }
      const double ratio = entry["typed"]["median_us"].get<double>() / entry["raw"]["median_us"].get<double>();
      entry["ratio"] = ratio;
      result[c.key] = entry;
      result[std::string("ratio_") + c.key] = ratio;
    }
  } catch (const std::exception& e) {
    std::cerr << "ralc bench dds: " << e.what() << std::endl;
    return common::kExitFailure;
  }
  const double rs = result["ratio_small"], rl = result["ratio_large"];
  result["target"] = 1.2;
  result["target_met"] = rs <= 1.2 && rl <= 1.2;
  std::printf("\nratio (typed median / raw median): small %.3f, large %.3f (target <= 1.2: %s)\n", rs, rl,
              rs <= 1.2 && rl <= 1.2 ? "met" : "NOT met");
  if (flags.json) std::printf("%s\n", result.dump().c_str());
  std::fflush(stdout);
  return 0;
}

}  // namespace

void AddBenchDdsCommand(CLI::App& bench, int& exit_code) {
  auto flags = std::make_shared<BenchFlags>();
  auto* cmd = bench.add_subcommand("dds", "Round-trip latency: typed wrapper vs raw Fast DDS, ~100 B and 1 MiB");
  cmd->add_flag("--json", flags->json, "End with one JSON line (ratio_small, ratio_large, details)");
  cmd->add_option("--samples", flags->samples_small, "Round trips per mode for the small payload")
      ->capture_default_str();
  cmd->add_option("--large-samples", flags->samples_large, "Round trips per mode for the large payload")
      ->capture_default_str();
  cmd->add_option("--rounds", flags->rounds, "Interleaved rounds per mode")->capture_default_str();
  cmd->add_option("--small-bytes", flags->small_bytes, "Small payload size")->capture_default_str();
  cmd->add_option("--large-bytes", flags->large_bytes, "Large payload size")->capture_default_str();
  cmd->add_option("--domain", flags->domain, "DDS domain id (default $RALC_DOMAIN_ID, else 0)");
  cmd->add_option("--profile", flags->profile, "Fast DDS XML profile (default: localhost-only)");
  cmd->callback([flags, &exit_code] { exit_code = RunBench(*flags); });

  auto peer = std::make_shared<PeerFlags>();
  auto* p = bench.add_subcommand("dds-peer", "Echo side of `ralc bench dds` (started by it)");
  p->group("");  // hidden
  p->add_option("--mode", peer->mode)->check(CLI::IsMember({"typed", "raw"}));
  p->add_option("--domain", peer->domain);
  p->add_option("--profile", peer->profile)->required();
  p->add_option("--max-runtime", peer->max_runtime_s);
  p->callback([peer, &exit_code] { exit_code = RunPeer(*peer); });
}

}  // namespace ralc::cli
