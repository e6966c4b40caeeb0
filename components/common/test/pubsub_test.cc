#include "components/common/dds/pubsub.h"

#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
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
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (calls < 10 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  EXPECT_GE(calls.load(), 10);
  EXPECT_EQ(max_inside.load(), 1);
  // Once closed, nothing runs any more.
  strand->Close();
  const int before = calls;
  p1.Write(ralc_msgs::Imu());
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(calls.load(), before);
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
