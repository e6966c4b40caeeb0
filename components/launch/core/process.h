#pragma once

// A child process with piped stdout/stderr, in its own process group (so a signal reaches everything it
// started), that dies with its parent (PR_SET_PDEATHSIG) so no process outlives a killed launcher.

#include <sys/types.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace ralc::launch {

struct SpawnSpec {
  std::string program;                     // a path, or a name looked up on PATH
  std::vector<std::string> args;           // argv[1..]
  std::map<std::string, std::string> env;  // added to (or replacing in) the parent's environment
};

// How a process ended.
struct ExitStatus {
  bool signaled = false;
  int code = 0;  // exit code, or the signal number when signaled

  bool success() const { return !signaled && code == 0; }
  std::string ToString() const;
};

class ChildProcess {
 public:
  // Starts the process. std::runtime_error when it cannot be started (including exec failure, which is
  // reported back from the child through a close-on-exec pipe).
  explicit ChildProcess(const SpawnSpec& spec);
  ~ChildProcess();  // kills the group with SIGKILL and reaps it if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  // Read ends of the child's stdout and stderr (non-blocking; -1 once closed).
  int stdout_fd() const { return out_fd_; }
  int stderr_fd() const { return err_fd_; }
  void CloseStdout();
  void CloseStderr();

  // Sends `sig` to the child's process group.
  void Signal(int sig) const;
  // Reaps the child if it ended; returns its status then (and on every later call).
  std::optional<ExitStatus> Poll();
  // Blocks up to `timeout_s` for the child to end.
  std::optional<ExitStatus> Wait(double timeout_s);

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1;
  int err_fd_ = -1;
  std::optional<ExitStatus> status_;
};

// Runs a program to completion, collecting its output (both streams), killing it after `timeout_s`.
struct RunResult {
  ExitStatus status;
  std::string output;       // both streams, in the order they arrived
  std::string stdout_text;  // standard output alone (what `| jq` would read)
  bool timed_out = false;
};
RunResult RunToCompletion(const SpawnSpec& spec, double timeout_s);

// Splits a stream of bytes into lines: Feed() data, then take complete lines; Flush() the rest at EOF.
class LineBuffer {
 public:
  std::vector<std::string> Feed(const char* data, std::size_t size);
  std::optional<std::string> Flush();

 private:
  std::string pending_;
};

}  // namespace ralc::launch
