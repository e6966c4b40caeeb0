// The run-time IDL reader against what Fast DDS's generated types really serialize.

#include "components/monitor/core/idl_types.h"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "idl/ralc_idl_text.h"
#include "idl/ralc_type_support.h"

namespace ralc::monitor {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

IdlRegistry ProjectTypes() {
  IdlRegistry r;
  for (const auto& f : ralc_msgs::kIdlFiles) r.Parse(std::string(f.name), std::string(f.text));
  return r;
}

template <class T>
std::vector<unsigned char> Serialize(T& msg) {
  typename ralc_msgs::TypeSupport<T>::PubSubType type;
  SerializedPayload_t p(type.getSerializedSizeProvider(&msg)());
  EXPECT_TRUE(type.serialize(&msg, &p));
  return {p.data, p.data + p.length};
}

template <class T>
nlohmann::json RoundTrip(T& msg, const DecodeOptions& options = {}) {
  const auto bytes = Serialize(msg);
  return ProjectTypes().Decode(ralc_msgs::TypeSupport<T>::kName, bytes.data(), bytes.size(), options);
}

TEST(IdlTypes, EveryProjectTypeIsRead) {
  const IdlRegistry r = ProjectTypes();
  for (const char* name : {"ralc_msgs::Header", "ralc_msgs::OccupancyGrid", "ralc_msgs::Keyframe",
                           "ralc_msgs::PoseGraph", "ralc_msgs::ComponentStatus", "ralc_msgs::SnapshotReply",
                           "ralc_msgs::ExplorationState", "ralc_msgs::BenchPayload"}) {
    EXPECT_NE(r.FindStruct(name), nullptr) << name;
  }
  ASSERT_NE(r.FindEnum("ralc_msgs::EdgeKind"), nullptr);
  EXPECT_EQ(r.FindEnum("ralc_msgs::EdgeKind")->values.at(1), "EDGE_LOOP_CLOSURE");
  EXPECT_GE(r.StructNames().size(), 40u);
}

TEST(IdlTypes, DecodesStringsAlignmentAndEnums) {
  ralc_msgs::ComponentStatus s;
  s.header().stamp_ns(-123456789012345);
  s.header().frame_id("map");
  s.header().seq(7);
  s.name("vio");
  s.host("robot-1");
  s.pid(4242);
  s.state(ralc_msgs::COMPONENT_ACTIVE);
  s.severity(ralc_msgs::SEVERITY_WARN);
  s.message("gyro bias high");
  s.uptime_s(12.5);  // a double after strings and enums: aligned to 8
  const auto j = RoundTrip(s);
  EXPECT_EQ(j["header"]["stamp_ns"], -123456789012345);
  EXPECT_EQ(j["header"]["frame_id"], "map");
  EXPECT_EQ(j["header"]["seq"], 7u);
  EXPECT_EQ(j["name"], "vio");
  EXPECT_EQ(j["host"], "robot-1");
  EXPECT_EQ(j["pid"], 4242u);
  EXPECT_EQ(j["state"], "COMPONENT_ACTIVE");
  EXPECT_EQ(j["severity"], "SEVERITY_WARN");
  EXPECT_EQ(j["message"], "gyro bias high");
  EXPECT_EQ(j["uptime_s"], 12.5);
}

TEST(IdlTypes, DecodesArraysSequencesOfStructsAndBooleans) {
  ralc_msgs::Keyframe k;
  k.header().seq(3);
  k.keyframe_id(99);
  k.T_odom_base().x(1.5);
  k.T_odom_base().yaw(-0.25);
  k.has_odometry_edge(true);
  k.odometry_edge().from_id(98);
  k.odometry_edge().to_id(99);
  for (int i = 0; i < 9; ++i) k.odometry_edge().information()[i] = i * 0.5;
  for (int i = 0; i < 3; ++i) {
    ralc_msgs::FeatureObservation f;
    f.descriptor_id(100 + i);
    f.bearing_rad(0.1f * i);
    f.range_m(2.0f + i);
    k.features().push_back(f);
  }
  const auto j = RoundTrip(k);
  EXPECT_EQ(j["keyframe_id"], 99u);
  EXPECT_EQ(j["T_odom_base"]["x"], 1.5);
  EXPECT_EQ(j["T_odom_base"]["yaw"], -0.25);
  EXPECT_EQ(j["has_odometry_edge"], true);
  EXPECT_EQ(j["odometry_edge"]["to_id"], 99u);
  ASSERT_EQ(j["odometry_edge"]["information"].size(), 9u);
  EXPECT_EQ(j["odometry_edge"]["information"][8], 4.0);
  ASSERT_EQ(j["features"].size(), 3u);
  EXPECT_EQ(j["features"][2]["descriptor_id"], 102u);
  EXPECT_FLOAT_EQ(j["features"][2]["range_m"].get<float>(), 4.0f);
  EXPECT_EQ(SelectField(j, "features.1.descriptor_id"), 101u);
  EXPECT_THROW(SelectField(j, "features.7"), IdlError);
  EXPECT_THROW(SelectField(j, "header.nope"), IdlError);
}

TEST(IdlTypes, LongSequencesAreSummarisedOnRequestAndBadPayloadsRefused) {
  ralc_msgs::OccupancyGrid g;
  g.width(1000);
  g.height(1000);
  g.resolution_m(0.05f);
  g.data().assign(1'000'000, 100);
  g.origin().y(-3.0);
  const auto full = RoundTrip(g);
  EXPECT_EQ(full["data"].size(), 1'000'000u);
  EXPECT_EQ(full["data"][999'999], 100);
  const auto brief = RoundTrip(g, DecodeOptions{16});
  EXPECT_EQ(brief["data"], "<sequence<int8>: 1000000 elements>");
  EXPECT_EQ(brief["origin"]["y"], -3.0);

  auto bytes = Serialize(g);
  const IdlRegistry r = ProjectTypes();
  EXPECT_THROW(r.Decode("ralc_msgs::OccupancyGrid", bytes.data(), bytes.size() - 1), IdlError);  // truncated
  EXPECT_THROW(r.Decode("ralc_msgs::Nope", bytes.data(), bytes.size()), IdlError);
  auto bad = bytes;
  bad[1] = 7;  // not a plain CDR encapsulation
  EXPECT_THROW(r.Decode("ralc_msgs::OccupancyGrid", bad.data(), bad.size()), IdlError);
  // A sequence count far beyond the payload: refused before anything is allocated for it.
  ralc_msgs::OccupancyGrid small;
  auto s = Serialize(small);
  const std::size_t count_at = s.size() - 4;  // the empty data sequence's count ends the payload
  s[count_at] = s[count_at + 1] = s[count_at + 2] = 0xff;
  EXPECT_THROW(r.Decode("ralc_msgs::OccupancyGrid", s.data(), s.size()), IdlError);
}

template <class T>
bool Deserializes(const std::string& bytes) {
  typename ralc_msgs::TypeSupport<T>::PubSubType type;
  SerializedPayload_t p(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(p.data, bytes.data(), bytes.size());
  p.length = static_cast<std::uint32_t>(bytes.size());
  T out;
  return type.deserialize(&p, &out);
}

TEST(IdlTypes, GarbageIsWellFormedForEveryTypeAndHostile) {
  const IdlRegistry r = ProjectTypes();
  // Our own reader takes every garbage payload of every type, whole.
  for (const auto& name : r.StructNames()) {
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
      const std::string g = r.Garbage(name, seed);
      EXPECT_NO_THROW(r.Decode(name, reinterpret_cast<const unsigned char*>(g.data()), g.size()))
          << name << " " << seed;
    }
  }
  // Fast DDS's generated deserializers too (what a subscriber runs).
  int nan = 0, bad_enum = 0;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    EXPECT_TRUE(Deserializes<ralc_msgs::DepthScan>(r.Garbage("ralc_msgs::DepthScan", seed)));
    EXPECT_TRUE(Deserializes<ralc_msgs::PoseGraph>(r.Garbage("ralc_msgs::PoseGraph", seed)));
    EXPECT_TRUE(Deserializes<ralc_msgs::OccupancyGrid>(r.Garbage("ralc_msgs::OccupancyGrid", seed)));
    EXPECT_TRUE(Deserializes<ralc_msgs::ComponentStatus>(r.Garbage("ralc_msgs::ComponentStatus", seed)));
    const std::string g = r.Garbage("ralc_msgs::ExplorationGoal", seed);
    EXPECT_TRUE(Deserializes<ralc_msgs::ExplorationGoal>(g));
    const auto j = r.Decode("ralc_msgs::ExplorationGoal", reinterpret_cast<const unsigned char*>(g.data()), g.size());
    nan += std::isnan(j["target"]["x"].get<double>()) ? 1 : 0;
    bad_enum += j["source"].is_number() ? 1 : 0;
  }
  EXPECT_GT(nan, 0) << "the edge cases are drawn";
  EXPECT_GT(bad_enum, 0) << "enums past their last value are drawn";
  EXPECT_EQ(r.Garbage("ralc_msgs::Keyframe", 7), r.Garbage("ralc_msgs::Keyframe", 7)) << "seeded";
  EXPECT_THROW(r.Garbage("ralc_msgs::Nope", 1), IdlError);
}

TEST(IdlTypes, ParseErrorsNameFileAndLine) {
  IdlRegistry r;
  try {
    r.Parse("a.idl", "module m {\n  struct S {\n    Missing x;\n  };\n};\n");
    FAIL() << "no error";
  } catch (const IdlError& e) {
    EXPECT_NE(std::string(e.what()).find("a.idl:3: unknown type 'Missing'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(r.FindStruct("m::S"), nullptr);  // a file that fails adds nothing
  EXPECT_THROW(r.Parse("b.idl", "module m { union U { }; };"), IdlError);
  r.Parse("c.idl",
          "/* c */ module m { enum E { A, B }; struct T { @key uint32 id; sequence<E, 4> e; "
          "string<8> s; long long l; unsigned short u; double d[2][3]; }; };");
  const IdlStruct* t = r.FindStruct("m::T");
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->fields.size(), 6u);
  EXPECT_EQ(t->fields[1].type.name, "m::E");
  EXPECT_TRUE(t->fields[1].type.sequence);
  EXPECT_EQ(t->fields[1].type.bound, 4u);
  EXPECT_EQ(t->fields[3].type.name, "long long");
  EXPECT_EQ(t->fields[5].type.dims, (std::vector<std::uint32_t>{2, 3}));
}

}  // namespace
}  // namespace ralc::monitor
