// Bad input never starts anything: a one-line error naming the file and the key, exit code 2.
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/harness.h"

namespace ralc {
namespace {

using ralc::testing::Bin;
using ralc::testing::TempDir;

struct Case {
  std::string name;
  std::vector<std::string> args;  // {program, args...}; "@dir" is replaced by the temp dir
  std::vector<std::string> must_contain;
};

class BadInput : public ::testing::TestWithParam<Case> {};

std::string Replace(std::string s, const std::string& dir) {
  const auto pos = s.find("@dir");
  if (pos != std::string::npos) s.replace(pos, 4, dir);
  return s;
}

TEST_P(BadInput, OneLineExitCodeTwoNothingStarted) {
  TempDir dir;
  dir.Write("malformed.yaml", "rate_hz: [1, 2\nsamples: 3\n");
  dir.Write("unknown_key.yaml", "rate_hz: 5\nrate: 3\n");
  dir.Write("wrong_type.yaml", "samples: many\n");
  dir.Write("out_of_range.yaml", "rate_hz: -3\n");
  dir.Write("malformed.xml", "<dds><profiles><participant");
  dir.Write("bad_config.yaml", "expect: lots\n");
  dir.Write("stack_unknown_key.yaml", "name: s\nprocess:\n  - {name: a, component: demo_talker}\n");
  dir.Write("stack_bad_config.yaml",
            "processes:\n  - {name: listener, component: demo_listener, config: bad_config.yaml}\n"
            "  - {name: talker, component: demo_talker}\n");
  dir.Write("stack_unknown_component.yaml", "processes:\n  - {name: a, component: no_such_component}\n");
  dir.Write("stack_sim_bad_plan.yaml",
            "processes:\n  - {name: sim_bridge, component: sim_bridge, args: [\"--set\", \"plan=" + dir.path() +
                "/none.yaml\"]}\n");
  dir.Write("bad.g2o", "VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1\n");
  dir.Write("no_image.yaml", "image: none.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  dir.Write("broken.json", "{\"verts\": [[0, 0], [1, 0]");
  dir.Write("walls.pgm", std::string("P5\n2 1\n255\n") + '\0' + '\0');
  dir.Write("zero_res.yaml", "image: walls.pgm\nresolution: 0\norigin: [0, 0, 0]\n");
  dir.Write("all_walls.yaml", "image: walls.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  dir.Write("short.pgm", "P5\n8 8\n255\nxy");
  dir.Write("bad_pgm.yaml", "image: short.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  std::filesystem::create_directories(dir.path() + "/run");
  dir.Write("run/keyframes.csv", "id,stamp_ns,x,y,yaw\n0,0,0,0,0\n1,100,0.5,0\n");
  std::filesystem::create_directories(dir.path() + "/empty_run");
  std::filesystem::create_directories(dir.path() + "/gt_run");
  dir.Write("gt_run/ground_truth.csv", "stamp_ns,x,y,yaw\n0,0,0,0\n100,0.5,0,0\n");
  dir.Write("stack_missing_config.yaml", "processes:\n  - {name: a, component: demo_talker, config: nope.yaml}\n");

  const Case& c = GetParam();
  std::vector<std::string> args;
  for (std::size_t i = 1; i < c.args.size(); ++i) args.push_back(Replace(c.args[i], dir.path()));
  const auto r =
      ralc::testing::Run(Bin(c.args[0]), args, 30, {{"RALC_DOMAIN_ID", std::to_string(ralc::testing::TestDomain())}});
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.status.code, 2) << r.output;
  const auto lines = ralc::testing::Lines(r.output);
  ASSERT_EQ(lines.size(), 1u) << "expected one line, got:\n" << r.output;
  for (const auto& s : c.must_contain) EXPECT_NE(lines[0].find(Replace(s, dir.path())), std::string::npos) << lines[0];
  EXPECT_EQ(r.output.find("terminate called"), std::string::npos);
  EXPECT_EQ(r.output.find("[launch] started"), std::string::npos);
}

const Case kCases[] = {
    {"MissingConfigFile", {"ralc_demo_talker", "--config", "@dir/none.yaml"}, {"@dir/none.yaml", "cannot open file"}},
    {"MalformedYaml",
     {"ralc_demo_talker", "--config", "@dir/malformed.yaml"},
     {"@dir/malformed.yaml:", "malformed YAML"}},
    {"UnknownKey",
     {"ralc_demo_talker", "--config", "@dir/unknown_key.yaml"},
     {"@dir/unknown_key.yaml:2: key 'rate': unknown key"}},
    {"WrongType",
     {"ralc_demo_talker", "--config", "@dir/wrong_type.yaml"},
     {"@dir/wrong_type.yaml:1: key 'samples': expected an integer, got 'many'"}},
    {"OutOfRange",
     {"ralc_demo_talker", "--config", "@dir/out_of_range.yaml"},
     {"@dir/out_of_range.yaml:1: key 'rate_hz': out of range"}},
    {"BadOverride", {"ralc_demo_listener", "--set", "expect=-1"}, {"--set expect=-1", "key 'expect'", "out of range"}},
    {"OverrideWithoutValue", {"ralc_demo_listener", "--set", "expect"}, {"expected key=value"}},
    {"MissingProfile", {"ralc_demo_talker", "--profile", "@dir/none.xml"}, {"@dir/none.xml", "not found"}},
    {"MalformedProfile",
     {"ralc_demo_talker", "--profile", "@dir/malformed.xml"},
     {"@dir/malformed.xml", "not a valid Fast DDS XML profile"}},
    {"DomainOutOfRange", {"ralc_demo_talker", "--domain", "500"}, {"key '--domain'", "out of range"}},
    {"UnknownFlag", {"ralc_demo_talker", "--frobnicate"}, {"frobnicate"}},
    {"BadLogLevel", {"ralc_demo_talker", "--log-level", "loud"}, {"key '--log-level'"}},
    {"MissingStack", {"ralc", "launch", "@dir/none.yaml"}, {"@dir/none.yaml", "cannot open file"}},
    {"StackUnknownKey",
     {"ralc", "launch", "@dir/stack_unknown_key.yaml"},
     {"@dir/stack_unknown_key.yaml:2: key 'process': unknown key"}},
    {"StackProcessWithBadConfig",
     {"ralc", "launch", "@dir/stack_bad_config.yaml"},
     {"process 'listener'", "@dir/bad_config.yaml:1: key 'expect': expected an integer"}},
    {"StackUnknownComponent",
     {"ralc", "launch", "@dir/stack_unknown_component.yaml"},
     {"key 'processes[0].component'", "unknown component 'no_such_component'"}},
    {"StackMissingConfig",
     {"ralc", "launch", "@dir/stack_missing_config.yaml"},
     {"key 'processes[0].config': file not found"}},
    {"LaunchMissingProfile",
     {"ralc", "launch", "@dir/stack_unknown_component.yaml", "--profile", "@dir/none.xml"},
     {"@dir/none.xml"}},
    {"ProfileCheckMalformed", {"ralc", "profile", "check", "@dir/malformed.xml"}, {"@dir/malformed.xml"}},
    {"BenchBadRounds", {"ralc", "bench", "dds", "--rounds", "0"}, {"--rounds"}},
    {"NoSubcommand", {"ralc"}, {"subcommand"}},
    {"SimBridgeMissingPlan",
     {"ralc_sim_bridge", "--set", "plan=@dir/none.yaml"},
     {"@dir/none.yaml", "cannot open file"}},
    {"SimBridgeDockInWall",
     {"ralc_sim_bridge", "--set", "sim.dock=[0, 0, 0]"},
     {"key 'dock'", "inside or against a wall"}},
    {"SimBridgeRateAboveSubsteps",
     {"ralc_sim_bridge", "--set", "sim.imu.rate_hz=500"},
     {"key 'sim.imu.rate_hz'", "faster than the physics substep rate (100 Hz)"}},
    {"SimBridgeLockstepWithoutComponents",
     {"ralc_sim_bridge", "--set", "lockstep.enabled=true"},
     {"key 'lockstep.components'", "at least one component"}},
    {"SimRenderMalformedJson",
     {"ralc", "sim", "render", "--plan", "@dir/broken.json", "-o", "@dir/x.png"},
     {"@dir/broken.json", "malformed JSON"}},
    {"SimRenderZeroResolution",
     {"ralc", "sim", "render", "--plan", "@dir/zero_res.yaml", "-o", "@dir/x.png"},
     {"@dir/zero_res.yaml", "key 'resolution': must be > 0"}},
    {"SimRenderNoFreeCell",
     {"ralc", "sim", "render", "--plan", "@dir/all_walls.yaml", "-o", "@dir/x.png"},
     {"@dir/all_walls.yaml", "no free cell"}},
    {"SimRenderMalformedPgm",
     {"ralc", "sim", "render", "--plan", "@dir/bad_pgm.yaml", "-o", "@dir/x.png"},
     {"@dir/bad_pgm.yaml", "truncated PGM"}},
    {"StackSimBridgeBadPlan",
     {"ralc", "launch", "@dir/stack_sim_bad_plan.yaml"},
     {"process 'sim_bridge'", "@dir/none.yaml", "cannot open file"}},
    {"PgoMissingFile", {"ralc", "pgo", "@dir/none.g2o"}, {"@dir/none.g2o", "cannot open file"}},
    {"PgoMalformedLine", {"ralc", "pgo", "@dir/bad.g2o"}, {"@dir/bad.g2o:2: EDGE_SE2 needs 9 numbers"}},
    {"PgoBadInit", {"ralc", "pgo", "@dir/bad.g2o", "--init", "magic"}, {"--init"}},
    {"BenchMarginalizeMissingFile",
     {"ralc", "bench", "marginalize", "@dir/none.g2o"},
     {"@dir/none.g2o", "cannot open file"}},
    {"BenchMarginalizeBadTopology",
     {"ralc", "bench", "marginalize", "@dir/bad.g2o", "--topology", "star"},
     {"--topology"}},
    {"SimRenderUnknownPlan",
     {"ralc", "sim", "render", "--plan", "castle", "-o", "@dir/x.png"},
     {"castle", "not a built-in plan"}},
    {"SimRenderMissingImage",
     {"ralc", "sim", "render", "--plan", "@dir/no_image.yaml", "-o", "@dir/x.png"},
     {"@dir/no_image.yaml", "key 'image'", "image file not found"}},
    {"EvalMissingDir", {"ralc", "eval", "@dir/none"}, {"@dir/none"}},
    {"EvalEmptyDir", {"ralc", "eval", "@dir/empty_run"}, {"@dir/empty_run", "no run files"}},
    {"EvalShortRow", {"ralc", "eval", "@dir/run"}, {"@dir/run/keyframes.csv:3", "expected 5 columns"}},
    {"EvalReferenceWithoutMap",
     {"ralc", "eval", "@dir/gt_run", "--reference", "@dir/empty_run"},
     {"@dir/gt_run/map.yaml", "not found"}},
    {"ProbeOddRoute", {"ralc_sim_probe", "--set", "route=[1, 2, 3]"}, {"key 'route'", "pairs"}},
    {"SimRenderDockInWall",
     {"ralc", "sim", "render", "--plan", "home", "--dock", "0,0,0", "-o", "@dir/x.png"},
     {"key 'dock'", "inside or against a wall"}},
};

INSTANTIATE_TEST_SUITE_P(All, BadInput, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& p) { return p.param.name; });

}  // namespace
}  // namespace ralc
