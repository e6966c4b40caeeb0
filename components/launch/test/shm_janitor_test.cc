#include "components/launch/core/shm_janitor.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>
#include <vector>

#include "tests/support/harness.h"

namespace ralc::launch {
namespace {

namespace fs = std::filesystem;

void MakeOld(const std::string& path) {
  const timespec times[2] = {{1, 0}, {1, 0}};  // 1970
  utimensat(AT_FDCWD, path.c_str(), times, 0);
}

TEST(ShmJanitor, RemovesZombiesAndKeepsLiveAndFreshFiles) {
  ralc::testing::TempDir dir;
  auto touch = [&](const std::string& name, bool old = true) {
    const auto p = dir.Write(name, "");
    if (old) MakeOld(p);
    return p;
  };
  // A zombie segment: unlocked lock file.
  touch("fastrtps_0123456789abcdef");
  touch("fastrtps_0123456789abcdef_el");
  // A live port: someone holds its lock.
  touch("fastrtps_port7411");
  const auto live_lock = touch("fastrtps_port7411_el");
  touch("sem.fastrtps_port7411_mutex");
  const int fd = open(live_lock.c_str(), O_RDONLY);
  ASSERT_EQ(flock(fd, LOCK_SH), 0);
  // A zombie port, and an orphan port whose lock file is already gone.
  touch("fastrtps_port7413");
  touch("fastrtps_port7413_el");
  touch("sem.fastrtps_port7413_mutex");
  touch("fastrtps_port7415");
  touch("sem.fastrtps_port7415_mutex");
  // A zombie that was created a moment ago: maybe a participant still starting, left alone.
  touch("fastrtps_fedcba9876543210", false);
  touch("fastrtps_fedcba9876543210_el", false);
  // A dead listener's port that a live sender (another process) still maps: Fast DDS reuses it in place,
  // so it stays.
  const auto mapped_port = dir.Write("fastrtps_port7417", std::string(4096, '\0'));
  MakeOld(mapped_port);
  touch("fastrtps_port7417_el");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t sender = fork();
  if (sender == 0) {
    const int mfd = open(mapped_port.c_str(), O_RDONLY);
    void* map = mmap(nullptr, 4096, PROT_READ, MAP_SHARED, mfd, 0);
    const char ok = map == MAP_FAILED ? 'n' : 'y';
    (void)!write(ready[1], &ok, 1);
    pause();
    _exit(0);
  }
  char ok = 0;
  ASSERT_EQ(read(ready[0], &ok, 1), 1);
  ASSERT_EQ(ok, 'y');
  // Not Fast DDS.
  touch("other_file");

  const auto removed = CleanZombieShm(1.0, dir.path());
  close(fd);
  kill(sender, SIGKILL);
  waitpid(sender, nullptr, 0);
  EXPECT_EQ(removed.size(), 7u);
  for (const char* gone :
       {"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el", "fastrtps_port7413", "fastrtps_port7413_el",
        "sem.fastrtps_port7413_mutex", "fastrtps_port7415", "sem.fastrtps_port7415_mutex"}) {
    EXPECT_FALSE(fs::exists(dir.path() + "/" + gone)) << gone;
  }
  for (const char* kept :
       {"fastrtps_port7411", "fastrtps_port7411_el", "sem.fastrtps_port7411_mutex", "fastrtps_fedcba9876543210",
        "fastrtps_fedcba9876543210_el", "fastrtps_port7417", "fastrtps_port7417_el", "other_file"}) {
    EXPECT_TRUE(fs::exists(dir.path() + "/" + kept)) << kept;
  }
}

// A participant that is closing lets go of its lock an instant before it unlinks its files: the janitor
// looks twice, a moment apart, and leaves what the owner removed meanwhile to the owner.
TEST(ShmJanitor, LeavesAClosingParticipantsFilesToIt) {
  ralc::testing::TempDir dir;
  for (const char* name : {"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el", "fastrtps_aaaaaaaaaaaaaaaa",
                           "fastrtps_aaaaaaaaaaaaaaaa_el"}) {
    MakeOld(dir.Write(name, ""));
  }
  // The closing one: its owner unlinks it 100 ms into the clean-up.
  std::thread owner([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    fs::remove(dir.path() + "/fastrtps_aaaaaaaaaaaaaaaa");
    fs::remove(dir.path() + "/fastrtps_aaaaaaaaaaaaaaaa_el");
  });
  const auto removed = CleanZombieShm(1.0, dir.path());
  owner.join();
  EXPECT_EQ(removed, (std::vector<std::string>{"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el"}));
}

// True when some other open file description holds a lock on `path` (this process's own locks count).
bool LockedByAnyone(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool locked = flock(fd, LOCK_EX | LOCK_NB) != 0;
  close(fd);
  return locked;
}

// A killed process's port lock files: found from its open files while it lives, held by the launcher once
// it is dead so that they look in use, let go by ReleaseAll (and the oldest first beyond the cap).
TEST(PortReservations, HoldsAKilledProcesssPortsUntilReleased) {
  ralc::testing::TempDir dir;
  const std::string port_a = dir.Write("fastrtps_port7412_el", "");
  const std::string port_b = dir.Write("fastrtps_port7413_el", "");
  const std::string segment = dir.Write("fastrtps_0123456789abcdef_el", "");
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    for (const auto& f : {port_a, port_b, segment}) {
      const int fd = open(f.c_str(), O_RDONLY);
      if (fd < 0 || flock(fd, LOCK_EX) != 0) _exit(1);
    }
    (void)!write(ready[1], "x", 1);
    pause();
    _exit(0);
  }
  char c;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  const auto locks = PortLockFilesOf(child, dir.path());
  EXPECT_EQ(locks, (std::vector<std::string>{port_a, port_b}));  // ports only, not the segment
  EXPECT_TRUE(PortLockFilesOf(getpid(), dir.path()).empty());

  PortReservations reservations(/*max_held=*/8);
  EXPECT_TRUE(reservations.Hold(locks).empty()) << "taken while the owner lives";
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  close(ready[0]);
  close(ready[1]);
  EXPECT_FALSE(LockedByAnyone(port_a));
  EXPECT_EQ(reservations.Hold(locks), locks);
  EXPECT_EQ(reservations.held(), 2u);
  EXPECT_TRUE(LockedByAnyone(port_a));
  EXPECT_TRUE(LockedByAnyone(port_b));
  // A held port is no zombie: the janitor leaves it.
  for (const auto& f : CleanZombieShm(0.0, dir.path())) EXPECT_EQ(f.find("port"), std::string::npos) << f;
  EXPECT_TRUE(fs::exists(port_a));
  EXPECT_TRUE(reservations.Hold(locks).empty()) << "held twice";
  reservations.ReleaseAll();
  EXPECT_EQ(reservations.held(), 0u);
  EXPECT_FALSE(LockedByAnyone(port_a));

  PortReservations capped(/*max_held=*/1);
  EXPECT_EQ(capped.Hold({port_a, port_b, dir.path() + "/fastrtps_port7499_el"}), locks);  // the missing one skipped
  EXPECT_EQ(capped.held(), 1u);
  EXPECT_FALSE(LockedByAnyone(port_a)) << "the oldest is released beyond the cap";
  EXPECT_TRUE(LockedByAnyone(port_b));
}

}  // namespace
}  // namespace ralc::launch
