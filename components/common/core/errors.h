#pragma once

#include <stdexcept>
#include <string>

namespace ralc::common {

// Bad input from a user: a config, stack or profile file, or a command-line value. Carries the file and
// the key so that the one-line message a process prints before exiting with code 2 says where to look.
class InputError : public std::runtime_error {
 public:
  // `file` may be empty (command line); `key` may be empty (the whole file is wrong); `line` is 1-based,
  // 0 when unknown.
  InputError(std::string file, std::string key, const std::string& message, int line = 0);

  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  int line() const { return line_; }

 private:
  static std::string Format(const std::string& file, const std::string& key, const std::string& message, int line);

  std::string file_;
  std::string key_;
  int line_;
};

// Process exit codes shared by every ralc executable.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // a runtime failure
inline constexpr int kExitBadInput = 2;  // a bad config, stack, profile or flag; nothing was started

}  // namespace ralc::common
