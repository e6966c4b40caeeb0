#include "components/launch/core/shm_janitor.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <thread>
#include <vector>

namespace ralc::launch {

namespace fs = std::filesystem;

namespace {

// True when a process holds a lock on `path` (or it cannot be checked).
bool Locked(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return true;
  const bool locked = flock(fd, LOCK_EX | LOCK_NB) != 0;
  if (!locked) flock(fd, LOCK_UN);
  close(fd);
  return locked;
}

// Every /dev/shm file some other live process has mapped (from /proc/*/maps). This process is left out: Fast
// DDS keeps the segments of peers it heard from mapped until exit, even after its participants are gone.
std::set<std::string> MappedShmFiles(const std::string& dir) {
  std::set<std::string> out;
  std::error_code ec;
  const std::string prefix = dir + "/";
  const std::string self = std::to_string(getpid());
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string pid = e.path().filename().string();
    if (pid.empty() || !std::isdigit(static_cast<unsigned char>(pid[0])) || pid == self) continue;
    std::ifstream maps(e.path() / "maps");
    for (std::string line; std::getline(maps, line);) {
      const auto pos = line.find(prefix);
      if (pos == std::string::npos) continue;
      std::string name = line.substr(pos + prefix.size());
      if (const auto sp = name.find(' '); sp != std::string::npos) name.resize(sp);
      out.insert(name);
    }
  }
  return out;
}

double AgeSeconds(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return 0.0;
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const double now_s = std::chrono::duration<double>(now).count();
  return now_s - (static_cast<double>(st.st_mtim.tv_sec) + st.st_mtim.tv_nsec * 1e-9);
}

}  // namespace

namespace {

// The zombies in `dir` now: each as the files to remove (data, lock, mutex).
std::vector<std::vector<std::string>> Zombies(double min_age_s, const std::string& dir) {
  static const std::regex segment_lock("^fastrtps_[0-9a-z]{16}_(el|sl)$");
  static const std::regex port_lock("^fastrtps_port[0-9]{1,5}_(el|sl)$");
  std::vector<std::vector<std::string>> zombies;
  std::error_code ec;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  // Built lazily: reading every process's memory map is the expensive part, done only when some lock file
  // is found free.
  std::set<std::string> mapped;
  bool scanned = false;
  auto mapped_by_someone = [&](const std::string& name) {
    if (!scanned) {
      mapped = MappedShmFiles(dir);
      scanned = true;
    }
    return mapped.count(name) != 0;
  };
  for (const auto& name : names) {
    const bool segment = std::regex_match(name, segment_lock);
    const bool port = !segment && std::regex_match(name, port_lock);
    if (!segment && !port) continue;
    const std::string lock = (fs::path(dir) / name).string();
    if (AgeSeconds(lock) < min_age_s || Locked(lock)) continue;
    const std::string base = name.substr(0, name.size() - 3);
    // Live processes that sent to a dead listener's port still map it; Fast DDS re-initializes such a port
    // in place when the listener comes back, so unlinking it now would cut them off.
    if (mapped_by_someone(base) || (port && mapped_by_someone("sem." + base + "_mutex"))) continue;
    std::vector<std::string> files = {base, name};
    if (port) files.push_back("sem." + base + "_mutex");
    zombies.push_back(std::move(files));
  }
  // A port whose lock file is already gone (a participant that reopened a zombie port removes it when it
  // exits) but whose data and mutex files stayed behind: removed when no live process maps them.
  static const std::regex port_data("^fastrtps_port[0-9]{1,5}$");
  for (const auto& name : names) {
    if (!std::regex_match(name, port_data)) continue;
    const fs::path base = fs::path(dir) / name;
    if (!fs::exists(base, ec) || fs::exists(base.string() + "_el", ec) || fs::exists(base.string() + "_sl", ec))
      continue;
    if (AgeSeconds(base.string()) < min_age_s) continue;
    const std::string mutex = "sem." + name + "_mutex";
    if (mapped_by_someone(name) || mapped_by_someone(mutex)) continue;
    zombies.push_back({name, mutex});
  }
  return zombies;
}

}  // namespace

std::vector<std::string> CleanZombieShm(double min_age_s, const std::string& dir) {
  // Twice, a moment apart: a participant that is closing has let go of its lock and unmapped its files an
  // instant before it unlinks them itself; taken for a zombie then, its files would go from under it (a
  // run ending while another run's launcher cleaned up saw its processes fail on their own unlink). What
  // is still there, unlocked and unmapped, a moment later is a zombie.
  const auto first = Zombies(min_age_s, dir);
  if (first.empty()) return {};
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto second = Zombies(min_age_s, dir);
  std::vector<std::string> removed;
  std::error_code ec;
  for (const auto& files : first) {
    if (std::find(second.begin(), second.end(), files) == second.end()) continue;
    for (const auto& f : files) {
      if (fs::remove(fs::path(dir) / f, ec)) removed.push_back(f);
    }
  }
  return removed;
}

std::vector<std::string> PortLockFilesOf(int pid, const std::string& dir) {
  static const std::regex port_lock("^fastrtps_port[0-9]{1,5}_el$");
  std::vector<std::string> out;
  std::error_code ec;
  const fs::path shm = fs::path(dir);
  for (const auto& e : fs::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
    std::error_code link_ec;
    const fs::path target = fs::read_symlink(e.path(), link_ec);
    if (link_ec || target.parent_path() != shm) continue;
    if (!std::regex_match(target.filename().string(), port_lock)) continue;
    if (std::find(out.begin(), out.end(), target.string()) == out.end()) out.push_back(target.string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> PortReservations::Hold(const std::vector<std::string>& lock_files) {
  std::vector<std::string> taken;
  for (const auto& path : lock_files) {
    if (std::any_of(held_.begin(), held_.end(), [&](const auto& h) { return h.first == path; })) continue;
    const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;                     // gone: nothing to protect
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {  // already taken again by a live participant
      close(fd);
      continue;
    }
    held_.emplace_back(path, fd);
    taken.push_back(path);
  }
  while (held_.size() > max_held_) {
    close(held_.front().second);
    held_.pop_front();
  }
  return taken;
}

void PortReservations::ReleaseAll() {
  for (const auto& h : held_) close(h.second);
  held_.clear();
}

std::vector<std::string> FindZombieShm(double min_age_s, const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& files : Zombies(min_age_s, dir)) names.insert(names.end(), files.begin(), files.end());
  return names;
}

}  // namespace ralc::launch
