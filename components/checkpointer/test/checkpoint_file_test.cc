#include "components/checkpointer/core/checkpoint_file.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <thread>

#include "components/checkpointer/core/grid_codec.h"

namespace ralc::checkpointer {
namespace {

namespace fs = std::filesystem;
using google::protobuf::util::MessageDifferencer;

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/ralc_ckpt_test_XXXXXX";
    path_ = ::mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string operator/(const std::string& name) const { return (fs::path(path_) / name).string(); }
  const std::string& str() const { return path_; }

 private:
  std::string path_;
};

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

// A checkpoint with something in every section; `salt` makes each one different, `cells` sets its size.
checkpoint::Checkpoint Sample(int salt, int cells = 400) {
  checkpoint::Checkpoint c;
  auto* g = c.mutable_pose_graph();
  for (int i = 0; i < 5; ++i) {
    auto* n = g->add_nodes();
    n->set_id(static_cast<std::uint64_t>(i + salt));
    n->mutable_pose()->set_x(0.5 * i);
    n->mutable_pose()->set_y(-0.25 * i + salt);
    n->mutable_pose()->set_theta(0.1 * i);
    n->set_fixed(i == 0);
    g->add_order(n->id());
    auto* k = g->add_keyframes();
    k->set_id(n->id());
    k->set_stamp_ns(1000000000LL * i);
    for (int f = 0; f < 3; ++f) {
      auto* feat = k->add_features();
      feat->set_descriptor_id(static_cast<std::uint32_t>(100 * i + f));
      feat->set_range_m(1.5 + f);
      feat->set_bearing_rad(-0.3 + 0.2 * f);
    }
  }
  auto* r = g->add_relatives();
  r->set_from(static_cast<std::uint64_t>(salt));
  r->set_to(static_cast<std::uint64_t>(salt + 1));
  r->mutable_measurement()->set_x(0.5);
  for (int i = 0; i < 9; ++i) r->add_information(i % 4 == 0 ? 100.0 : 0.0);
  r->set_kind(checkpoint::FACTOR_LOOP_CLOSURE);
  r->set_kernel(checkpoint::KERNEL_CAUCHY);
  auto* d = g->add_denses();
  d->add_nodes(static_cast<std::uint64_t>(salt));
  d->add_nodes(static_cast<std::uint64_t>(salt + 2));
  d->add_measurements();
  d->add_measurements()->set_x(1.0);
  d->set_rows(3);
  for (int i = 0; i < 18; ++i) d->add_sqrt_information(0.01 * i);
  auto* a = g->add_marginalized();
  a->set_id(77);
  a->set_to(static_cast<std::uint64_t>(salt));
  (*g->mutable_stats())["closures_accepted"] = 12 + salt;

  std::string raw(static_cast<std::size_t>(cells), '\xff');  // unknown
  for (int i = 0; i < cells; i += 7) raw[static_cast<std::size_t>(i)] = static_cast<char>(salt % 101);
  if (cells > 4096) {  // big ones: noise (does not compress), for a file that takes a while to write
    std::uint32_t x = static_cast<std::uint32_t>(salt) * 2654435761u + 1;
    for (auto& ch : raw) {
      x = x * 1664525u + 1013904223u;
      ch = static_cast<char>(x >> 24);
    }
  }
  auto* s = c.mutable_map()->add_submaps();
  s->set_submap_id(3);
  s->set_keyframe_id(static_cast<std::uint64_t>(salt));
  s->mutable_grid()->set_width(static_cast<std::uint32_t>(cells / 20));
  s->mutable_grid()->set_height(20);
  s->mutable_grid()->set_resolution(0.05);
  s->mutable_grid()->set_cells_zlib(Deflate(raw));

  auto* reg = c.mutable_regions()->add_regions();
  reg->set_id(1);
  reg->set_max_x(6);
  reg->set_max_y(6);
  reg->set_phase(checkpoint::REGION_COMPLETED);
  reg->add_anchors(static_cast<std::uint64_t>(salt));
  c.mutable_explorer()->set_method("ralc");
  c.mutable_explorer()->set_regions_completed(1);
  (*c.mutable_explorer()->mutable_counters())["goals_sent"] = 40;
  return c;
}

checkpoint::Header SampleHeader(std::uint32_t region) {
  checkpoint::Header h;
  h.set_software_version("ralc test");
  h.set_created_unix_ns(1766000000000000000LL);
  h.set_stamp_ns(123000000000LL);
  h.set_region_id(region);
  h.set_plan("home");
  return h;
}

TEST(CheckpointFile, SaveThenLoadGivesTheSameState) {
  TempDir dir;
  CheckpointDir store(dir.str());
  const checkpoint::Checkpoint c = Sample(5);
  const std::string path = store.Write(SampleHeader(2), c);
  EXPECT_EQ(fs::path(path).filename().string(), "ckpt_000001_region_0002.ralcckpt");
  const auto loaded = store.LoadLatest();
  ASSERT_TRUE(loaded);
  EXPECT_TRUE(MessageDifferencer::Equals(loaded->body, c));
  EXPECT_EQ(loaded->header.format_version(), kFormatVersion);
  EXPECT_EQ(loaded->header.region_id(), 2u);
  EXPECT_EQ(loaded->header.sequence(), 1u);
  EXPECT_EQ(loaded->header.plan(), "home");
  EXPECT_EQ(loaded->header.software_version(), "ralc test");
  // The grid's cells come back too.
  const auto& grid = loaded->body.map().submaps(0).grid();
  const std::string cells = Inflate(grid.cells_zlib(), 400);
  EXPECT_EQ(static_cast<unsigned char>(cells[0]), 5u);
  EXPECT_EQ(cells[1], '\xff');
  // Header only.
  EXPECT_EQ(ReadCheckpointHeader(path).body_size(), loaded->header.body_size());
}

// Inflate gives exactly the announced size or says what is wrong; a grid's header cannot make a reader
// allocate what its data does not hold (fuzz_checkpoint_state: 65536 x 65536 announced in 28 bytes).
TEST(CheckpointFile, InflateTakesExactlyTheAnnouncedSizeAndGridsAreBounded) {
  const std::string raw(100000, '\x07');
  const std::string z = Deflate(raw);
  EXPECT_EQ(Inflate(z, raw.size()), raw);
  EXPECT_EQ(Inflate(Deflate(""), 0), "");
  auto message = [](const std::string& data, std::size_t n) -> std::string {
    try {
      Inflate(data, n);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message(z, raw.size() - 1).find("more than 99999 cells, expected 99999"), std::string::npos)
      << message(z, raw.size() - 1);
  EXPECT_NE(message(z, raw.size() + 1).find("of 100000 cells, expected 100001"), std::string::npos)
      << message(z, raw.size() + 1);
  EXPECT_NE(message(z.substr(0, z.size() / 2), raw.size()).find("damaged"), std::string::npos);
  EXPECT_NE(message("not zlib", 10).find("damaged"), std::string::npos);
  EXPECT_NE(message("x", std::size_t{1} << 32).find("damaged"), std::string::npos);

  checkpoint::Grid g;
  g.set_width(65536);
  g.set_height(65536);  // 2^32 cells: 0 in 32-bit arithmetic
  g.set_resolution(0.05);
  g.set_cells_zlib("x");
  EXPECT_THROW(GetGrid(g), std::invalid_argument);
  // Beyond the mapper's render bound (GlobalMap::kMaxRenderCells): no grid it wrote is larger.
  g.set_width(10001);
  g.set_height(10000);
  try {
    (void)GetGrid(g);
    ADD_FAILURE() << "a grid of 100,010,000 cells was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("more than 100000000"), std::string::npos) << e.what();
  }
  g.set_width(20);
  g.set_height(20);
  g.set_cells_zlib(Deflate(std::string(400, '\0')));
  EXPECT_EQ(GetGrid(g).data.size(), 400u);
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    checkpoint::Grid b = g;
    b.mutable_origin()->set_x(bad);
    EXPECT_THROW(GetGrid(b), std::invalid_argument) << bad;
    b = g;
    b.set_resolution(bad);
    EXPECT_THROW(GetGrid(b), std::invalid_argument) << bad;
  }
  // Finite but absurd cell sizes (fuzz_checkpoint_state: 6.9e-192 m) are refused too, the bounds kept.
  for (const double bad : {6.9e-192, 0.99e-4, 100.01, -0.05, 0.0}) {
    checkpoint::Grid b = g;
    b.set_resolution(bad);
    try {
      (void)GetGrid(b);
      ADD_FAILURE() << "a cell size of " << bad << " m was read";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("not within 0.0001..100 m"), std::string::npos) << e.what();
    }
  }
  for (const double ok : {1e-4, 100.0}) {
    checkpoint::Grid b = g;
    b.set_resolution(ok);
    EXPECT_EQ(GetGrid(b).resolution_m, ok);
  }
}

