#include "components/launch/core/output_queue.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <regex>
#include <string>
#include <thread>
#include <vector>

namespace ralc::launch {
namespace {

using namespace std::chrono_literals;

std::string ReadAll(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) s.append(buf, n);
  return s;
}

TEST(OutputQueue, WritesEveryLineInOrder) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    OutputQueue q(f);
    for (int i = 0; i < 1000; ++i) q.Push("line " + std::to_string(i));
    EXPECT_TRUE(q.Flush(10s));
    EXPECT_EQ(q.dropped(), 0u);
  }
  std::string expected;
  for (int i = 0; i < 1000; ++i) expected += "line " + std::to_string(i) + "\n";
  EXPECT_EQ(ReadAll(f), expected);
  std::fclose(f);
}

// A reader that stops reading: pushing never blocks, what does not fit is dropped and counted, and the
// count is written once the reader reads again.
TEST(OutputQueue, AReaderThatStopsReadingCostsLinesNotTheWriter) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  std::FILE* w = fdopen(fds[1], "w");
  ASSERT_NE(w, nullptr);
  const std::string payload(100, 'x');
  std::uint64_t dropped = 0;
  std::string got;
  {
    OutputQueue q(w, 16 * 1024);
    // About 20 MB against a 64 KB pipe and a 16 KB queue: inline writes would block after the first 64 KB.
    for (int i = 0; i < 200000; ++i) q.Push("first " + std::to_string(i) + " " + payload);
    dropped = q.dropped();
    EXPECT_GT(dropped, 190000u);
    q.Push("kept", OutputQueue::Priority::kKeep);  // the launcher's own lines have room of their own
    std::thread reader([&] {
      char buf[65536];
      ssize_t n;
      while ((n = read(fds[0], buf, sizeof(buf))) > 0) got.append(buf, static_cast<std::size_t>(n));
    });
    EXPECT_TRUE(q.Flush(30s));
    q.Push("after the reader came back");
    EXPECT_TRUE(q.Flush(30s));
    std::fclose(w);  // the writer thread is idle now: the reader sees end of file
    reader.join();
    EXPECT_EQ(q.dropped(), dropped);
  }
  close(fds[0]);
  // Lines arrive whole and in order; the counts of the dropped ones add up, and come after the lines
  // queued before them; the line pushed once the reader was back comes last.
  const std::regex count_line(R"(\[launch\] (\d+) lines of output dropped: the output was not read fast enough)");
  const std::regex first_line("first (\\d+) x{100}");
  std::uint64_t counted = 0, written = 0;
  long last_index = -1;
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t nl; (nl = got.find('\n', start)) != std::string::npos; start = nl + 1) {
    lines.push_back(got.substr(start, nl - start));
  }
  EXPECT_EQ(start, got.size()) << "a line without its newline";
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back(), "after the reader came back");
  lines.pop_back();
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back(), "kept");
  lines.pop_back();
  ASSERT_FALSE(lines.empty());
  std::smatch m;
  for (const auto& line : lines) {
    if (std::regex_match(line, m, count_line)) {
      counted += std::stoull(m[1].str());
    } else {
      ASSERT_TRUE(std::regex_match(line, m, first_line)) << line.substr(0, 100);
      const long index = std::stol(m[1].str());
      EXPECT_GT(index, last_index);
      last_index = index;
      ++written;
    }
  }
  EXPECT_EQ(counted, dropped);
  EXPECT_EQ(written + dropped, 200000u);
  // The count of the lines dropped comes after the lines queued before them, and before the next line.
  EXPECT_TRUE(std::regex_match(lines.back(), count_line)) << lines.back();
}

// Destroying the queue while its writer is blocked on a reader that never reads returns: the writer is
// left behind with the state it shares.
TEST(OutputQueue, DestructionIsBoundedWhenTheOutputIsStuck) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  std::FILE* w = fdopen(fds[1], "w");
  ASSERT_NE(w, nullptr);
  const auto begin = std::chrono::steady_clock::now();
  {
    OutputQueue q(w, 1 << 20);
    for (int i = 0; i < 5000; ++i) q.Push(std::string(100, 'y'));  // 505 KB: more than the pipe holds
    EXPECT_FALSE(q.Flush(100ms));
  }
  EXPECT_LT(std::chrono::steady_clock::now() - begin, 10s);
  // The abandoned writer goes on once the pipe is read, then ends.
  std::size_t got = 0;
  char buf[65536];
  ssize_t n;
  while (got < 5000 * 101 && (n = read(fds[0], buf, sizeof(buf))) > 0) got += static_cast<std::size_t>(n);
  EXPECT_EQ(got, 5000u * 101);
  std::this_thread::sleep_for(50ms);
  std::fclose(w);
  close(fds[0]);
}

}  // namespace
}  // namespace ralc::launch
