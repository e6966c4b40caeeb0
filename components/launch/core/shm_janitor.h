#pragma once

#include <cstddef>
#include <deque>
#include <string>
#include <utility>
#include <vector>

namespace ralc::launch {

// Removes the shared-memory files Fast DDS leaves in /dev/shm when a process dies without deleting its
// participant (SIGKILL, crash). A live segment or port keeps a file lock on its "_el"/"_sl" lock file; a
// lock file that nobody holds marks a zombie, which is removed with its data and mutex files (the same
// rule as `fastdds shm clean`), unless a live process still maps it. Lock files younger than `min_age_s`
// are left alone, so that a participant being created right now (file made, lock not yet taken) is never
// touched.
// Returns the names of the files removed.
std::vector<std::string> CleanZombieShm(double min_age_s, const std::string& dir = "/dev/shm");
// The files CleanZombieShm would remove, found in one pass and left alone (`ralc doctor`).
std::vector<std::string> FindZombieShm(double min_age_s, const std::string& dir = "/dev/shm");

// The lock files of the shared-memory ports (`fastrtps_port<N>_el`) process `pid` holds open now, as full
// paths (from /proc/PID/fd). A participant's ports are opened when it is created, so a process that
// reported itself active has them all.
std::vector<std::string> PortLockFilesOf(int pid, const std::string& dir = "/dev/shm");

// Keeps the shared-memory ports of killed processes from being reused while peers may still map them.
//
// Fast DDS 2.9 gives a new participant the lowest participant id whose ports are free. A port whose owner
// was killed is free (its lock is gone), so a restarted component takes the dead one's ports: it removes
// the zombie segment and creates a new one under the same name, while every live peer that sent to the dead
// process keeps writing into the old, unlinked segment it has mapped. Nothing it sends arrives until Fast
// DDS's port health check notices the silence (seconds; on a loaded machine we saw more than 20 s, the
// restarted process never matched the launcher's heartbeat reader). Fast DDS fixed this upstream later
// (eProsima/Fast-DDS#4728, not in 2.9).
//
// Holding the dead owner's lock makes the port look in use, so the restarted participant takes the next
// free id and fresh ports. At most `max_held` lock files are held (oldest released first): unicast
// discovery on localhost probes participant ids 0..31, so holding every port of a long run with many
// restarts would push new participants out of that range.
class PortReservations {
 public:
  explicit PortReservations(std::size_t max_held = 12) : max_held_(max_held) {}
  ~PortReservations() { ReleaseAll(); }
  PortReservations(const PortReservations&) = delete;
  PortReservations& operator=(const PortReservations&) = delete;

  // Takes the lock of each existing file of `lock_files` that nobody holds. Returns the ones taken.
  std::vector<std::string> Hold(const std::vector<std::string>& lock_files);
  void ReleaseAll();
  std::size_t held() const { return held_.size(); }

 private:
  std::size_t max_held_;
  std::deque<std::pair<std::string, int>> held_;  // path, fd with the lock
};

}  // namespace ralc::launch