TEST(CheckpointFile, TheNewestThatVerifiesLoadsAndTheDamagedAreNamed) {
  TempDir dir;
  CheckpointDir store(dir.str());
  store.Write(SampleHeader(1), Sample(1));
  const std::string second = store.Write(SampleHeader(2), Sample(2));
  const std::string good = ReadBytes(second);

  struct Damage {
    std::string what;
    std::string bytes;
    std::string fault;  // part of the error
  };
  std::vector<Damage> damages;
  damages.push_back({"empty", "", "truncated"});
  damages.push_back({"cut in the header", good.substr(0, 20), "truncated"});
  damages.push_back({"cut in the body", good.substr(0, good.size() - 10), "truncated"});
  damages.push_back({"a byte appended", good + "x", "after the body"});
  {
    std::string b = good;
    b[b.size() - 30] = static_cast<char>(b[b.size() - 30] ^ 0x40);
    damages.push_back({"a body byte flipped", b, "body checksum"});
  }
  {
    std::string b = good;
    b[20] = static_cast<char>(b[20] ^ 0x01);
    damages.push_back({"a header byte flipped", b, "header checksum"});
  }
  {
    std::string b = good;
    b[0] = 'X';
    damages.push_back({"not ours", b, "magic"});
  }
  {
    // A valid file of another format version: header re-written with its own CRC.
    const std::uint32_t n = static_cast<std::uint8_t>(good[8]) | (static_cast<std::uint8_t>(good[9]) << 8);
    checkpoint::Header h;
    ASSERT_TRUE(h.ParseFromString(good.substr(16, n)));
    h.set_format_version(kFormatVersion + 1);
    std::string hb;
    h.SerializeToString(&hb);
    std::string b = good.substr(0, 8);
    for (std::uint32_t v : {static_cast<std::uint32_t>(hb.size()),
                            static_cast<std::uint32_t>(
                                crc32(0, reinterpret_cast<const Bytef*>(hb.data()), static_cast<uInt>(hb.size())))}) {
      for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
    }
    b += hb + good.substr(16 + n);
    damages.push_back({"another format version", b, "format version 2"});
  }

  for (const Damage& d : damages) {
    SCOPED_TRACE(d.what);
    WriteBytes(second, d.bytes);
    try {
      ReadCheckpointFile(second);
      ADD_FAILURE() << "read a damaged file";
    } catch (const CheckpointError& e) {
      EXPECT_EQ(e.path(), second);
      EXPECT_NE(std::string(e.what()).find(d.fault), std::string::npos) << e.what();
    }
    std::vector<CheckpointError> skipped;
    const auto loaded = store.LoadLatest(&skipped);
    ASSERT_TRUE(loaded);  // falls back to the one before
    EXPECT_EQ(loaded->header.region_id(), 1u);
    EXPECT_TRUE(MessageDifferencer::Equals(loaded->body, Sample(1)));
    ASSERT_EQ(skipped.size(), 1u);
    EXPECT_EQ(skipped[0].path(), second);
    const VerifyResult v = store.Verify();
    ASSERT_EQ(v.bad.size(), 1u);
    EXPECT_EQ(v.bad[0].path(), second);
    EXPECT_EQ(v.good.size(), 1u);
  }

  // The damaged file is never overwritten: the next checkpoint takes the next sequence.
  const std::string damaged = ReadBytes(second);
  const std::string third = store.Write(SampleHeader(3), Sample(3));
  EXPECT_EQ(fs::path(third).filename().string(), "ckpt_000003_region_0003.ralcckpt");
  EXPECT_EQ(ReadBytes(second), damaged);
  EXPECT_EQ(store.LoadLatest()->header.region_id(), 3u);
}

