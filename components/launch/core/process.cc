#include "components/launch/core/process.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

extern char** environ;

#ifndef CLOSE_RANGE_CLOEXEC
#define CLOSE_RANGE_CLOEXEC (1U << 2)
#endif

namespace ralc::launch {

std::string ExitStatus::ToString() const {
  if (signaled) return std::string("killed by signal ") + std::to_string(code) + " (" + strsignal(code) + ")";
  return "exit code " + std::to_string(code);
}

namespace {

void SetNonBlocking(int fd) { fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK); }

ExitStatus Decode(int status) {
  ExitStatus s;
  if (WIFSIGNALED(status)) {
    s.signaled = true;
    s.code = WTERMSIG(status);
  } else {
    s.code = WEXITSTATUS(status);
  }
  return s;
}

}  // namespace

ChildProcess::ChildProcess(const SpawnSpec& spec) {
  int out[2], err[2], exec_err[2];
  if (pipe(out) != 0 || pipe(err) != 0 || pipe2(exec_err, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("pipe: ") + strerror(errno));
  }
  // Everything the child needs is built before fork: only async-signal-safe calls happen after it.
  std::vector<std::string> argv_s{spec.program};
  argv_s.insert(argv_s.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::map<std::string, std::string> env_map;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string kv = *e;
    const auto eq = kv.find('=');
    if (eq != std::string::npos) env_map[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  // systemd's notify socket belongs to the unit's main process (a launcher under systemd): a child that
  // inherited it would send READY=1 / WATCHDOG=1 for itself, which systemd refuses (NotifyAccess=main).
  env_map.erase("NOTIFY_SOCKET");
  for (const auto& [k, v] : spec.env) env_map[k] = v;
  std::vector<std::string> env_s;
  for (const auto& [k, v] : env_map) env_s.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t parent = getpid();

  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error(std::string("fork: ") + strerror(errno));
  if (pid_ == 0) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    // The launcher blocks SIGINT/SIGTERM for its signal thread; the child must not inherit that.
    sigset_t all;
    sigemptyset(&all);
    sigprocmask(SIG_SETMASK, &all, nullptr);
    signal(SIGPIPE, SIG_DFL);
    dup2(out[1], STDOUT_FILENO);
    dup2(err[1], STDERR_FILENO);
    close(out[0]);
    close(out[1]);
    close(err[0]);
    close(err[1]);
    close(exec_err[0]);
    // Nothing else of the launcher's reaches the child: its DDS sockets and shared-memory lock files would
    // otherwise stay open (and locked) in every child, for as long as the child lives.
    if (close_range(3, ~0U, CLOSE_RANGE_CLOEXEC) != 0) {
      const long max_fd = std::min(sysconf(_SC_OPEN_MAX), 65536L);
      for (int fd = 3; fd < max_fd; ++fd) {
        const int flags = fcntl(fd, F_GETFD);
        if (flags >= 0) fcntl(fd, F_SETFD, flags | FD_CLOEXEC);
      }
    }
    environ = envp.data();
    execvp(argv[0], argv.data());
    const int e = errno;
    (void)!write(exec_err[1], &e, sizeof(e));
    _exit(127);
  }
  setpgid(pid_, pid_);  // also from the parent, so a Signal() right after the constructor reaches the group
  close(out[1]);
  close(err[1]);
  close(exec_err[1]);
  int child_errno = 0;
  ssize_t n;
  do {
    n = read(exec_err[0], &child_errno, sizeof(child_errno));
  } while (n < 0 && errno == EINTR);
  close(exec_err[0]);
  if (n == static_cast<ssize_t>(sizeof(child_errno))) {
    int status = 0;
    waitpid(pid_, &status, 0);
    close(out[0]);
    close(err[0]);
    pid_ = -1;
    throw std::runtime_error("cannot start '" + spec.program + "': " + strerror(child_errno));
  }
  out_fd_ = out[0];
  err_fd_ = err[0];
  SetNonBlocking(out_fd_);
  SetNonBlocking(err_fd_);
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !status_) {
    Signal(SIGKILL);
    Wait(5.0);
  }
  CloseStdout();
  CloseStderr();
}

void ChildProcess::CloseStdout() {
  if (out_fd_ >= 0) close(out_fd_);
  out_fd_ = -1;
}

void ChildProcess::CloseStderr() {
  if (err_fd_ >= 0) close(err_fd_);
  err_fd_ = -1;
}

void ChildProcess::Signal(int sig) const {
  if (pid_ <= 0 || status_) return;
  if (kill(-pid_, sig) != 0) kill(pid_, sig);
}

std::optional<ExitStatus> ChildProcess::Poll() {
  if (status_ || pid_ <= 0) return status_;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    status_ = Decode(status);
    // Anything the process group left behind goes with it.
    kill(-pid_, SIGKILL);
  }
  return status_;
}

std::optional<ExitStatus> ChildProcess::Wait(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!Poll()) {
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return status_;
}

RunResult RunToCompletion(const SpawnSpec& spec, double timeout_s) {
  ChildProcess child(spec);
  RunResult result;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  char buf[4096];
  while (child.stdout_fd() >= 0 || child.stderr_fd() >= 0) {
    pollfd fds[2] = {{child.stdout_fd(), POLLIN, 0}, {child.stderr_fd(), POLLIN, 0}};
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      result.timed_out = true;
      break;
    }
    poll(fds, 2, static_cast<int>(std::min<long long>(left.count(), 100)));
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      const ssize_t n = read(fds[i].fd, buf, sizeof(buf));
      if (n > 0) {
        result.output.append(buf, static_cast<std::size_t>(n));
        if (i == 0) result.stdout_text.append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
        i == 0 ? child.CloseStdout() : child.CloseStderr();
      }
    }
  }
  if (result.timed_out) child.Signal(SIGKILL);
  const auto left_s = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
  auto status = child.Wait(std::max(0.5, left_s));
  if (!status) {
    child.Signal(SIGKILL);
    status = child.Wait(5.0);
    result.timed_out = true;
  }
  result.status = status.value_or(ExitStatus{true, SIGKILL});
  return result;
}

std::vector<std::string> LineBuffer::Feed(const char* data, std::size_t size) {
  pending_.append(data, size);
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t nl; (nl = pending_.find('\n', start)) != std::string::npos; start = nl + 1) {
    lines.push_back(pending_.substr(start, nl - start));
  }
  pending_.erase(0, start);
  // A runaway line without newline is emitted in pieces rather than buffered without bound.
  if (pending_.size() > 64 * 1024) {
    lines.push_back(pending_);
    pending_.clear();
  }
  return lines;
}

std::optional<std::string> LineBuffer::Flush() {
  if (pending_.empty()) return std::nullopt;
  std::string out;
  out.swap(pending_);
  return out;
}

}  // namespace ralc::launch
