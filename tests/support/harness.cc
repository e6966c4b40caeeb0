#include "tests/support/harness.h"

#include <dirent.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace ralc::testing {

namespace fs = std::filesystem;

std::string SourceDir() {
  if (const char* d = std::getenv("RALC_SOURCE_DIR")) return d;
  return RALC_TEST_SOURCE_DIR;  // the tree this test was built from
}

std::string BinDir() {
  if (const char* d = std::getenv("RALC_BIN_DIR")) return d;
  return RALC_TEST_BIN_DIR;
}

std::string SourcePath(const std::string& relative) { return SourceDir() + "/" + relative; }
std::string Bin(const std::string& name) { return BinDir() + "/" + name; }

int TestDomain(int offset) {
  const char* d = std::getenv("RALC_TEST_DOMAIN");
  return (d != nullptr ? std::atoi(d) : 95) + offset;  // outside ctest (95..101); below 102 (dds::DomainIdWarning)
}

launch::RunResult Run(const std::string& program, const std::vector<std::string>& args, double timeout_s,
                      const std::map<std::string, std::string>& env) {
  launch::SpawnSpec spec;
  spec.program = program;
  spec.args = args;
  spec.env = env;
  return launch::RunToCompletion(spec, timeout_s * TimeScale());
}

double TimeScale() {
  const char* s = std::getenv("RALC_TEST_TIMEOUT_SCALE");
  const double v = s != nullptr ? std::atof(s) : 1.0;
  return v >= 1.0 ? v : 1.0;
}

TempDir::TempDir() {
  std::string tmpl = (fs::temp_directory_path() / "ralc_test_XXXXXX").string();
  if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}

TempDir::~TempDir() {
  // $RALC_TEST_KEEP set: the directory stays, for a failure's logs (a test's output names it).
  if (const char* keep = std::getenv("RALC_TEST_KEEP"); keep != nullptr && *keep != '\0') {
    std::fprintf(stderr, "[ harness ] kept %s (RALC_TEST_KEEP)\n", path_.c_str());
    return;
  }
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string TempDir::Write(const std::string& name, const std::string& content) const {
  const std::string p = path_ + "/" + name;
  fs::create_directories(fs::path(p).parent_path());
  std::ofstream(p) << content;
  return p;
}

std::set<std::string> ShmFiles() {
  std::set<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/dev/shm", ec)) {
    const std::string name = e.path().filename().string();
    if (name.find("fastrtps_") != std::string::npos) out.insert(name);
  }
  return out;
}

namespace {

// True when some live process maps /dev/shm/<name>.
bool Mapped(const std::string& name) {
  DIR* proc = opendir("/proc");
  if (proc == nullptr) return true;
  bool found = false;
  while (dirent* d = readdir(proc)) {
    if (d->d_name[0] < '0' || d->d_name[0] > '9') continue;
    std::ifstream maps(std::string("/proc/") + d->d_name + "/maps");
    std::string line;
    while (std::getline(maps, line)) {
      if (line.find("/dev/shm/" + name) != std::string::npos) {
        found = true;
        break;
      }
    }
    if (found) break;
  }
  closedir(proc);
  return found;
}

}  // namespace

namespace {

std::vector<std::string> LeftoversOnce(const std::set<std::string>& before, int domain) {
  std::vector<std::string> out;
  const int first_port = 7400 + 250 * domain;
  for (const auto& name : ShmFiles()) {
    const auto pos = name.find("fastrtps_port");
    if (pos != std::string::npos) {
      const int port = std::atoi(name.c_str() + pos + 13);
      if (port >= first_port && port < first_port + 250) out.push_back(name);
      continue;
    }
    if (before.count(name) != 0) continue;
    std::string segment = name;
    if (segment.size() > 3 && segment.compare(segment.size() - 3, 3, "_el") == 0) segment.resize(segment.size() - 3);
    if (!Mapped(segment)) out.push_back(name);
  }
  return out;
}

}  // namespace

std::vector<std::string> ShmLeftovers(const std::set<std::string>& before, int domain) {
  // Tests running in parallel create and delete segments all the time; one of theirs caught between
  // creation and mapping, or between unmapping and unlinking, is not a leftover. Only what is still there
  // a moment later counts.
  auto first = LeftoversOnce(before, domain);
  if (first.empty()) return first;
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto second = LeftoversOnce(before, domain);
  std::vector<std::string> both;
  for (const auto& f : first) {
    if (std::find(second.begin(), second.end(), f) != second.end()) both.push_back(f);
  }
  return both;
}

std::vector<std::string> SmallRegionArgs() {
  std::vector<std::string> args;
  for (const char* s : {"region_manager.regions.size.w_min=1.5", "region_manager.regions.size.h_min=1.5",
                        "region_manager.regions.size.w_max=2.5", "region_manager.regions.size.h_max=2.5"}) {
    args.insert(args.end(), {"--set", s});
  }
  return args;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

OutputWatcher::OutputWatcher(launch::ChildProcess& child)
    : fds_{child.stdout_fd() >= 0 ? ::dup(child.stdout_fd()) : -1,
           child.stderr_fd() >= 0 ? ::dup(child.stderr_fd()) : -1},
      reader_([this] { ReadLoop(); }) {}

OutputWatcher::~OutputWatcher() {
  {
    std::lock_guard<std::mutex> l(mutex_);
    stop_ = true;
  }
  reader_.join();
  for (int& fd : fds_) {
    if (fd >= 0) ::close(fd);
  }
}

void OutputWatcher::ReadLoop() {
  char buf[4096];
  while (true) {
    {
      std::lock_guard<std::mutex> l(mutex_);
      if (stop_) return;
    }
    if (fds_[0] < 0 && fds_[1] < 0) {
      std::lock_guard<std::mutex> l(mutex_);
      closed_ = true;
      changed_.notify_all();
      return;
    }
    pollfd p[2] = {{fds_[0], POLLIN, 0}, {fds_[1], POLLIN, 0}};
    if (::poll(p, 2, 50) <= 0) continue;
    for (int i = 0; i < 2; ++i) {
      if (fds_[i] < 0 || p[i].revents == 0) continue;
      const ssize_t n = ::read(fds_[i], buf, sizeof(buf));
      if (n > 0) {
        auto lines = (i == 0 ? out_ : err_).Feed(buf, static_cast<std::size_t>(n));
        if (lines.empty()) continue;
        std::lock_guard<std::mutex> l(mutex_);
        for (auto& line : lines) lines_.push_back(std::move(line));
        changed_.notify_all();
      } else if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
        ::close(fds_[i]);
        fds_[i] = -1;
      }
    }
  }
}

std::smatch OutputWatcher::WaitFor(const std::string& pattern, std::chrono::milliseconds timeout) {
  const std::regex re(pattern);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::unique_lock<std::mutex> l(mutex_);
  while (true) {
    for (; next_ < lines_.size(); ++next_) {
      if (std::regex_search(lines_[next_], re)) {
        held_ = lines_[next_++];
        std::smatch m;
        std::regex_search(held_, m, re);
        return m;
      }
    }
    if (changed_.wait_until(l, deadline) == std::cv_status::timeout && next_ == lines_.size()) return {};
  }
}

void OutputWatcher::Drain(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> l(mutex_);
  changed_.wait_for(l, timeout, [this] { return closed_; });
}

std::string OutputWatcher::Text() const {
  std::lock_guard<std::mutex> l(mutex_);
  std::string t;
  for (const auto& line : lines_) t += line + "\n";
  return t;
}

}  // namespace ralc::testing