TEST(CheckpointFile, NoCheckpointIsNoneAndAMissingDirectoryIsReported) {
  TempDir dir;
  CheckpointDir store(dir / "checkpoints");
  EXPECT_TRUE(store.List().empty());
  EXPECT_FALSE(store.LoadLatest());
  const VerifyResult v = store.Verify();
  ASSERT_EQ(v.bad.size(), 1u);
  EXPECT_NE(std::string(v.bad[0].what()).find("not a directory"), std::string::npos);
  EXPECT_THROW(ReadCheckpointFile(dir / "nothing.ralcckpt"), CheckpointError);
  EXPECT_THROW(CheckpointDir(dir.str(), -1), std::invalid_argument);
}

TEST(CheckpointFile, RetentionKeepsTheNewestThatVerify) {
  TempDir dir;
  CheckpointDir store(dir.str(), 2);
  for (std::uint32_t r = 1; r <= 3; ++r) store.Write(SampleHeader(r), Sample(static_cast<int>(r)));
  auto files = store.List();
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].region_id, 3u);
  EXPECT_EQ(files[1].region_id, 2u);
  // A damaged newest file does not count: the two newest good ones stay beside it.
  WriteBytes(files[0].path, "garbage");
  store.Write(SampleHeader(4), Sample(4));
  files = store.List();
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0].region_id, 4u);
  EXPECT_EQ(files[1].region_id, 3u);  // the damaged one, kept for inspection
  EXPECT_EQ(files[2].region_id, 2u);
  const VerifyResult v = store.Verify();
  EXPECT_EQ(v.good.size(), 2u);
  EXPECT_EQ(v.bad.size(), 1u);
  EXPECT_FALSE(v.manifest_error);
  EXPECT_FALSE(v.manifest_stale) << *v.manifest_stale;
}

