#include "components/common/dds/pubsub.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <thread>

#include "components/common/core/errors.h"
#include "tests/support/harness.h"

namespace ralc::dds {
namespace {

using namespace std::chrono_literals;
using common::topics::TopicInfo;

std::string Profile() { return ResolveProfileFile(""); }

ParticipantOptions Options(const std::string& name, int offset = 0) {
  return ParticipantOptions{name, ralc::testing::TestDomain(offset), Profile()};
}

// Collects what a subscriber receives.
template <class T>
struct Inbox {
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<T> items;
  void Push(const T& t) {
    std::lock_guard<std::mutex> l(mutex);
    items.push_back(t);
    cv.notify_all();
  }
  bool WaitFor(std::size_t n, std::chrono::milliseconds timeout = 10s) {
    std::unique_lock<std::mutex> l(mutex);
    return cv.wait_for(l, timeout, [&] { return items.size() >= n; });
  }
};

ralc_msgs::PoseGraph MakeGraph(int n) {
  ralc_msgs::PoseGraph g;
  g.header().stamp_ns(123456789);
  g.header().frame_id("map");
  g.header().seq(7);
  for (int i = 0; i < n; ++i) {
    ralc_msgs::PoseGraphNode node;
    node.id(static_cast<std::uint64_t>(i));
    node.T_map_base().x(i * 0.5);
    node.T_map_base().yaw(-0.25 * i);
    node.covariance()[4] = 0.01 * i;
    node.is_anchor(i % 5 == 0);
    g.nodes().push_back(node);
    if (i > 0) {
      ralc_msgs::PoseGraphEdge e;
      e.from_id(static_cast<std::uint64_t>(i - 1));
      e.to_id(static_cast<std::uint64_t>(i));
      e.measurement().x(0.5);
      e.information()[8] = 100.0;
      e.kind(i % 10 == 0 ? ralc_msgs::EDGE_LOOP_CLOSURE : ralc_msgs::EDGE_ODOMETRY);
      g.edges().push_back(e);
    }
  }
  g.stats().node_count(static_cast<std::uint32_t>(n));
  g.stats().chi2(1.5);
  return g;
}

// Waits up to `timeout` for `count` to reach `n` (callbacks of another thread).
bool WaitForCount(const std::atomic<int>& count, int n, std::chrono::milliseconds timeout = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (count < n && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  return count >= n;
}

bool WaitForFlag(const std::atomic<bool>& flag, std::chrono::milliseconds timeout = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!flag && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  return flag;
}

// Runs `one` and `other` `n` times each on two threads that may deadlock: they cannot be joined then, so
// the process ends with the failure.
void WriteFromTwoThreads(int n, const std::function<void()>& one, const std::function<void()>& other) {
  std::atomic<int> finished{0};
  auto loop = [&](const std::function<void()>& f) {
    return std::thread([&, f] {
      for (int i = 0; i < n; ++i) f();
      ++finished;
    });
  };
  std::thread a = loop(one), b = loop(other);
  if (!WaitForCount(finished, 2, 30s)) {
    std::fprintf(stderr, "deadlock: %d of 2 writers finished within 30 s\n", finished.load());
    std::_Exit(1);
  }
  a.join();
  b.join();
}

TEST(Participant, ResolvesTheShippedLocalhostProfile) {
  const std::string p = ResolveProfileFile("");
  EXPECT_NE(p.find("localhost.xml"), std::string::npos);
  EXPECT_THROW(ResolveProfileFile("/nonexistent/profile.xml"), common::InputError);
}

TEST(Participant, MalformedAndIncompleteProfilesAreInputErrors) {
  ralc::testing::TempDir dir;
  const auto bad = dir.Write("bad.xml", "<dds><profiles><participant profile_name=\"x\"><rtps><oops/>");
  try {
    LoadProfiles(bad);
    FAIL() << "no error";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.xml"), std::string::npos) << e.what();
  }
  const auto other = dir.Write("other.xml",
                               "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\"><profiles>"
                               "<participant profile_name=\"not_ralc\"><rtps/></participant></profiles></dds>");
  try {
    LoadProfiles(other);
    FAIL() << "no error";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ralc_participant"), std::string::npos) << e.what();
  }
}

TEST(Participant, DomainIdsAreValidated) {
  EXPECT_NO_THROW(ValidateDomainId(0));
  EXPECT_NO_THROW(ValidateDomainId(232));
  EXPECT_THROW(ValidateDomainId(233), common::InputError);
  EXPECT_THROW(ValidateDomainId(-1), common::InputError);
  // Ports in Linux's ephemeral range (32768-60999) from domain 102 (7400 + 250 * 102 + 249 = 32899) to
  // 214 (60900): a warning, not an error.
  EXPECT_EQ(DomainIdWarning(0), "");
  EXPECT_EQ(DomainIdWarning(101), "");
  EXPECT_NE(DomainIdWarning(102).find("ephemeral"), std::string::npos);
  EXPECT_NE(DomainIdWarning(214).find("domains 0-101 are safe"), std::string::npos);
  EXPECT_EQ(DomainIdWarning(215), "");
}

TEST(PubSub, NestedMessageArrivesIntactBetweenParticipants) {
  Participant a(Options("a")), b(Options("b"));
  Inbox<ralc_msgs::PoseGraph> inbox;
  Subscriber<ralc_msgs::PoseGraph> sub(b, common::topics::kPoseGraph,
                                       [&](const ralc_msgs::PoseGraph& g) { inbox.Push(g); });
  Publisher<ralc_msgs::PoseGraph> pub(a, common::topics::kPoseGraph);
  ASSERT_TRUE(pub.WaitForMatched(1, 10s));
  ASSERT_TRUE(sub.WaitForMatched(1, 10s));
  const auto sent = MakeGraph(500);
  ASSERT_TRUE(pub.Write(sent));
  ASSERT_TRUE(inbox.WaitFor(1));
  EXPECT_TRUE(inbox.items[0] == sent);
  EXPECT_EQ(inbox.items[0].nodes().size(), 500u);
  EXPECT_EQ(inbox.items[0].edges()[9].kind(), ralc_msgs::EDGE_LOOP_CLOSURE);
}

TEST(PubSub, ASeqOffsetShiftsEveryHeaderSeqWrittenAndReported) {
  // A restarted component's messages number after its earlier run's (docs/faults.md).
  Participant a(Options("a", 2)), b(Options("b", 2));
  Inbox<ralc_msgs::PoseGraph> inbox;
  Subscriber<ralc_msgs::PoseGraph> sub(b, common::topics::kPoseGraph,
                                       [&](const ralc_msgs::PoseGraph& g) { inbox.Push(g); });
  Publisher<ralc_msgs::PoseGraph> pub(a, common::topics::kPoseGraph);
  std::vector<std::uint64_t> reported;
  pub.SetWriteHook([&](std::uint64_t seq) { reported.push_back(seq); });
  pub.SetSeqOffset(std::uint64_t{1} << 40);
  ASSERT_TRUE(pub.WaitForMatched(1, 10s));
  ASSERT_TRUE(sub.WaitForMatched(1, 10s));
  auto sent = MakeGraph(3);
  sent.header().seq(7);
  ASSERT_TRUE(pub.Write(sent));
  ASSERT_TRUE(inbox.WaitFor(1));
  EXPECT_EQ(inbox.items[0].header().seq(), (std::uint64_t{1} << 40) + 7);
  EXPECT_EQ(sent.header().seq(), 7u) << "the caller's message is left alone";
  EXPECT_EQ(reported, std::vector<std::uint64_t>{(std::uint64_t{1} << 40) + 7});
}

TEST(PubSub, LatchedTopicReachesALateJoiner) {
  Participant a(Options("a", 1)), b(Options("b", 1));
  Publisher<ralc_msgs::OccupancyGrid> pub(a, common::topics::kGlobalMap);
  ralc_msgs::OccupancyGrid first, last;
  first.width(1);
  last.width(2);
  last.data(std::vector<std::int8_t>(1000 * 1000, -1));  // a 1 MB map
  ASSERT_TRUE(pub.Write(first));
  ASSERT_TRUE(pub.Write(last));
  Inbox<ralc_msgs::OccupancyGrid> inbox;
  Subscriber<ralc_msgs::OccupancyGrid> sub(b, common::topics::kGlobalMap,
                                           [&](const ralc_msgs::OccupancyGrid& g) { inbox.Push(g); });
  ASSERT_TRUE(inbox.WaitFor(2));
  std::this_thread::sleep_for(100ms);
  // ralc.latched keeps the last 5 (so that lockstep loses nothing under load): a late joiner gets them,
  // in order, the newest last.
  ASSERT_EQ(inbox.items.size(), 2u);
  EXPECT_EQ(inbox.items[0].width(), 1u);
  EXPECT_EQ(inbox.items[1].width(), 2u);
  EXPECT_EQ(inbox.items[1].data().size(), 1000u * 1000u);
}

TEST(PubSub, TopicWithAnotherTypeIsRefused) {
  Participant a(Options("a", 2));
  EXPECT_THROW(Publisher<ralc_msgs::Imu>(a, common::topics::kDepth), std::logic_error);
  EXPECT_THROW(Subscriber<ralc_msgs::Imu>(a, common::topics::kDepth, [](const ralc_msgs::Imu&) {}), std::logic_error);
  // A topic declared with the right type works, and the same topic can have several endpoints.
  Publisher<ralc_msgs::DepthScan> p1(a, common::topics::kDepth);
  Publisher<ralc_msgs::DepthScan> p2(a, common::topics::kDepth);
  EXPECT_EQ(p1.topic_name(), "sensors/depth");
}

TEST(PubSub, MissingQosProfileIsAnInputError) {
  Participant a(Options("a", 2));
  constexpr TopicInfo kBad{"test/bad", "ralc_msgs::Imu", "ralc.no_such_profile", "-"};
  EXPECT_THROW(Publisher<ralc_msgs::Imu>(a, kBad), common::InputError);
  EXPECT_THROW(Subscriber<ralc_msgs::Imu>(a, kBad, [](const ralc_msgs::Imu&) {}), common::InputError);
}

TEST(PubSub, WaitForMatchedTimesOutWithoutPeer) {
  Participant a(Options("a", 3));
  Publisher<ralc_msgs::Imu> pub(a, common::topics::kImu);
  EXPECT_FALSE(pub.WaitForMatched(1, 50ms));
  EXPECT_EQ(pub.MatchedCount(), 0);
}

TEST(Strand, SerializesCallbacksOfSeveralSubscribers) {
  Participant a(Options("a", 4)), b(Options("b", 4));
  auto strand = std::make_shared<Strand>();
  std::atomic<int> inside{0}, max_inside{0}, calls{0};
  auto body = [&] {
    const int now = ++inside;
    max_inside = std::max(max_inside.load(), now);
    std::this_thread::sleep_for(1ms);
    --inside;
    ++calls;
  };
  Subscriber<ralc_msgs::Imu> s1(
      b, common::topics::kImu, [&](const ralc_msgs::Imu&) { body(); }, strand);
  Subscriber<ralc_msgs::WheelTicks> s2(
      b, common::topics::kWheel, [&](const ralc_msgs::WheelTicks&) { body(); }, strand);
  Publisher<ralc_msgs::Imu> p1(a, common::topics::kImu);
  Publisher<ralc_msgs::WheelTicks> p2(a, common::topics::kWheel);
  ASSERT_TRUE(p1.WaitForMatched(1, 10s) && p2.WaitForMatched(1, 10s));
  ASSERT_TRUE(s1.WaitForMatched(1, 10s) && s2.WaitForMatched(1, 10s));
  std::thread t1([&] {
    for (int i = 0; i < 40; ++i) p1.Write(ralc_msgs::Imu());
  });
  std::thread t2([&] {
    for (int i = 0; i < 40; ++i) p2.Write(ralc_msgs::WheelTicks());
  });
  t1.join();
  t2.join();
  EXPECT_TRUE(WaitForCount(calls, 10)) << calls.load();
  EXPECT_EQ(max_inside.load(), 1);
  // Once closed, nothing runs any more.
  strand->Close();
  const int before = calls;
  p1.Write(ralc_msgs::Imu());
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(calls.load(), before);
}

// A component that writes a topic it also reads (as `--composed` does): a write made under the strand is
// delivered to the reader on the writing thread (Fast DDS's intraprocess delivery, under the reader's
// mutex), while another thread's write of the same topic holds that mutex and calls the listener. With a
// listener that waited for the strand, the two threads waited for each other.
TEST(Strand, AWriteUnderTheStrandToItsOwnReaderCannotDeadlockWithAnotherWriter) {
  Participant a(Options("a", 4)), b(Options("b", 4));
  auto strand = std::make_shared<Strand>();
  std::atomic<int> calls{0};
  std::atomic<int> inside{0}, max_inside{0};
  std::atomic<bool> last{false};
  Subscriber<ralc_msgs::Imu> sub(
      b, common::topics::kImu,
      [&](const ralc_msgs::Imu& m) {
        const int now = ++inside;
        max_inside = std::max(max_inside.load(), now);
        ++calls;
        if (m.header().frame_id() == "last") last = true;
        --inside;
      },
      strand);
  Publisher<ralc_msgs::Imu> own(b, common::topics::kImu);      // the component's writer
  Publisher<ralc_msgs::Imu> foreign(a, common::topics::kImu);  // another node of the process
  ASSERT_TRUE(own.WaitForMatched(1, 10s) && foreign.WaitForMatched(1, 10s));
  ASSERT_TRUE(sub.WaitForMatched(2, 10s));
  WriteFromTwoThreads(
      2000, [&] { strand->Run([&] { own.Write(ralc_msgs::Imu()); }); },  // under the strand
      [&] { foreign.Write(ralc_msgs::Imu()); });                         // off it
  // The reader's KEEP_LAST history drops samples while its strand is held (under a loaded machine most
  // of them: 75 of 2000 once), but no notification is lost: the last sample written is delivered. And
  // callbacks never overlap.
  ralc_msgs::Imu marker;
  marker.header().frame_id("last");
  strand->Run([&] { own.Write(marker); });
  EXPECT_TRUE(WaitForFlag(last)) << calls.load() << " delivered, not the last";
  EXPECT_GT(calls.load(), 1);
  EXPECT_EQ(max_inside.load(), 1);
}

// Two composed nodes writing to each other, each under its own strand: each write takes the other's
// reader mutex on the writing thread.
TEST(Strand, TwoNodesWritingToEachOtherUnderTheirStrandsCannotDeadlock) {
  Participant a(Options("a", 4)), b(Options("b", 4));
  auto strand_a = std::make_shared<Strand>(), strand_b = std::make_shared<Strand>();
  std::atomic<int> calls_a{0}, calls_b{0};
  std::atomic<bool> last_a{false}, last_b{false};
  Subscriber<ralc_msgs::Imu> sub_a(
      a, common::topics::kImu,
      [&](const ralc_msgs::Imu& m) {
        ++calls_a;
        if (m.header().frame_id() == "last") last_a = true;
      },
      strand_a);
  Subscriber<ralc_msgs::WheelTicks> sub_b(
      b, common::topics::kWheel,
      [&](const ralc_msgs::WheelTicks& m) {
        ++calls_b;
        if (m.header().frame_id() == "last") last_b = true;
      },
      strand_b);
  Publisher<ralc_msgs::WheelTicks> a_to_b(a, common::topics::kWheel);
  Publisher<ralc_msgs::Imu> b_to_a(b, common::topics::kImu);
  ASSERT_TRUE(a_to_b.WaitForMatched(1, 10s) && b_to_a.WaitForMatched(1, 10s));
  ASSERT_TRUE(sub_a.WaitForMatched(1, 10s) && sub_b.WaitForMatched(1, 10s));
  WriteFromTwoThreads(
      2000, [&] { strand_a->Run([&] { a_to_b.Write(ralc_msgs::WheelTicks()); }); },
      [&] { strand_b->Run([&] { b_to_a.Write(ralc_msgs::Imu()); }); });
  // As above: samples may be dropped from the readers' histories, the last ones are delivered.
  ralc_msgs::WheelTicks to_b;
  to_b.header().frame_id("last");
  ralc_msgs::Imu to_a;
  to_a.header().frame_id("last");
  strand_a->Run([&] { a_to_b.Write(to_b); });
  strand_b->Run([&] { b_to_a.Write(to_a); });
  EXPECT_TRUE(WaitForFlag(last_a)) << calls_a.load() << " delivered to a, not the last";
  EXPECT_TRUE(WaitForFlag(last_b)) << calls_b.load() << " delivered to b, not the last";
}

// The strand's rules without DDS: Notify never waits, a notification made under the strand runs after the
// callback (not inside it), and a removed source never runs again.
TEST(Strand, NotifyQueuesWhileHeldAndARemovedSourceNeverRuns) {
  Strand s;
  std::atomic<int> drained{0};
  const Strand::SourceId id = s.AddSource([&] { ++drained; });
  s.Notify(id);  // strand free: drained now, on this thread
  EXPECT_EQ(drained.load(), 1);
  EXPECT_EQ(s.deferred_runs(), 0u);

  // From inside a callback: queued, run by the worker once the callback is over.
  s.Run([&] {
    s.Notify(id);
    EXPECT_EQ(drained.load(), 1);
  });
  for (int i = 0; i < 1000 && drained < 2; ++i) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(drained.load(), 2);
  EXPECT_EQ(s.deferred_runs(), 1u);

  // Held by another thread: Notify returns at once.
  std::mutex m;
  std::condition_variable cv;
  bool holding = false, release = false;
  std::thread holder([&] {
    s.Run([&] {
      std::unique_lock<std::mutex> l(m);
      holding = true;
      cv.notify_all();
      cv.wait(l, [&] { return release; });
    });
  });
  {
    std::unique_lock<std::mutex> l(m);
    cv.wait(l, [&] { return holding; });
  }
  s.Notify(id);
  EXPECT_EQ(drained.load(), 2);
  {
    std::lock_guard<std::mutex> l(m);
    release = true;
  }
  cv.notify_all();
  holder.join();
  for (int i = 0; i < 1000 && drained < 3; ++i) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(drained.load(), 3);

  // Queued, then removed before the strand is free: never runs. Unknown ids are ignored.
  s.Run([&] {
    s.Notify(id);
    s.RemoveSource(id);
  });
  s.Notify(id);
  s.Notify(12345);
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(drained.load(), 3);
}

TEST(Strand, ReportsExceptionsInsteadOfThrowingIntoFastDds) {
  std::string seen;
  Strand s([&](const std::string& what) { seen = what; });
  EXPECT_TRUE(s.Run([] { throw std::runtime_error("boom"); }));
  EXPECT_EQ(seen, "boom");
  s.Close();
  EXPECT_FALSE(s.Run([] {}));
}

}  // namespace
}  // namespace ralc::dds
