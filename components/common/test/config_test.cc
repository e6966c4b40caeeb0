#include "components/common/core/config.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

namespace ralc::common::config {
namespace {

struct Inner {
  double gain = 0.5;
  std::string mode = "fast";
  static const Schema<Inner>& Get() {
    static const auto s = Schema<Inner>()
                              .Field("gain", &Inner::gain, "a gain", Range<double>{0.0, 1.0})
                              .Choice("mode", &Inner::mode, "mode", {"fast", "slow"});
    return s;
  }
};

struct Opts {
  double rate_hz = 10.0;
  int count = 3;
  std::uint32_t size = 7;
  bool enabled = false;
  std::string name = "x";
  std::vector<double> weights{1.0, 2.0};
  Inner inner;
  static const config::Schema<Opts>& Schema() {
    static const auto s = config::Schema<Opts>()
                              .Field("rate_hz", &Opts::rate_hz, "rate", Range<double>{0.1, 100.0})
                              .Field("count", &Opts::count, "count", Range<int>{0, 10})
                              .Field("size", &Opts::size, "size")
                              .Field("enabled", &Opts::enabled, "on/off")
                              .Field("name", &Opts::name, "name")
                              .Field("weights", &Opts::weights, "weights", Range<double>{0.0, 5.0})
                              .Nested("inner", &Opts::inner, Inner::Get(), "inner section")
                              .Check([](const Opts& o) -> std::optional<Violation> {
                                if (o.enabled && o.count == 0) return Violation{"count", "must be > 0 when enabled"};
                                return std::nullopt;
                              });
    return s;
  }
};

Opts LoadText(const std::string& yaml) { return Opts::Schema().Load(YAML::Load(yaml), "test.yaml"); }

std::string ErrorOf(const std::string& yaml) {
  try {
    LoadText(yaml);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Config, EmptyDocumentGivesDefaults) {
  const Opts o = LoadText("");
  EXPECT_DOUBLE_EQ(o.rate_hz, 10.0);
  EXPECT_EQ(o.count, 3);
  EXPECT_EQ(o.inner.mode, "fast");
  EXPECT_EQ(o.weights.size(), 2u);
}

TEST(Config, ReadsEveryKindOfValue) {
  const Opts o = LoadText(
      "rate_hz: 2.5\ncount: 4\nsize: 9\nenabled: true\nname: robot\nweights: [0.5, 1.5, 4]\n"
      "inner: {gain: 0.25, mode: slow}\n");
  EXPECT_DOUBLE_EQ(o.rate_hz, 2.5);
  EXPECT_EQ(o.count, 4);
  EXPECT_EQ(o.size, 9u);
  EXPECT_TRUE(o.enabled);
  EXPECT_EQ(o.name, "robot");
  EXPECT_EQ(o.weights, (std::vector<double>{0.5, 1.5, 4.0}));
  EXPECT_DOUBLE_EQ(o.inner.gain, 0.25);
  EXPECT_EQ(o.inner.mode, "slow");
}

TEST(Config, MissingKeysKeepDefaultsInNestedSections) {
  const Opts o = LoadText("inner: {mode: slow}\n");
  EXPECT_DOUBLE_EQ(o.inner.gain, 0.5);
  EXPECT_EQ(o.inner.mode, "slow");
}

TEST(Config, UnknownKeyNamesFileLineAndKey) {
  const std::string e = ErrorOf("rate_hz: 1\nrate: 2\n");
  EXPECT_NE(e.find("test.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("key 'rate'"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(Config, AKeyThatIsNotAScalarIsAnInputError) {
  // YAML allows a list or a map as a key; yaml-cpp's own exception used to escape (found by fuzz_config).
  const std::string e = ErrorOf("rate_hz: 1\n? [a, b]\n: 2\n");
  EXPECT_NE(e.find("test.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a key, got a list"), std::string::npos) << e;
  EXPECT_NE(ErrorOf("inner:\n  ? {x: 1}\n  : 2\n").find("key 'inner'"), std::string::npos);
}

TEST(Config, UnknownNestedKeyHasDottedPath) {
  const std::string e = ErrorOf("inner:\n  gian: 0.1\n");
  EXPECT_NE(e.find("key 'inner.gian'"), std::string::npos) << e;
}

TEST(Config, WrongTypes) {
  EXPECT_NE(ErrorOf("rate_hz: fast").find("key 'rate_hz': expected a number, got 'fast'"), std::string::npos);
  EXPECT_NE(ErrorOf("count: 1.5").find("key 'count': expected an integer"), std::string::npos);
  EXPECT_NE(ErrorOf("size: -1").find("key 'size'"), std::string::npos);
  EXPECT_NE(ErrorOf("enabled: maybe").find("key 'enabled': expected a boolean"), std::string::npos);
  EXPECT_NE(ErrorOf("weights: 3").find("key 'weights': expected a list"), std::string::npos);
  EXPECT_NE(ErrorOf("name: [a, b]").find("key 'name': expected a string, got a list"), std::string::npos);
  EXPECT_NE(ErrorOf("inner: 3").find("key 'inner': expected a map"), std::string::npos);
  EXPECT_NE(ErrorOf("rate_hz: inf").find("must be a finite number"), std::string::npos);
  EXPECT_NE(ErrorOf("- a\n- b\n").find("expected a map of keys"), std::string::npos);
}

TEST(Config, OutOfRange) {
  EXPECT_NE(ErrorOf("rate_hz: 1000").find("key 'rate_hz': out of range [0.1, 100]"), std::string::npos);
  EXPECT_NE(ErrorOf("count: -1").find("key 'count': out of range"), std::string::npos);
  EXPECT_NE(ErrorOf("weights: [1, 9]").find("key 'weights[1]': out of range"), std::string::npos)
      << ErrorOf("weights: [1, 9]");
  EXPECT_NE(ErrorOf("inner: {gain: 2}").find("key 'inner.gain': out of range"), std::string::npos);
  EXPECT_NE(ErrorOf("inner: {mode: medium}").find("expected one of fast|slow"), std::string::npos);
}

TEST(Config, CrossFieldCheck) {
  EXPECT_NE(ErrorOf("enabled: true\ncount: 0\n").find("key 'count': must be > 0 when enabled"), std::string::npos);
  EXPECT_NO_THROW(LoadText("enabled: true\ncount: 1\n"));
}

TEST(Config, MissingAndMalformedFiles) {
  try {
    LoadYamlFile("/nonexistent/ralc.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/ralc.yaml");
    EXPECT_NE(std::string(e.what()).find("cannot open file"), std::string::npos);
  }
  const std::string path = ::testing::TempDir() + "/malformed.yaml";
  std::ofstream(path) << "a: 1\nb: [1, 2\nc: 3\n";
  try {
    LoadYamlFile(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("malformed YAML"), std::string::npos) << e.what();
    EXPECT_GT(e.line(), 0);
  }
  std::remove(path.c_str());
}

TEST(Config, OverridesApplyOnTopOfTheFileAndAreChecked) {
  const std::string path = ::testing::TempDir() + "/o.yaml";
  std::ofstream(path) << "rate_hz: 5\ncount: 2\n";
  const Opts o = Opts::Schema().LoadFileWithOverrides(path, {"count=7", "inner.mode=slow", "weights=[3]"});
  EXPECT_DOUBLE_EQ(o.rate_hz, 5.0);
  EXPECT_EQ(o.count, 7);
  EXPECT_EQ(o.inner.mode, "slow");
  EXPECT_EQ(o.weights, std::vector<double>{3.0});
  try {
    Opts::Schema().LoadFileWithOverrides(path, {"count=70"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--set count=70"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos);
  }
  EXPECT_THROW(Opts::Schema().LoadFileWithOverrides("", {"novalue"}), InputError);
  EXPECT_THROW(Opts::Schema().LoadFileWithOverrides("", {"a..b=1"}), InputError);
  std::remove(path.c_str());
}

TEST(Config, DumpReloadsToTheSameValues) {
  Opts o = LoadText("rate_hz: 2.5\nweights: [0.5]\ninner: {gain: 0.75}\nname: 'with: colon'\n");
  const std::string dumped = Opts::Schema().Dump(o);
  EXPECT_NE(dumped.find("# rate"), std::string::npos) << dumped;
  const Opts back = LoadText(dumped);
  EXPECT_DOUBLE_EQ(back.rate_hz, 2.5);
  EXPECT_EQ(back.weights, std::vector<double>{0.5});
  EXPECT_DOUBLE_EQ(back.inner.gain, 0.75);
  EXPECT_EQ(back.name, "with: colon");
  EXPECT_EQ(Opts::Schema().Keys().size(), 7u);
}

}  // namespace
}  // namespace ralc::common::config