TEST(CheckpointFile, TheManifestIndexesTheFilesAndVerifySaysWhenItDoesNot) {
  TempDir dir;
  CheckpointDir store(dir.str());
  store.Write(SampleHeader(1), Sample(1));
  store.Write(SampleHeader(2), Sample(2));
  std::ifstream in(dir / "manifest.json");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("\"latest\": \"ckpt_000002_region_0002.ralcckpt\""), std::string::npos) << ss.str();
  EXPECT_FALSE(store.Verify().manifest_stale);
  fs::remove(store.List().back().path);
  ASSERT_TRUE(store.Verify().manifest_stale);
  EXPECT_NE(store.Verify().manifest_stale->find("listed but missing"), std::string::npos);
  WriteBytes(dir / "manifest.json", "{ not json");
  EXPECT_TRUE(store.Verify().manifest_error);
  // A temporary file of an interrupted write is reported as harmless and removed by the next write.
  WriteBytes(dir / ".ckpt_000003_region_0003.ralcckpt.tmp", "half");
  EXPECT_EQ(store.Verify().leftovers.size(), 1u);
  store.Write(SampleHeader(3), Sample(3));
  EXPECT_TRUE(store.Verify().leftovers.empty());
  EXPECT_FALSE(store.Verify().manifest_error);
}

// The writer killed with SIGKILL at random moments, over and over: the newest complete checkpoint always
// loads, no file is ever half-written, and each one holds what was written under its name.
TEST(CheckpointFile, AWriterKilledAtRandomMomentsNeverLeavesAHalfCheckpoint) {
  TempDir dir;
  constexpr int kKills = 60;
  std::mt19937 rng(7);
  // Up to 40 ms, stretched by $RALC_TEST_TIMEOUT_SCALE (sanitizer builds: under TSan a 1 MB write takes
  // longer than that, and no kill landed inside one).
  const char* scale_env = std::getenv("RALC_TEST_TIMEOUT_SCALE");
  const double scale = scale_env != nullptr ? std::max(1.0, std::atof(scale_env)) : 1.0;
  std::uniform_int_distribution<int> delay_us(0, static_cast<int>(40000 * scale));
  int killed_mid_write = 0;
  std::uint64_t last_seq = 0;
  // A big body (a megabyte of grid noise) so that kills land inside writes and fsyncs.
  checkpoint::Checkpoint body = Sample(1, 1 << 20);
  for (int k = 0; k < kKills; ++k) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      CheckpointDir store(dir.str(), 3);
      for (;;) {
        const auto existing = store.List();
        const std::uint64_t next = existing.empty() ? 1 : existing.front().sequence + 1;
        body.mutable_pose_graph()->mutable_nodes(0)->set_id(next);
        store.Write(SampleHeader(static_cast<std::uint32_t>(next % 10000)), body);
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    CheckpointDir store(dir.str(), 3);
    const VerifyResult v = store.Verify();
    for (const auto& b : v.bad) ADD_FAILURE() << "kill " << k << ": " << b.what();
    if (!v.leftovers.empty()) ++killed_mid_write;
    const auto latest = store.LoadLatest();
    if (!latest) {
      EXPECT_EQ(last_seq, 0u) << "kill " << k << ": no checkpoint loads after one had";
      continue;
    }
    EXPECT_GE(latest->header.sequence(), last_seq);
    last_seq = latest->header.sequence();
    // Its content is the one written under its sequence.
    EXPECT_EQ(latest->body.pose_graph().nodes(0).id(), latest->header.sequence());
    EXPECT_EQ(latest->header.region_id(), latest->header.sequence() % 10000);
  }
  std::printf(
      "[ checkpoint kill loop ] %d kills, %d of them found the temporary file of an interrupted write, "
      "the newest checkpoint is sequence %llu\n",
      kKills, killed_mid_write, static_cast<unsigned long long>(last_seq));
  EXPECT_GT(last_seq, 0u);
  EXPECT_GT(killed_mid_write, 0) << "no kill landed inside a write: the test proved nothing";
}

}  // namespace
}  // namespace ralc::checkpointer
